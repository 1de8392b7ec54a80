// Runs every task of a sweep in this process, on a pool of threads, and
// collects what they emit. The `tapsim run` engine until the embedded server
// takes its place; it holds no physics itself (that is sim::TaskRun).
#ifndef TAPSIM_CLIENT_LOCAL_RUNNER_H_
#define TAPSIM_CLIENT_LOCAL_RUNNER_H_

#include <atomic>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/sweep/sample.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::client {

struct SweepResults {
  std::vector<sim::PointSummary> points;  // sorted by point
  std::vector<sim::Sample> samples;       // sorted by (point, tap)
};

// Runs spec's tasks on `workers` threads (at least 1). `on_tap` is called
// from worker threads after every tap; `cancel` (may be null) is polled
// between taps. The results do not depend on the number of workers.
absl::StatusOr<SweepResults> RunSweepLocally(const sim::SweepSpec& spec, int workers,
                                             const std::function<void()>& on_tap,
                                             const std::atomic<bool>* cancel);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_LOCAL_RUNNER_H_
