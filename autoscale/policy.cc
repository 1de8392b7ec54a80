#include "autoscale/policy.h"

#include <algorithm>

namespace tapsim::autoscale {

int JobsToSubmit(const ScalePolicy& policy, const ScaleInput& in) {
  if (in.queued_tasks <= 0 || !in.queued_last_poll || in.jobs_pending > 0) return 0;
  const int64_t per_job = std::max(1, policy.slots_per_job);
  const int64_t wanted = (in.queued_tasks + per_job - 1) / per_job;
  const int64_t room = std::max(0, policy.max_jobs - in.jobs_active);
  return static_cast<int>(
      std::min<int64_t>({wanted, room, std::max(0, policy.max_submit_per_poll)}));
}

}  // namespace tapsim::autoscale
