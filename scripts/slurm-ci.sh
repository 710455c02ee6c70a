#!/usr/bin/env bash
# scripts/slurm-sweep.sh on a real Slurm: a one-node cluster on this machine runs a sweep as
# a job array, one task is cancelled mid-run and submitted again (it resumes), the shards are
# merged, and the merged runs.csv must equal a single-machine sweep of the same file byte for
# byte. Installs Debian's slurm-wlm and munge when they are missing (that needs root, as on a
# CI machine), starts munged, slurmctld and slurmd with a configuration in a temporary
# folder, and stops them afterwards. `.ci/run` calls it.
#
#   SHOAL_BIN=target/release/shoal bash scripts/slurm-ci.sh
#   ... bash scripts/slurm-ci.sh --write   # also times the 400-run loss sweep as arrays of
#                                          # 1 and 2 tasks into docs/clusters.md's slurm block
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/write-flag.sh "$@"
root="$PWD"
bin="$(realpath "${SHOAL_BIN:-${CARGO_TARGET_DIR:-target}/release/shoal}")"
[ -x "$bin" ] || { echo "no shoal binary at $bin: cargo build --release first" >&2; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  [ "$(id -u)" = 0 ] || { echo "needs slurm-wlm and munge (apt-get install slurm-wlm munge)" >&2; exit 1; }
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null 2>&1 \
    || { apt-get update -q >/dev/null && apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null; }
fi
[ "$(id -u)" = 0 ] || { echo "the one-node test cluster runs its daemons as root" >&2; exit 1; }

work="$(mktemp -d)"
export SLURM_CONF="$work/slurm.conf"
stop() {
  scontrol shutdown >/dev/null 2>&1 || true
  for p in "$work"/slurmctld.pid "$work"/slurmd.pid; do
    [ -s "$p" ] && kill "$(cat "$p")" 2>/dev/null || true
  done
  [ -n "${munge_pid:-}" ] && kill "$munge_pid" 2>/dev/null || true
  for _ in $(seq 100); do pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null || break; sleep 0.1; done
  rm -rf "$work"
}
trap stop EXIT

# munge: the key Slurm signs its messages with, and its daemon (unless one already runs).
if ! pgrep -x munged >/dev/null; then
  [ -s /etc/munge/munge.key ] || { mkdir -p /etc/munge && dd if=/dev/urandom bs=1024 count=1 of=/etc/munge/munge.key 2>/dev/null; }
  chown munge:munge /etc/munge/munge.key 2>/dev/null || true
  chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  rm -f /run/munge/munged.pid
  runuser -u munge -- munged
  for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
  munge_pid="$(cat /run/munge/munged.pid)"
fi

node="$(slurmd -C | sed -n 's/^\(NodeName=.*\)$/\1/p' | head -1)"
cat >"$SLURM_CONF" <<EOF
ClusterName=shoal-ci
SlurmctldHost=$(hostname -s)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
$node State=UNKNOWN
PartitionName=ci Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
mkdir -p "$work/state" "$work/spool"
slurmctld
slurmd
for _ in $(seq 100); do
  sinfo -h -o %t 2>/dev/null | grep -qx idle && break
  sleep 0.2
done
sinfo -h -o %t | grep -qx idle || { echo "the node did not come up:" >&2; tail -20 "$work"/slurm*.log >&2; exit 1; }

# A sweep long enough to cancel a task while it runs: the 100-AUV formation, 60 replications
# of 600 s (about 7 s a task at one CPU on two cores).
cat >"$work/sweep.toml" <<EOF
name = "slurm-ci"
scenario = "$root/scenarios/scale-100.toml"
replications = 60
EOF
export PATH="$(dirname "$bin"):$PATH"
out="$work/out"
submit() { sbatch --parsable --chdir="$work" --cpus-per-task=1 --output="$work/task-%A_%a.log" "$@"; }
# Waits until job $1 has left the queue (polling: `sbatch --wait` checks every few seconds).
wait_job() {
  while squeue -h -j "$1" 2>/dev/null | grep -q .; do sleep 0.05; done
}

job="$(submit --array=0-1 "$root/scripts/slurm-sweep.sh" "$work/sweep.toml" "$out")"
rows="$out/shard-1-of-2/runs.csv"
for _ in $(seq 600); do
  [ -s "$rows" ] && [ "$(wc -l <"$rows")" -ge 4 ] && break
  sleep 0.05
done
scancel "${job}_1"
wait_job "$job"
done_before="$(($(wc -l <"$rows") - 1))"
[ "$done_before" -ge 3 ] && [ "$done_before" -lt 30 ] \
  || { echo "task 1 was not cancelled mid-run ($done_before of 30 runs done)" >&2; exit 1; }
echo "task 1 cancelled after $done_before of its 30 runs; submitted again"
wait_job "$(submit --array=1 "$root/scripts/slurm-sweep.sh" "$work/sweep.toml" "$out" 2)"
[ "$(($(wc -l <"$rows") - 1))" -eq 30 ] || { echo "the resubmitted task did not finish its shard" >&2; exit 1; }

shoal merge "$out"/shard-*-of-2 --out "$out/merged"
shoal sweep "$work/sweep.toml" --out "$work/single" --quiet
cmp "$out/merged/runs.csv" "$work/single/runs.csv" \
  || { echo "merged shards differ from the single-machine sweep" >&2; exit 1; }
echo "Slurm: a 2-task array (one task cancelled and resubmitted), merged, equals the single-machine sweep byte for byte"

$write || exit 0
# Scaling: scenarios/loss-sweep.toml (1,200 runs) as an array of 1 task and of 2, one CPU a
# task, from submission to the merged runs.csv; five times each, alternating.
times=()
for rep in 1 2 3 4 5; do
  for n in 1 2; do
    rm -rf "$work/scale-$n"
    t0=$(date +%s.%N)
    wait_job "$(submit --array=0-$((n - 1)) "$root/scripts/slurm-sweep.sh" "$root/scenarios/loss-sweep.toml" "$work/scale-$n")"
    shoal merge "$work/scale-$n"/shard-*-of-$n --out "$work/scale-$n/merged" >/dev/null
    times+=("$n:$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$(date +%s.%N)")")
  done
done
cmp "$work/scale-1/merged/runs.csv" "$work/scale-2/merged/runs.csv"
model="$(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
python3 - "$(git -C "$root" rev-parse --short HEAD)" "$(nproc) cores, $model" "${times[@]}" <<'EOF' \
  | tee /dev/stderr | python3 "$root/results/block.py" "$root/docs/clusters.md" slurm --whole
import statistics, sys
rev, machine = sys.argv[1], sys.argv[2]
t = {n: sorted(float(s.split(":")[1]) for s in sys.argv[3:] if s.startswith(f"{n}:")) for n in (1, 2)}
ratios = sorted(a / b for a, b in zip(t[1], t[2]))
row = lambda n: f"{statistics.median(t[n]):.1f} s ({t[n][0]:.1f}–{t[n][-1]:.1f})"
print("\n".join([
    f"<!-- begin:slurm (written by `bash scripts/slurm-ci.sh --write`; commit {rev}, {machine}) -->",
    "| array | wall time, submission to merged runs.csv: median of 5 (range) | speed-up, median (range) |",
    "|---|---|---|",
    f"| 1 task (`--array=0`, 1 CPU) | {row(1)} | 1 |",
    f"| 2 tasks (`--array=0-1`, 1 CPU each) | {row(2)} | **{statistics.median(ratios):.2f}×** ({ratios[0]:.2f}–{ratios[-1]:.2f}) |",
    "<!-- end:slurm -->"]))
EOF
