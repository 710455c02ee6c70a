#!/usr/bin/env bash
# A newcomer's first minutes, timed: a fresh clone of HEAD with an empty target folder (the
# crates downloaded first, untimed, as a second clone on the same machine finds them), then
# README's first command, then its second, then `git status` of the clone.
#
#   bash scripts/cold-build.sh            # prints README's cold block
#   bash scripts/cold-build.sh --write    # and writes it into README.md
#
# Takes as long as it reports (about 10 minutes on two cores); run it on an idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
write=false
case "${1:-}" in
  --write) write=true ;;
  "") ;;
  *) echo "usage: bash scripts/cold-build.sh [--write]" >&2; exit 2 ;;
esac
root="$PWD"
rev="$(git rev-parse --short HEAD)"
git diff --quiet HEAD 2>/dev/null || rev+=" (with uncommitted changes, not in the clone)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
git clone -q "$root" "$work/shoal"
cd "$work/shoal"
export CARGO_TARGET_DIR="$work/target"
cargo fetch -q

seconds() { date +%s.%N; }
t0=$(seconds)
cargo run --release -- run scenarios/paper-formation.toml --plot >"$work/run.log" 2>&1 \
  || { cat "$work/run.log" >&2; exit 1; }
t1=$(seconds)
cargo test --release >"$work/test.log" 2>&1 || { tail -40 "$work/test.log" >&2; exit 1; }
t2=$(seconds)
status="$(git status --porcelain)"

model="$(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
block="$(python3 - "$t0" "$t1" "$t2" "$rev" "$(nproc) cores, $model" "$(rustc --version)" "${status:-clean}" <<'EOF'
import sys
t0, t1, t2 = map(float, sys.argv[1:4])
rev, machine, rustc, status = sys.argv[4:8]
m = lambda s: f"{int(s // 60)} min {s % 60:02.0f} s"
print(f"<!-- begin:cold (written by `bash scripts/cold-build.sh --write`; commit {rev}, {machine}, {rustc}) -->")
print("| step | wall time | from the clone |")
print("|---|---|---|")
print(f"| `cargo run --release -- run scenarios/paper-formation.toml --plot` | {m(t1 - t0)} | {m(t1 - t0)} |")
print(f"| `cargo test --release` | {m(t2 - t1)} | {m(t2 - t0)} |")
print()
print(f"`git status` of the clone afterwards: {'clean' if status == 'clean' else 'not clean: ' + status}.")
print("<!-- end:cold -->")
EOF
)"
echo "$block"
if $write; then
  python3 - "$root/README.md" "$block" <<'EOF'
import sys
path, block = sys.argv[1], sys.argv[2]
text = open(path).read()
a = text.index("<!-- begin:cold")
b = text.index("<!-- end:cold -->") + len("<!-- end:cold -->")
open(path, "w").write(text[:a] + block + text[b:])
EOF
  echo "wrote README.md's cold block" >&2
fi
