#!/usr/bin/env bash
# Regenerates results/channel/: the loss sweep and the spacing sweep on the snr channel,
# their runs.csv and figures.   bash results/channel/make.sh   (from the repository root)
set -euo pipefail
cargo build --quiet --release
bin="${CARGO_TARGET_DIR:-target}/release/shoal"
for s in loss-sweep snr-spacing-sweep; do
  out="results/channel/${s%-sweep}"
  rm -rf "$out"
  "$bin" sweep "scenarios/$s.toml" --out "$out" --quiet
  "$bin" plot "$out" --x "$(sed -n '/^\[\[axes\]\]/{n;s/^key = "\(.*\)"/\1/p;q}' "scenarios/$s.toml")" >/dev/null
  rm -f "$out/manifest.json"   # wall-clock times: regenerate rather than commit
done
echo "wrote results/channel/loss and results/channel/snr-spacing"
