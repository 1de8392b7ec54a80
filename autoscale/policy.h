// When tapsim-autoscale submits Slurm jobs of workers: a pure function of
// what it saw, so that the rule is tested without Slurm or a server.
//
//   ScaleInput in{.queued_tasks = 12, .queued_last_poll = true,
//                 .jobs_pending = 0, .jobs_active = 1};
//   int n = JobsToSubmit(policy, in);   // sbatch n times
#ifndef TAPSIM_AUTOSCALE_POLICY_H_
#define TAPSIM_AUTOSCALE_POLICY_H_

#include <cstdint>

namespace tapsim::autoscale {

struct ScalePolicy {
  // Jobs of workers (ours, by job name) pending or running at once, at most.
  int max_jobs = 4;
  // Worker slots one job brings (its --cpus-per-task x tasks): how many
  // queued tasks one job takes.
  int slots_per_job = 1;
  // Jobs submitted per poll, at most: the queue is looked at again before more.
  int max_submit_per_poll = 4;
};

struct ScaleInput {
  // Tasks waiting for a lease now (Task.State QUEUED over every unfinished run).
  int64_t queued_tasks = 0;
  // Whether tasks were waiting at the previous poll too. A free slot leases
  // a task within its long poll, so tasks still waiting a poll later mean no
  // slot is free; one sighting alone (a task just released, about to be
  // leased again) is not enough.
  bool queued_last_poll = false;
  // Our jobs Slurm has not started yet, and all of ours pending or running.
  int jobs_pending = 0;
  int jobs_active = 0;
};

// How many jobs to submit now: none while nothing waits, while it has waited
// only one poll, or while one of our jobs is still pending (its slots are on
// their way); else enough for the waiting tasks, within max_jobs and
// max_submit_per_poll. Idle workers exit by themselves (--exit-when-idle):
// this never cancels a job.
int JobsToSubmit(const ScalePolicy& policy, const ScaleInput& in);

}  // namespace tapsim::autoscale

#endif  // TAPSIM_AUTOSCALE_POLICY_H_
