#!/usr/bin/env bash
# The sweep experiments in results/ (issue 16 item 4, and DPC under loss): for each, the
# sweep of scenarios/<sweep>.toml into results/<folder>/<name>/ (runs.csv and figures) and
# its table in results/<folder>/README.md (or the file DOC names), between `begin:<name>`
# and `end:<name>`; and the tables of single scenarios over 30 seeds in results/channel,
# results/policies and results/paper/REPRODUCTION.md.
#
#   bash results/experiments.sh           regenerates them all
#   bash results/experiments.sh --check   reruns the first replication of every point of
#                                         every sweep (--shard 0/R: one run a point) and fails
#                                         if a rerun row is not in the kept runs.csv byte for
#                                         byte, or if a table differs from what the kept
#                                         runs.csv gives (CI)
#   bash results/experiments.sh --check-full  the same, rerunning every run of every sweep
#   bash results/experiments.sh --plots   redraws the figures from the runs.csv kept (after a
#                                         change to `shoal plot` alone)
#   bash results/experiments.sh --tables  rewrites the tables from the runs.csv kept (after a
#                                         change to the statistics alone; the single-scenario
#                                         tables, which keep no runs, are rerun)
#   bash results/experiments.sh --master-seed N
#                                         reruns every experiment on another seed list (each
#                                         sweep with master_seed N, each single-scenario table
#                                         on its stream from N) and prints the tables, writing
#                                         nothing: a claim rechecked on fresh seeds
#
# --check also reruns one claim per folder on a second seed list (results/fresh_claims.py)
# and fails if its verdict flips, and fails where a page's prose quotes a number its tables
# no longer show (results/prose_check.py).
#
# Run from the repository root; the tables are written by results/sweep_table.py.
set -euo pipefail
check=false full=false plots=false tables=false reseed=""
[ "${1:-}" = "--check" ] && check=true
[ "${1:-}" = "--check-full" ] && check=true full=true
[ "${1:-}" = "--plots" ] && plots=true
[ "${1:-}" = "--tables" ] && tables=true
if [ "${1:-}" = "--master-seed" ]; then
  reseed="${2:?--master-seed N: give the master seed}"
  [[ "$reseed" =~ ^[0-9]+$ ]] || { echo "--master-seed $reseed: a whole number" >&2; exit 2; }
fi
# Figures with PDFs too (feature pdf) when writing; a check compares tables only. The
# scripts this one calls build the same binary (SHOAL_FEATURES).
$check || export SHOAL_FEATURES=pdf
cargo build --quiet --release ${SHOAL_FEATURES:+--features "$SHOAL_FEATURES"}
# The tables are shoal table's (results/sweep_table.py lays them out; no SciPy needed).
py="${PYTHON:-python3}"
bin="${CARGO_TARGET_DIR:-target}/release/shoal"

# rerun SWEEP KEPT OUT: reruns scenarios/SWEEP.toml into OUT (with --check, one replication
# of every point; with --check-full, every run) and fails unless each rerun row is in
# KEPT/runs.csv exactly (and, rerun whole, the two files are equal).
rerun() {
  local sweep=$1 kept=$2 out=$3 reps
  if $full; then
    "$bin" sweep "scenarios/$sweep.toml" --out "$out" --quiet >/dev/null
    cmp "$out/runs.csv" "$kept/runs.csv"
    return
  fi
  # Every planned run has its row (no point or replication added or dropped since)...
  local planned kept_ids
  planned="$("$bin" sweep "scenarios/$sweep.toml" --list | awk '{print $2}' | sort)"
  kept_ids="$(tail -n +2 "$kept/runs.csv" | cut -d, -f1 | sort)"
  if [ "$planned" != "$kept_ids" ]; then
    echo "$kept/runs.csv does not hold the runs scenarios/$sweep.toml plans; run bash results/experiments.sh" >&2
    return 1
  fi
  # ... and a sample of them comes out the same.
  reps="$(sed -n 's/^replications *= *\([0-9]*\).*/\1/p' "scenarios/$sweep.toml")"
  "$bin" sweep "scenarios/$sweep.toml" --out "$out" --quiet --shard "0/$reps" >/dev/null
  cmp <(head -1 "$out/runs.csv") <(head -1 "$kept/runs.csv")
  if tail -n +2 "$out/runs.csv" | grep -vxFf "$kept/runs.csv" >&2; then
    echo "$kept/runs.csv is stale: the rows above came out differently; run bash results/experiments.sh" >&2
    return 1
  fi
}

