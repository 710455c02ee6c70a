#!/usr/bin/env bash
# Regenerates the table in results/channel/README.md (run from the repository root).
set -euo pipefail
bash results/table.sh scenarios/paper-formation.toml \
  "pdr formation_error_final_m settle_time_s min_separation_m collisions lost_channel lost_collision lost_half_duplex" <<'ROWS'
channel.file=../channel-models/ideal.toml
channel.file=../channel-models/bernoulli.toml
channel.file=../channel-models/bernoulli.toml controller.period_s=0.1
channel.file=../channel-models/bernoulli.toml controller.avoidance_input=measured
channel.file=../channel-models/gilbert-elliott.toml
channel.file=../channel-models/snr-threshold.toml
channel.file=../channel-models/snr-tdma.toml
channel.file=../channel-models/snr-ber.toml
ROWS
