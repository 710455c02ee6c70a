#!/usr/bin/env bash
# Runs a shoal sweep as a Slurm job array: task I of N takes every run whose index modulo N
# is I and writes its own directory, OUT/shard-I-of-N. Merge the shards when every task is
# done (docs/clusters.md).
#
#   sbatch --array=0-7 scripts/slurm-sweep.sh scenarios/loss-sweep.toml results/loss-sweep
#   shoal merge results/loss-sweep/shard-*-of-8 --out results/loss-sweep/merged
#
# A task that was cancelled, preempted or timed out is submitted again on its own, with the
# array's size as a third argument (a one-task array cannot know it), and resumes: --resume
# skips the runs its directory already holds.
#
#   sbatch --array=3 scripts/slurm-sweep.sh scenarios/loss-sweep.toml results/loss-sweep 8
#
# `shoal` must be on PATH where the tasks run; --cpus-per-task is the runs each task runs at
# once (`--jobs`).
#SBATCH --job-name=shoal-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=shoal-sweep-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  echo "usage: sbatch --array=0-N-1 scripts/slurm-sweep.sh SWEEP OUT [N]" >&2
  exit 2
fi
sweep="$1"
out="$2"
count="${3:-${SLURM_ARRAY_TASK_COUNT:?not in a job array: submit with sbatch --array}}"
shard="${SLURM_ARRAY_TASK_ID:?not in a job array: submit with sbatch --array}/$count"
shoal sweep "$sweep" --out "$out/shard-${SLURM_ARRAY_TASK_ID}-of-$count" --shard "$shard" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --quiet