# [DOC=FILE] experiment FOLDER SWEEP NAME PLOT-ARGS... -- TABLE-ARGS...
# (the table goes into results/FOLDER/DOC, README.md unless DOC says otherwise)
experiment() {
  local folder=$1 sweep=$2 name=$3
  shift 3
  local plot=()
  while [ "$1" != "--" ]; do plot+=("$1"); shift; done
  shift
  local readme="results/$folder/${DOC:-README.md}" kept="results/$folder/$name" out
  if [ -n "$reseed" ]; then
    out="$(mktemp -d)"
    "$py" results/reseed.py "scenarios/$sweep.toml" "$reseed" "$out/sweep.toml"
    "$bin" sweep "$out/sweep.toml" --out "$out/runs" --quiet >/dev/null
    "$py" results/sweep_table.py "$out/runs/runs.csv" "$readme" "$name" --bin "$bin" --print "$@"
    rm -rf "$out"
  elif $plots; then
    "$bin" plot "$kept" "${plot[@]}" >/dev/null
  elif $tables; then
    "$py" results/sweep_table.py "$kept/runs.csv" "$readme" "$name" --bin "$bin" "$@"
  elif $check; then
    out="$(mktemp -d)"
    rerun "$sweep" "$kept" "$out"
    "$py" results/sweep_table.py "$kept/runs.csv" "$readme" "$name" --bin "$bin" --check "$@"
    rm -rf "$out"
  else
    rm -rf "$kept"
    "$bin" sweep "scenarios/$sweep.toml" --out "$kept" --quiet
    "$bin" plot "$kept" "${plot[@]}" >/dev/null
    rm -f "$kept/manifest.json"   # wall-clock times: regenerate rather than commit
    "$py" results/sweep_table.py "$kept/runs.csv" "$readme" "$name" --bin "$bin" "$@"
  fi
}

experiment dpc dpc-obstacles-loss loss \
  --x channel.p --group planner.kind --metric pi_broken_s --metric collisions \
  --metric min_separation_m --metric formation_error_final_m --metric leader_goal_error_m -- \
  --by planner.kind,channel.p --metric "pi_broken_s=π broken, s" --metric collisions \
  --metric "min_separation_m=closest approach, m" --metric "formation_error_final_m=slot error at the end, m" \
  --off "pi_broken_s=0=runs that break π" --off "collisions=0=runs with a contact" \
  --off "formation_error_final_m,leader_goal_error_m=1=runs ending over 1 m off" \
  --compare planner.kind=independent --compare channel.p=0.0 \
  --test pi_broken_s --test min_separation_m --test formation_error_final_m

DOC=FINDINGS.md experiment channel loss-sweep loss --x channel.p --group topology.policy -- \
  --by channel.p,topology.policy --metric "formation_error_final_m=slot error at 300 s, m" \
  --metric "collisions=contacts" --metric "within_r=pairs within r" --metric "settle_time_s=settle time, s" \
  --metric connected_fraction --off "collisions=0=runs with a contact" --compare topology.policy=fixed \
  --test formation_error_final_m --test within_r

DOC=FINDINGS.md experiment channel snr-spacing-sweep snr-spacing --x formation.scale --group topology.policy -- \
  --by formation.scale,topology.policy --metric "formation_error_final_m=slot error at 400 s, m" --metric pdr \
  --compare topology.policy=fixed --test formation_error_final_m

experiment mac mac-load-sweep load \
  --x traffic.rate_hz --group channel.mac --metric packets_delivered --metric energy_per_delivered_bit_j \
  --metric lost_collision --metric mac_dropped -- \
  --by traffic.rate_hz,channel.mac --metric "packets_delivered=delivered receptions" \
  --metric "energy_per_delivered_bit_j=energy per delivered bit, J" --metric "lost_collision=lost to collisions" \
  --metric "mac_dropped=dropped by the MAC" --compare channel.mac=aloha \
  --test packets_delivered --test energy_per_delivered_bit_j

