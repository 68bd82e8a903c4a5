#!/bin/bash
# Workers as a Slurm job array pointed at a running sowsim server:
#   sbatch --array=1-16 deploy/slurm/sowsim-workers.sbatch http://server:8080
# Each task runs one worker with the task's cores; when Slurm ends the task (time limit or scancel)
# the worker gets SIGTERM, gives its job back, and the server leases it again. The directives below
# are defaults: options given to sbatch win (e.g. --cpus-per-task=1 on a small node).
#
# Environment (sbatch passes the submitter's environment to the task):
#   SOWSIM_WORKER_BIN  the worker executable (default /opt/sowsim/bin/sowsim-worker)
#   SOWSIM_TOKEN_FILE  a file with a worker=<token> line (default ~/.config/sowsim/tokens)
#   SOWSIM_WORKER_ARGS more worker options, e.g. "--max-jobs 4 --verbose"
# tests/integration/slurm_sweep_test.py runs this array under a real slurmctld/slurmd
# (deploy/slurm/local_slurm.sh) until a sweep completes.
#SBATCH --job-name=sowsim-worker
#SBATCH --cpus-per-task=8
#SBATCH --time=08:00:00
#SBATCH --signal=TERM@60
set -euo pipefail
server=${1:?usage: sbatch --array=1-N sowsim-workers.sbatch SERVER_URL}
worker=${SOWSIM_WORKER_BIN:-/opt/sowsim/bin/sowsim-worker}
token_file=${SOWSIM_TOKEN_FILE:-$HOME/.config/sowsim/tokens}
if [ ! -x "$worker" ]; then
  echo "sowsim-workers.sbatch: no executable worker at $worker (set SOWSIM_WORKER_BIN)" >&2
  exit 2
fi
if [ ! -r "$token_file" ]; then
  echo "sowsim-workers.sbatch: cannot read the token file $token_file (set SOWSIM_TOKEN_FILE)" >&2
  exit 2
fi
# A job submitted without --array still gets a stable id.
task_id=${SLURM_ARRAY_TASK_ID:-0}
array_id=${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}
# --cpu-bind=cores keeps the OpenMP threads on the task's cores where the cluster binds tasks; a
# cluster without a binding plugin says so and runs unbound.
# shellcheck disable=SC2086 # SOWSIM_WORKER_ARGS is a list of options
exec srun --ntasks=1 --cpu-bind=cores "$worker" --server "$server" --token-file "$token_file" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --worker-id "slurm-${array_id}-${task_id}" \
  ${SOWSIM_WORKER_ARGS:-}
