#!/usr/bin/env bash
# Submits a sharded sweep to Slurm: an array of N tasks (scripts/slurm/sweep.sbatch), then
# the merge (scripts/slurm/merge.sbatch) as a job that starts once every task succeeded.
#   scripts/slurm/submit.sh N OUT [--wait] -- SWEEP ARGS...
# e.g. scripts/slurm/submit.sh 8 runs/dose -- --weights generosity=0:8:9,honesty=0:40:5 --seeds 20
# Prints the two job ids; with --wait, returns when the merge has ended, with its exit status.
# Extra sbatch options (partition, account, time): SBATCH_PARTITION, SBATCH_ACCOUNT,
# SBATCH_TIMELIMIT, ... are read by sbatch itself.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
n=${1:?usage: submit.sh N OUT [--wait] -- SWEEP ARGS...}
out=${2:?usage: submit.sh N OUT [--wait] -- SWEEP ARGS...}
shift 2
wait=()
if [ "${1:-}" = "--wait" ]; then
    wait=(--wait)
    shift
fi
[ "${1:-}" = "--" ] && shift
mkdir -p "$out"
array=$(sbatch --parsable --array="1-$n" --output="$out/slurm-%A_%a.out" \
    "$here/sweep.sbatch" "$@" --out "$out")
array=${array%%;*}
echo "sweep array job $array ($n tasks)"
status=0
merge=$(sbatch --parsable "${wait[@]}" --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --output="$out/slurm-merge-%j.out" "$here/merge.sbatch" "$out" "$n") || status=$?
echo "merge job ${merge%%;*} (after $array)"
exit "$status"
