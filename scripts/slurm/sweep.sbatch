#!/usr/bin/env bash
# One part of a `virtuesim sweep` per array task. Submit it with scripts/slurm/submit.sh
# (which also queues the merge), or by hand:
#   sbatch --array=1-N scripts/slurm/sweep.sbatch --weights generosity=0:8:9,honesty=0:40:5 --seeds 20 --out sweep-run
#   sbatch --dependency=afterok:<array job id> scripts/slurm/merge.sbatch sweep-run
# Every argument goes to `virtuesim sweep` (give --out: every task writes its part there and
# the merge reads it; it must be on a file system all nodes share). Task K of N writes
# OUT/part-K-of-N.json. VIRTUESIM names the program (default: virtuesim on PATH).
#SBATCH --job-name=virtuesim-sweep
#SBATCH --array=1-4
#SBATCH --cpus-per-task=1
#SBATCH --output=virtuesim-sweep-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=1-N}"
count=${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))}
exec "${VIRTUESIM:-virtuesim}" sweep "$@" \
    --shard "${SLURM_ARRAY_TASK_ID}/${count}" --jobs "${SLURM_CPUS_PER_TASK:-1}"
