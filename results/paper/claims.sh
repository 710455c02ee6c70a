#!/usr/bin/env bash
# Writes the `claims` table in results/paper/REPRODUCTION.md (run from the repository root;
# --check: fail if it is stale): the paper formation's single-run claims (control cost under
# loss, pinning a second follower, the observer in the loop) over 30 seeds a row, each seed
# moving the followers' starts by up to 2 m per axis and adding 0.02 m of ranging noise as
# scenarios/paper-seeds.toml does; every row tested against the first (results/runs_table.py).
set -euo pipefail
cargo build --quiet --release ${SHOAL_FEATURES:+--features "$SHOAL_FEATURES"}
"${PYTHON:-python3}" results/runs_table.py --bin "${CARGO_TARGET_DIR:-target}/release/shoal" \
  scenarios/paper-formation.toml results/paper/REPRODUCTION.md claims "$@" \
  --set placement.jitter_m=2 --set estimator.noise_m=0.02 \
  --metric "control_cost=J (Eq. 14)" --metric "control_effort=effort ∫Σ‖T‖² dt, N²·s" \
  --metric "settle_time_s=settle time, s" --metric "formation_error_final_m=slot error at 300 s, m" \
  --metric "min_separation_m=closest approach, m" --metric "within_r=pairs within r" \
  --off "collisions=0=runs with a contact" \
  --test control_cost --test control_effort --test settle_time_s --test formation_error_final_m <<'ROWS'
none
channel.file=../channel-models/bernoulli.toml
topology.pinned=[1,3]
observer.enabled=true observer.use_for_control=true
ROWS
