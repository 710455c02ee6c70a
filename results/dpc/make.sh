#!/usr/bin/env bash
# Regenerates results/dpc/: the loss sweep of scenarios/dpc-obstacles.toml (DPC against
# independent planning through a wall with two gaps), its runs.csv, figures and the table
# in README.md.   bash results/dpc/make.sh   (from the repository root)
set -euo pipefail
cargo build --quiet --release
bin="${CARGO_TARGET_DIR:-target}/release/shoal"
out=results/dpc/loss
rm -rf "$out"
"$bin" sweep scenarios/dpc-obstacles-loss.toml --out "$out" --quiet
"$bin" plot "$out" --x channel.p --group planner.kind \
  --metric pi_broken_s --metric collisions --metric min_separation_m \
  --metric formation_error_final_m --metric leader_goal_error_m >/dev/null
rm -f "$out/manifest.json"   # wall-clock times: regenerate rather than commit
python3 results/dpc/table.py "$out/runs.csv" results/dpc/README.md
echo "wrote results/dpc/loss and results/dpc/README.md"
