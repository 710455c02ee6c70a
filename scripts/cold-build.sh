#!/usr/bin/env bash
# A newcomer's first hour, timed: a fresh clone of HEAD with an empty target folder (the
# crates downloaded first, untimed, as a second clone on the same machine finds them), then
# README's first command, then its second, then docs/python.md's wheel build and README's
# Python snippet, then `git status` of the clone.
#
#   bash scripts/cold-build.sh            # prints README's cold block
#   bash scripts/cold-build.sh --write    # and writes it into README.md
#
# Takes as long as the times it reports add up to, plus the downloads; run it on an idle
# machine. Needs python3 with venv for the Python rows.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/write-flag.sh "$@"
root="$PWD"
rev="$(git rev-parse --short HEAD)"
git diff --quiet HEAD 2>/dev/null || rev+=" (with uncommitted changes, not in the clone)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
git clone -q "$root" "$work/shoal"
cd "$work/shoal"
# The clone's own target/ (and python/'s, which points there), as a newcomer's would be.
unset CARGO_TARGET_DIR
cargo fetch -q
(cd python && cargo fetch -q)

seconds() { date +%s.%N; }
step() { # step LOG COMMAND...: runs it, its output into LOG, and fails with its tail
  local log="$work/$1"; shift
  "$@" >"$log" 2>&1 || { tail -40 "$log" >&2; exit 1; }
}
t0=$(seconds)
step run.log cargo run --release -- run scenarios/paper-formation.toml --plot
t1=$(seconds)
step test.log cargo test --release
t2=$(seconds)
# docs/python.md, line by line; pip's downloads untimed.
python3 -m venv .venv
step pip.log .venv/bin/pip install -q maturin numpy pandas matplotlib
t3=$(seconds)
step wheel.log bash -c "cd python && ../.venv/bin/maturin build --release -o ../target/wheels"
t4=$(seconds)
step install.log bash -c '.venv/bin/pip install -q "$(ls target/wheels/shoal-*.whl)[plot]"'
step snippet.log .venv/bin/python -c '
import shoal
r = shoal.run("scenarios/paper-formation.toml")
print(r.summary["formation_error_final_m"])
r.timeseries.plot(x="t_s", y="err_x_m")
runs = shoal.sweep("scenarios/loss-sweep.toml", jobs=2)
print(len(runs))
'
status="$(git status --porcelain)"

model="$(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
block="$(python3 - "$t0" "$t1" "$t2" "$t3" "$t4" "$rev" "$(nproc) cores, $model" "$(rustc --version)" "${status:-clean}" <<'EOF'
import sys
t0, t1, t2, t3, t4 = map(float, sys.argv[1:6])
rev, machine, rustc, status = sys.argv[6:10]
m = lambda s: f"{int(s // 60)} min {s % 60:02.0f} s"
print(f"<!-- begin:cold (written by `bash scripts/cold-build.sh --write`; commit {rev}, {machine}, {rustc}) -->")
print("| step | wall time | from the clone |")
print("|---|---|---|")
print(f"| `cargo run --release -- run scenarios/paper-formation.toml --plot` | {m(t1 - t0)} | {m(t1 - t0)} |")
print(f"| `cargo test --release` | {m(t2 - t1)} | {m(t2 - t0)} |")
print(f"| then the Python wheel (docs/python.md: `maturin build --release`) | {m(t4 - t3)} | |")
print()
print("README's Python snippet ran from the installed wheel; `git status` of the clone afterwards: "
      + ("clean." if status == "clean" else "not clean: " + status))
print("<!-- end:cold -->")
EOF
)"
echo "$block"
if $write; then
  echo "$block" | python3 "$root/results/block.py" "$root/README.md" cold --whole
  echo "wrote README.md's cold block" >&2
fi
