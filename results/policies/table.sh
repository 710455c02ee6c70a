#!/usr/bin/env bash
# Writes the two tables in results/policies/README.md (run from the repository root;
# --check: fail if stale): each policy under 30 % loss, 100 seeds a row (a contact in a third
# of the runs needs about 70 to tell apart from one in a half), tested against
# `fixed` (results/runs_table.py); the controller on packet arrival (block runs), then also
# re-evaluated at 10 Hz (block runs-periodic).
set -euo pipefail
cargo build --quiet --release ${SHOAL_FEATURES:+--features "$SHOAL_FEATURES"}
table() {
  "${PYTHON:-python3}" results/runs_table.py --bin "${CARGO_TARGET_DIR:-target}/release/shoal" \
    scenarios/policy-lossy.toml results/policies/README.md --seeds 100 "$@" \
    --metric "formation_error_final_m=slot error at 300 s, m" --metric "settle_time_s=settle time, s" \
    --metric topology_switches --metric connected_fraction --metric mean_lambda2 \
    --metric "min_separation_m=closest approach, m" --metric "within_r=pairs within r" \
    --off "collisions=0=runs with a contact" --test formation_error_final_m --test min_separation_m
}
printf '%s\n' topology.policy={fixed,range,hysteresis,knn} | table runs "$@"
printf '%s controller.period_s=0.1\n' topology.policy={fixed,range,hysteresis,knn} | table runs-periodic "$@"
