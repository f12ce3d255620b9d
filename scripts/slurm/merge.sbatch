#!/usr/bin/env bash
# The merge step of a sharded sweep: `virtuesim merge OUT/part-*-of-N.json --out OUT`, queued
# after the array job with --dependency=afterok:<id> (scripts/slurm/submit.sh does this).
# Usage: sbatch --dependency=afterok:<id> scripts/slurm/merge.sbatch OUT N
#SBATCH --job-name=virtuesim-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=virtuesim-merge-%j.out
set -euo pipefail
out=${1:?usage: merge.sbatch OUT N}
n=${2:?usage: merge.sbatch OUT N}
parts=()
for k in $(seq 1 "$n"); do
    parts+=("$out/part-$k-of-$n.json")
done
# A missing part is reported by merge (exit 2) with the command that reruns it.
exec "${VIRTUESIM:-virtuesim}" merge "${parts[@]}" --out "$out"