experiment mac mac-formation-sweep formation \
  --x beacon.period_s --group channel.mac --metric formation_error_final_m --metric pdr \
  --metric energy_total_j -- \
  --by beacon.period_s,channel.mac --metric "formation_error_final_m=slot error at 300 s, m" \
  --metric "settle_time_s=settle time, s" --metric pdr --metric "collisions=contacts" \
  --metric "energy_total_j=energy, all modems, J" --off "collisions=0=runs with a contact" \
  --compare channel.mac=aloha --test formation_error_final_m --test energy_total_j

# Each against the scenario as bundled (its value: the third field).
for c in period:controller.period_s:0.0 beacon:beacon.period_s:1.0 thrust:vehicle.max_force_n:50.0 avoid:controller.k_avoid:1.0; do
  IFS=: read -r name key base <<<"$c"
  DOC=FINDINGS.md experiment channel "contact-$name" "contact-$name" --x "$key" --metric collisions -- \
    --by "$key" --metric collisions --metric "within_r=pairs within r" --metric "min_separation_m=closest approach, m" \
    --off "collisions=0=runs with a contact" --compare "$key=$base" --test min_separation_m --test within_r
done

# Tables of single scenarios over 30 seeds a row (results/runs_table.py).
$plots || for t in channel/table policies/table paper/claims; do
  PYTHON="$py" bash "results/$t.sh" $($check && echo --check) ${reseed:+--master-seed "$reseed" --print}
done

bound="$("$py" results/delay/bound.py "$bin" $($check || $plots || [ -n "$reseed" ] && echo --check))"
experiment delay delay-bitrate bitrate --mark-x "$bound=shoal check's delay bound" \
  --x channel.bitrate_bps --metric formation_error_final_m --metric collisions \
  --metric settle_time_s --metric latency_p50_s -- \
  --by channel.bitrate_bps --metric "latency_p50_s=latency, s" \
  --metric "formation_error_final_m=slot error at 300 s, m" --metric "settle_time_s=settle time, s" \
  --metric collisions --metric "min_separation_m=closest approach, m" \
  --off "collisions=0=runs with a contact" --compare channel.bitrate_bps=5400.0 \
  --test formation_error_final_m --test min_separation_m

experiment delay delay-80bps remedies \
  --x controller.kp --group beacon.bits --metric formation_error_final_m --metric collisions -- \
  --by beacon.bits,controller.kp --metric "formation_error_final_m=slot error at 600 s, m" \
  --metric "settle_time_s=settle time, s" --metric collisions \
  --off "collisions=0=runs with a contact" --compare beacon.bits=256 --compare controller.kp=0.3 \
  --test formation_error_final_m

experiment estimator estimator-noise grid \
  --x estimator.initial_error_m --group estimator.noise_m --metric formation_error_final_m \
  --metric estimation_error_final_m --metric collisions --metric leader_goal_error_m -- \
  --by estimator.noise_m,estimator.initial_error_m --metric "estimation_error_final_m=estimation error at 300 s, m" \
  --metric "formation_error_final_m=slot error at 300 s, m" --metric "leader_goal_error_m=leader from its goal, m" \
  --metric collisions --off "collisions=0=runs with a contact" \
  --compare estimator.noise_m=0.0 --compare estimator.initial_error_m=0.0 \
  --test estimation_error_final_m --test formation_error_final_m --test leader_goal_error_m

# The swarm as it grows: spaced beyond the avoidance radius, and packed to it with the
# avoidance term on estimated or on measured positions.
scale_metrics=(--metric "formation_error_final_m=slot error at 600 s, m"
  --metric "formation_error_rms_m=RMS slot error, m" --metric "settle_time_s=settle time, s"
  --metric "estimation_error_final_m=estimation error at 600 s, m"
  --metric "min_separation_m=closest approach, m" --metric "within_r=pairs within r" --metric collisions
  --metric connected_fraction --off "collisions=0=runs with a contact" --off "within_r=0=runs with a pair within r"
  --test formation_error_rms_m --test estimation_error_final_m --test min_separation_m)
