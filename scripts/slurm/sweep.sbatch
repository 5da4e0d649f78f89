#!/bin/bash
# One shard of a gridnav experiment per array task:
#
#   sbatch --array=1-32 scripts/slurm/sweep.sbatch sweep.toml 32
#   gridnav eval merge shards/* --out sweep          # once every task is done
#
# Arguments: the experiment file, the number of shards N (the array's 1-N), and the folder the
# shards go to (default `shards`). Each task writes shards/K. A task that stopped (killed,
# timed out, its node lost) is run again by resubmitting its number, `--array=7`: it resumes
# where its runs.csv ends and writes the same bytes. Set GRIDNAV to the binary when it is not on
# PATH. The merged folder is byte for byte what one unsharded `gridnav eval` writes.
#SBATCH --job-name=gridnav-sweep
#SBATCH --array=1-32
#SBATCH --cpus-per-task=4
#SBATCH --output=gridnav-sweep-%A_%a.log
set -euo pipefail
experiment=${1:?give the experiment file}
shards=${2:?give the number of shards}
out=${3:-shards}
# gridnav's threads: the CPUs Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
mkdir -p "$out"
exec "${GRIDNAV:-gridnav}" eval --experiment "$experiment" \
    --shard "$SLURM_ARRAY_TASK_ID/$shards" --out "$out/$SLURM_ARRAY_TASK_ID" --resume --quiet
