#!/usr/bin/env bash
# Regenerates the tables in results/policies/README.md (run from the repository root).
set -euo pipefail
cols="formation_error_final_m settle_time_s topology_switches connected_fraction mean_lambda2 min_separation_m collisions"
echo "Controller on packet arrival only (as bundled):"
echo
bash results/table.sh scenarios/policy-lossy.toml "$cols" <<'ROWS'
topology.policy=fixed
topology.policy=range
topology.policy=hysteresis
topology.policy=knn
ROWS
echo
echo "Controller also re-evaluated at 10 Hz on time-aligned held data (controller.period_s=0.1):"
echo
bash results/table.sh scenarios/policy-lossy.toml "$cols" <<'ROWS'
topology.policy=fixed controller.period_s=0.1
topology.policy=range controller.period_s=0.1
topology.policy=hysteresis controller.period_s=0.1
topology.policy=knn controller.period_s=0.1
ROWS