scale_plot=(--x swarm.followers --metric formation_error_final_m --metric formation_error_rms_m
  --metric estimation_error_final_m --metric min_separation_m --metric within_r --metric collisions)
experiment scale scale-sweep size "${scale_plot[@]}" -- \
  --by swarm.followers "${scale_metrics[@]}" --compare swarm.followers=9
experiment scale scale-dense-sweep dense "${scale_plot[@]}" --group controller.avoidance_input -- \
  --by controller.avoidance_input,swarm.followers "${scale_metrics[@]}" \
  --compare swarm.followers=9 --compare controller.avoidance_input=estimate

experiment observer observer-loss loss \
  --x channel.p --group observer.use_for_control --metric observer_error_final_m \
  --metric observer_settle_s --metric formation_error_final_m --metric leader_accel_max_mps2 -- \
  --by observer.use_for_control,channel.p --metric "observer_error_final_m=observer error at 300 s, m" \
  --metric "observer_settle_s=observer settles (< 10⁻³ m), s" --metric "observer_t0_s=T0, s" \
  --metric "leader_accel_max_mps2=leader's peak acceleration, m/s²" \
  --metric "formation_error_final_m=slot error at 300 s, m" --metric collisions \
  --compare observer.use_for_control=false --compare channel.p=0.0 \
  --test observer_error_final_m --test formation_error_final_m

experiment observer observer-t0 t0 \
  --x observer.initial_error_m --metric observer_settle_s --metric observer_error_final_m -- \
  --by observer.initial_error_m --metric "observer_settle_s=error below 1 cm from, s" \
  --metric "observer_t0_s=T0, s" --metric "observer_error_final_m=observer error at 2,200 s, m" \
  --metric "leader_accel_max_mps2=leader's peak acceleration, m/s²" \
  --off "observer_settle_s=observer_t0_s=runs with the error above 1 cm after T0" \
  --compare observer.initial_error_m=1.0 --test observer_settle_s --test observer_error_final_m

# What the ocean does to the swarm (issue 27): each sweep's runs through the rays against the
# same setups on straight lines, per ocean (the runs have their own seeds: Mann–Whitney).
for s in formation swarm; do
  experiment ocean "ocean-$s-sweep" "$s" \
    --x channel.propagation --group channel.file --metric estimation_error_final_m \
    --metric formation_error_final_m --metric pdr -- \
    --by channel.file,channel.propagation --metric "pdr=delivery ratio" \
    --metric "topology_switches=topology switches" \
    --metric "estimation_error_final_m=estimation error at the end, m" \
    --metric "formation_error_final_m=formation error at the end, m" \
    --metric "formation_error_rms_m=RMS formation error, m" --metric "collisions=contacts" \
    --off "collisions=0=runs with a contact" --compare channel.propagation=thorp \
    --test pdr --test estimation_error_final_m --test formation_error_final_m --test formation_error_rms_m
done

# What the sea floor does to a swarm (issue 48): fifty nodes over the ridge against the same
# nodes over a flat seabed, paired by seed.
experiment bathymetry bathymetry-ridge-sweep ridge \
  --x channel.file --metric pdr --metric lost_range --metric lost_collision -- \
  --by channel.file --metric "pdr=delivery ratio" --metric "lost_range=receptions out of reach" \
  --metric "lost_collision=receptions lost to collisions" --metric "latency_p50_s=median latency, s" \
  --metric "connected_fraction=time connected" --metric "mean_lambda2=mean algebraic connectivity" \
  --compare channel.file=../channel-models/ocean-summer.toml \
  --test pdr --test lost_range --test lost_collision --test connected_fraction --test mean_lambda2

if $check; then
  "$py" results/fresh_claims.py --bin "$bin"
  "$py" results/prose_check.py
  echo "results/ experiments are current"
elif [ -n "$reseed" ]; then echo "printed the experiments on master seed $reseed (nothing written)"
elif $plots; then echo "redrew the figures in results/"
elif $tables; then echo "rewrote the tables in results/"
else echo "wrote the experiments in results/"; fi
