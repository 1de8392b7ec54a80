#!/bin/bash
# tapsim workers as a Slurm job: one worker per node, one slot per core it
# was given. Submit as many as the queue allows; each leases tasks from the
# lab's server until its wall time.
#
#   sbatch --nodes=4 deploy/slurm/tapsim-worker.sbatch
#
# Before the wall time, Slurm sends SIGTERM (--signal below: 120 s ahead):
# the worker checkpoints its running tasks and gives them back, so another
# job resumes them where they stopped. Nothing measured is lost.
#SBATCH --job-name=tapsim-worker
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=16
#SBATCH --time=24:00:00
#SBATCH --signal=TERM@120
#SBATCH --output=tapsim-worker-%j.log

set -euo pipefail
: "${TAPSIM_SERVER:=tapsim.lab.example:7070}"
export TAPSIM_SERVER

# srun forwards the job's signals to the worker it starts; `exec` keeps the
# batch shell out of the way.
exec srun --kill-on-bad-exit=0 tapsim-worker --slots "${SLURM_CPUS_PER_TASK:-1}" \
  --id "slurm-${SLURM_JOB_ID}-$(hostname -s)"
