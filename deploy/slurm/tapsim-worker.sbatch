#!/bin/bash
# tapsim workers as a Slurm job: one tapsim-worker per Slurm task, one slot
# per CPU the task was given. Submit as many as the queue allows; each leases
# tasks from the lab's server, and exits by itself once the queue has been
# empty for TAPSIM_EXIT_WHEN_IDLE (so it gives its cores back).
#
#   export TAPSIM_SERVER=tapsim.lab.example:7070        # required
#   export TAPSIM_TOKEN_FILE=$HOME/.config/tapsim/worker.token TAPSIM_TLS_CA=/etc/tapsim/ca.crt
#   sbatch --nodes=4 --cpus-per-task=16 deploy/slurm/tapsim-worker.sbatch
#   sbatch --array=0-9 --cpus-per-task=4 deploy/slurm/tapsim-worker.sbatch
#
# No CPU count is written here: the site's default or the submitter's
# --cpus-per-task (and --ntasks-per-node) decide, and each worker takes
# SLURM_CPUS_PER_TASK slots (1 when unset). Each worker names itself
# slurm-<job id>-<node>-<task rank>, as `tapsim status` shows it; for an
# array, the job id is each element's own (SLURM_JOB_ID).
#
# Environment (sbatch passes the submitter's environment on):
#   TAPSIM_SERVER          HOST:PORT of the server's gRPC endpoint. Required:
#                          the job fails at once without it.
#   TAPSIM_TOKEN_FILE      file holding a worker token (tapsim-server token
#                          create --role worker); or TAPSIM_TOKEN, the token.
#   TAPSIM_TLS_CA          the lab CA's PEM file: connect over TLS.
#   TAPSIM_EXIT_WHEN_IDLE  default 10m: a worker with no task this long exits 0.
#   TAPSIM_GIVE_UP_AFTER   default 15m: a worker whose server has not answered
#                          this long exits 3 (the job FAILS, its log says why).
#   TAPSIM_WORKER          the tapsim-worker binary (default: the one on PATH).
#
# Signals. `--signal=TERM@120` (no "B:" prefix) makes slurmd send SIGTERM
# to the job step's processes, i.e. each tapsim-worker, 120 s before the
# wall time; so does `scancel --signal=TERM JOB` (and USR1 likewise). On it a
# worker stops leasing, checkpoints its tasks after their current tap, hands
# them back and exits 0: another job resumes them where they stopped. A plain
# `scancel JOB` (or a preemption) signals the job step too: each worker gets
# one SIGTERM and does the same, and Slurm sends SIGKILL only after the
# cluster's KillWait (30 s by default; srun says "Waiting up to 32 seconds
# for job step to finish"). A tap longer than that loses its progress since
# the last checkpoint (--checkpoint-every), never a sample already stored.
# (tests/deploy/slurm_test.py checks scancel --signal=TERM on a real Slurm.)
# Logs: tapsim-worker-<job id>_<array index>.log in the submit directory
# (the index reads 4294967294 for a job that is not an array element).
#SBATCH --job-name=tapsim-worker
#SBATCH --ntasks-per-node=1
#SBATCH --time=24:00:00
#SBATCH --signal=TERM@120
#SBATCH --output=tapsim-worker-%A_%a.log

set -euo pipefail
if [ -z "${TAPSIM_SERVER:-}" ]; then
  echo "tapsim-worker.sbatch: TAPSIM_SERVER is not set: export TAPSIM_SERVER=host:port" \
       "(the tapsim server's gRPC address) before sbatch" >&2
  exit 2
fi
export TAPSIM_SERVER
worker=${TAPSIM_WORKER:-tapsim-worker}
args=(--slots "${SLURM_CPUS_PER_TASK:-1}"
      --exit-when-idle "${TAPSIM_EXIT_WHEN_IDLE:-10m}"
      --give-up-after "${TAPSIM_GIVE_UP_AFTER:-15m}")
if [ -n "${TAPSIM_TOKEN_FILE:-}" ]; then args+=(--token-file "$TAPSIM_TOKEN_FILE"); fi
if [ -n "${TAPSIM_TLS_CA:-}" ]; then args+=(--tls-ca "$TAPSIM_TLS_CA"); fi

# One step, one worker per task. The id is computed inside each task (the
# single quotes keep the batch shell from expanding it), so every node and
# rank gets its own. --cpus-per-task is passed on explicitly: srun of Slurm
# 22.05 does not take it from the batch job's environment. `exec` leaves
# srun as the batch step's only process.
exec srun --kill-on-bad-exit=0 --cpus-per-task="${SLURM_CPUS_PER_TASK:-1}" \
  /bin/bash -c 'exec "$0" "$@" --id "slurm-${SLURM_JOB_ID}-${SLURMD_NODENAME}-${SLURM_PROCID}"' \
  "$worker" "${args[@]}"
