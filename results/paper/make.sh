#!/usr/bin/env bash
# Regenerates the figures and summaries in results/paper/ from the bundled scenarios:
#   bash results/paper/make.sh        (from the repository root)
# Each run's large or wall-clock files (time series, manifest) are not kept; rerunning the
# scenario with the same seed recreates them byte for byte.
set -euo pipefail
# With PDF figures too (feature pdf), as a paper takes them.
cargo build --quiet --release --features pdf
bin="${CARGO_TARGET_DIR:-target}/release/shoal"
for s in formation sinusoid; do
  dir="results/paper/$s"
  rm -rf "$dir"
  "$bin" run "scenarios/paper-$s.toml" --out "$dir" >/dev/null
  # The formation also as an animation (README shows it).
  "$bin" plot "$dir" $([ "$s" = formation ] && echo --animate) >/dev/null
  rm -f "$dir"/timeseries.csv "$dir"/topology.csv "$dir"/links.csv "$dir"/latency.csv "$dir"/manifest.json
done
echo "wrote results/paper/formation and results/paper/sinusoid"
