#!/bin/bash
# Gathers an endoswarm sweep once its array has ended, however it ended:
#
#   sbatch --dependency=afterany:ARRAY_JOB_ID collect.sbatch PLAN RESULTS
#
# Standard output (logs/endoswarm-collect-JOB.out) is `endoswarm collect --json`:
# the sweep's statistics, or, when runs are missing, a report listing them with
# "resubmit", the sbatch line that runs exactly those; the job then exits with
# status 2 (FAILED in squeue/sacct). With ENDOSWARM_INTO=http://HOST:PORT the
# results also go into a running service (ENDOSWARM_TOKEN if it has a token).
#SBATCH --job-name=endoswarm-collect
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:30:00
#SBATCH --output=logs/%x-%j.out
#SBATCH --error=logs/%x-%j.err
set -euo pipefail
usage="usage: sbatch --dependency=afterany:JOB collect.sbatch PLAN RESULTS"
plan=${1:?$usage}
results=${2:?$usage}
endoswarm=${ENDOSWARM:-endoswarm}
into=()
[[ -n ${ENDOSWARM_INTO:-} ]] && into=(--into "$ENDOSWARM_INTO")
exec "$endoswarm" collect --plan "$plan" "$results" --json "${into[@]}"
