#!/bin/bash
# An endoswarm plan as a Slurm job array, sharded: task K of an array of N tasks
# (--array=0-(N-1)) runs plan indices K, K+N, K+2N, ... one after another.
#
#   sbatch --array=0-15%8 sweep.sbatch PLAN RESULTS             # 16 tasks, 8 at once
#   sbatch --array=0-2 sweep.sbatch PLAN RESULTS 12,40-41       # exactly these indices
#
# The second form is the resubmit line `endoswarm collect` prints for the
# missing indices; their entries are spread over the array's tasks the same way.
# docker/slurm/submit chooses N from a target wall time per task and submits
# collect.sbatch after the array (docs/cluster.md, "Slurm").
#
# ENDOSWARM (default: endoswarm on PATH) is the executable; ENDOSWARM_RUN_ARGS
# holds extra flags of `endoswarm run --plan` (e.g. "--trace --events").
#SBATCH --job-name=endoswarm
#SBATCH --cpus-per-task=1
#SBATCH --mem=512M
#SBATCH --time=01:00:00
#SBATCH --output=logs/%x-%A_%a.out
set -euo pipefail
usage="usage: sbatch --array=0-N sweep.sbatch PLAN RESULTS [INDICES]"
plan=${1:?$usage}
results=${2:?$usage}
indices=${3:-}
endoswarm=${ENDOSWARM:-endoswarm}
read -ra run_args <<<"${ENDOSWARM_RUN_ARGS:-}"
task=${SLURM_ARRAY_TASK_ID:?sweep.sbatch: not a task of a job array ($usage)}
tasks=${SLURM_ARRAY_TASK_COUNT:?sweep.sbatch: not a task of a job array}
if [[ ${SLURM_ARRAY_TASK_MIN:-0} != 0 || ${SLURM_ARRAY_TASK_MAX:-$((tasks - 1))} != $((tasks - 1)) ]]; then
  echo "sweep.sbatch: the array must be 0-$((tasks - 1)) (one range from 0), not" \
    "${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} with $tasks tasks" >&2
  exit 2
fi

if [[ -z $indices ]]; then
  # A retried or requeued task reruns its whole shard; each run rewrites its own file.
  exec "$endoswarm" run --plan "$plan" --out "$results" --shard "$task/$tasks" "${run_args[@]}"
fi

list=()
IFS=, read -ra parts <<<"$indices"
for part in "${parts[@]}"; do
  if [[ ! $part =~ ^([0-9]+)(-([0-9]+))?$ ]]; then
    echo "sweep.sbatch: '$indices' is not a list of indices and ranges (e.g. 12,40-41)" >&2
    exit 2
  fi
  first=${BASH_REMATCH[1]} last=${BASH_REMATCH[3]:-${BASH_REMATCH[1]}}
  for ((i = 10#$first; i <= 10#$last; i++)); do list+=("$i"); done
done
for ((k = task; k < ${#list[@]}; k += tasks)); do
  "$endoswarm" run --plan "$plan" --out "$results" --index "${list[k]}" "${run_args[@]}"
done
