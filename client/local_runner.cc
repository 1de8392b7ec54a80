#include "client/local_runner.h"

#include <algorithm>
#include <thread>

#include "absl/synchronization/mutex.h"
#include "sim/sweep/task_run.h"

namespace tapsim::client {

absl::StatusOr<SweepResults> RunSweepLocally(const sim::SweepSpec& spec, int workers,
                                             const std::function<void()>& on_tap,
                                             const std::atomic<bool>* cancel) {
  const int tasks = sim::TaskCount(spec);
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  absl::Mutex mu;
  SweepResults results;
  absl::Status first_error;

  const sim::SweepSink sink{[&](const sim::Sample& s) {
                              absl::MutexLock lock(&mu);
                              results.samples.push_back(s);
                            },
                            [&](const sim::PointSummary& p) {
                              absl::MutexLock lock(&mu);
                              results.points.push_back(p);
                            }};
  auto stop = [&] { return failed.load() || (cancel != nullptr && cancel->load()); };
  auto work = [&] {
    for (int task = next++; task < tasks && !stop(); task = next++) {
      absl::Status st = sim::RunTask(
          spec, task, sink,
          [&](const sim::TaskRun&) {
            if (on_tap) on_tap();
          },
          stop);
      if (!st.ok()) {
        absl::MutexLock lock(&mu);
        if (first_error.ok() && !(st.code() == absl::StatusCode::kCancelled && failed.load())) {
          first_error = st;
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::clamp(workers, 1, std::max(1, tasks));
  for (int i = 1; i < n; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (!first_error.ok()) return first_error;
  if (cancel != nullptr && cancel->load()) return absl::CancelledError("cancelled");

  std::sort(results.points.begin(), results.points.end(),
            [](const auto& a, const auto& b) { return a.point < b.point; });
  std::sort(results.samples.begin(), results.samples.end(), [](const auto& a, const auto& b) {
    return a.point != b.point ? a.point < b.point : a.tap < b.tap;
  });
  return results;
}

}  // namespace tapsim::client
