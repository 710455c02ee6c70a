#!/usr/bin/env bash
# Writes the table in results/channel/README.md (run from the repository root; --check: fail
# if it is stale): the paper formation under each bundled channel model, 30 seeds a row,
# each row tested against the ideal channel (results/runs_table.py).
set -euo pipefail
cargo build --quiet --release ${SHOAL_FEATURES:+--features "$SHOAL_FEATURES"}
"${PYTHON:-python3}" results/runs_table.py --bin "${CARGO_TARGET_DIR:-target}/release/shoal" \
  scenarios/paper-formation.toml results/channel/README.md runs "$@" \
  --metric pdr --metric "formation_error_final_m=slot error at 300 s, m" \
  --metric "settle_time_s=settle time, s" --metric "min_separation_m=closest approach, m" \
  --metric "within_r=pairs within r" \
  --metric lost_channel --metric lost_collision --metric lost_half_duplex \
  --off "collisions=0=runs with a contact" --test formation_error_final_m --test min_separation_m <<'ROWS'
channel.file=../channel-models/ideal.toml
channel.file=../channel-models/bernoulli.toml
channel.file=../channel-models/bernoulli.toml controller.period_s=0.1
channel.file=../channel-models/bernoulli.toml controller.avoidance_input=measured
channel.file=../channel-models/gilbert-elliott.toml
channel.file=../channel-models/snr-threshold.toml
channel.file=../channel-models/snr-tdma.toml
channel.file=../channel-models/snr-ber.toml
ROWS
