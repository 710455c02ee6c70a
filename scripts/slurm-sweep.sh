#!/usr/bin/env bash
# Runs a shoal sweep as a Slurm job array: task I of N takes every run whose index modulo N
# is I (shoal reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT) and writes its own
# directory. Merge the shards when every task is done.
#
#   sbatch --array=0-7 scripts/slurm-sweep.sh scenarios/loss-sweep.toml results/loss-sweep
#   shoal merge results/loss-sweep/shard-*-of-8 --out results/loss-sweep/merged
#
# A task that was preempted or timed out can simply be submitted again: --resume skips the
# runs its directory already holds.
#SBATCH --job-name=shoal-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=shoal-sweep-%A_%a.log
set -euo pipefail
sweep="$1"
out="$2"
shard_dir="$out/shard-${SLURM_ARRAY_TASK_ID}-of-${SLURM_ARRAY_TASK_COUNT}"
shoal sweep "$sweep" --out "$shard_dir" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --quiet
