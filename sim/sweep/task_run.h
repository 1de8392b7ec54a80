// Runs one task of a sweep: under the independent protocol one intensity
// point (a fresh deposit, equilibration taps, averaging taps), under the
// annealing protocol every point in order on one bed. Emits each measured
// Sample and each finished point's PointSummary through callbacks; a summary
// carries the point's final packing (PointSummary::final_packing, made only
// when on_summary is set). No I/O, no clocks, no threads: the caller decides
// where things go and when to stop.
//
//   TAPSIM_ASSIGN_OR_RETURN(auto run, TaskRun::Start(spec, task));
//   while (!run.done()) {
//     TAPSIM_RETURN_IF_ERROR(run.Step(sink));
//     if (want_checkpoint) Save(run.Checkpoint());
//   }
//
// A TaskRun resumed from Checkpoint() continues bit-identically.
#ifndef TAPSIM_SIM_SWEEP_TASK_RUN_H_
#define TAPSIM_SIM_SWEEP_TASK_RUN_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/models/tapping_model.h"
#include "sim/sweep/sample.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {

struct SweepSink {
  std::function<void(const Sample&)> on_sample;         // may be empty
  std::function<void(const PointSummary&)> on_summary;  // may be empty
};

// Summary of one point from its measured samples (arch_sizes left empty:
// samples do not carry n(s); TaskRun fills it from the model's observations).
PointSummary Summarize(const SweepSpec& spec, int point, const std::vector<Sample>& samples);

class TaskRun {
 public:
  // Builds the model and its initial deposit. REQUIRES: Validate(spec).ok(),
  // 0 <= task < TaskCount(spec).
  static absl::StatusOr<TaskRun> Start(const SweepSpec& spec, int task);
  // Continues from bytes that Checkpoint() returned for the same spec and task.
  static absl::StatusOr<TaskRun> Resume(const SweepSpec& spec, int task,
                                        absl::string_view checkpoint);

  TaskRun(TaskRun&&) = default;
  TaskRun& operator=(TaskRun&&) = default;

  bool done() const { return current_ >= static_cast<int>(points_.size()); }
  // One tap, and the sample / summary it completes. REQUIRES: !done().
  absl::Status Step(const SweepSink& sink);
  std::string Checkpoint() const;

  int64_t taps_done() const { return taps_done_; }
  int64_t taps_total() const { return TapsPerTask(spec_, task_); }
  // The point being tapped now (the last one once done).
  int current_point() const { return points_[std::min<size_t>(current_, points_.size() - 1)]; }
  const TappingModel& model() const { return *model_; }

 private:
  TaskRun(const SweepSpec& spec, int task, std::unique_ptr<TappingModel> model);

  SweepSpec spec_;
  int task_;
  std::vector<int> points_;
  std::unique_ptr<TappingModel> model_;
  int current_ = 0;        // index into points_
  int tap_in_point_ = 0;   // taps done at the current point
  int64_t taps_done_ = 0;  // taps done in the task; the next tap's stream index is taps_done_+1
  std::vector<Sample> samples_;  // measured so far at the current point
  std::map<int, int64_t> arch_sizes_;  // n(s) summed over them
};

// Runs a whole task to the end (or until `cancelled` returns true: CANCELLED).
// `on_tap` sees the TaskRun after each tap (progress, checkpoints).
absl::Status RunTask(const SweepSpec& spec, int task, const SweepSink& sink,
                     const std::function<void(const TaskRun&)>& on_tap = nullptr,
                     const std::function<bool()>& cancelled = nullptr);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_TASK_RUN_H_
