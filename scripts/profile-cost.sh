#!/usr/bin/env bash
# What the release profile gives up by leaving out whole-program optimisation: the scale
# benches in the bench profile (fat LTO, one codegen unit; what `cargo bench` and the `dist`
# profile use) and in the release profile (what README's two commands build), one after the
# other on this machine, as criterion baselines `lto` and `release`.
#
#   bash scripts/profile-cost.sh            # prints docs/performance.md's profiles block
#   bash scripts/profile-cost.sh --write    # and writes it there
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/write-flag.sh "$@"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
rev="$(git rev-parse --short HEAD)"
git diff --quiet HEAD -- src benches Cargo.toml 2>/dev/null || rev+=" (with uncommitted changes)"
cargo bench -q --bench scale -- --save-baseline lto >/dev/null
cargo bench -q --bench scale --profile release -- --save-baseline release >/dev/null
model="$(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
block="$(python3 - "$CARGO_TARGET_DIR/criterion/scale" "$rev" "$(nproc) cores, $model" <<'EOF'
import json, pathlib, sys
root, rev, machine = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3]
def mean(bench, baseline):
    est = json.load(open(bench / baseline / "estimates.json"))
    return (est.get("slope") or est["mean"])["point_estimate"] / 1e9
lines = [f"<!-- begin:profiles (written by `bash scripts/profile-cost.sh --write`; commit {rev}, {machine}) -->",
         "| bench | bench profile (fat LTO) | release profile | release / bench |", "|---|---|---|---|"]
benches = sorted((b for b in root.iterdir() if (b / "lto").is_dir() and (b / "release").is_dir()),
                 key=lambda b: int(b.name.split("_")[1]))
for b in benches:
    lto, rel = mean(b, "lto"), mean(b, "release")
    lines.append(f"| scale/{b.name} | {lto:.3f} s | {rel:.3f} s | **{rel / lto:.2f}×** |")
lines.append("<!-- end:profiles -->")
print("\n".join(lines))
EOF
)"
echo "$block"
if $write; then
  echo "$block" | python3 results/block.py docs/performance.md profiles --whole
  echo "wrote docs/performance.md's profiles block" >&2
fi
