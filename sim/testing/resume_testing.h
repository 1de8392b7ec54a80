// For the models' resume tests: a task stopped after its first step,
// checkpointed and resumed from the bytes to its end. Header-only; tests
// include it.
#ifndef TAPSIM_SIM_TESTING_RESUME_TESTING_H_
#define TAPSIM_SIM_TESTING_RESUME_TESTING_H_

#include <vector>

#include "gtest/gtest.h"
#include "sim/sweep/task_run.h"

namespace tapsim::sim {

// The samples of task `task` of `spec` taken from a run stopped after its
// first step and resumed from its checkpoint. Any error fails the test
// (non-fatally) and ends the collection, so the caller's size check against
// an uninterrupted run catches it.
inline std::vector<Sample> SamplesResumedAfterFirstStep(const SweepSpec& spec, int task) {
  std::vector<Sample> resumed;
  const SweepSink sink{[&](const Sample& s) { resumed.push_back(s); }, nullptr};
  auto run = TaskRun::Start(spec, task);
  EXPECT_TRUE(run.ok()) << run.status();
  if (!run.ok()) return resumed;
  const absl::Status first = run->Step(sink);
  EXPECT_TRUE(first.ok()) << first;
  if (!first.ok()) return resumed;
  auto again = TaskRun::Resume(spec, task, run->Checkpoint());
  EXPECT_TRUE(again.ok()) << again.status();
  if (!again.ok()) return resumed;
  while (!again->done()) {
    const absl::Status st = again->Step(sink);
    EXPECT_TRUE(st.ok()) << st;
    if (!st.ok()) break;
  }
  return resumed;
}

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_TESTING_RESUME_TESTING_H_
