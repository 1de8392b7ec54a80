// The state of a watched run, folded from its WatchRun events, and the two
// ways `tapsim watch` shows it: a frame for a terminal (redrawn in place) and
// plain log lines for files and pipes. Knows nothing of gRPC streams or
// threads (the caller serialises calls); times are passed in, so tests need
// no clock.
//
// A frame, for a run of independent points (the task lines are cut here):
//   runs/12  RUNNING  model C, 300 disks, W=12.39 walls; epsilon 0.1, 0.5, 1; ...
//   [#########...........]  45.0%  5400/12000 taps  120 taps/s  ETA 55s  2 running, ...
//     point   intensity        progress                        taps   taps/s     ETA  ...
//     0       epsilon 0.1      [##########..........]   50%   600/1200     61.2     10s  ...
//   1 of 3 points finished:
//   point   epsilon         A  phi                  phi_half             samples
//       1    0.5000    1.2500  0.81234 +- 0.00012   0.80990 +- 0.00020       100
// after the ETA: the worker holding the lease and its heartbeat age ("0.4s ago").
//
// Rates are the server's TaskProgress.taps_per_second when it gives one,
// else measured here: taps over the last kRateWindow of progress events
// (event times when the server sets them), restarted when a task's taps go
// back (a lost lease resumed from a checkpoint). A run's ETA is its taps
// still to do over the summed rate of its running tasks.
#ifndef TAPSIM_CLIENT_OUTPUT_WATCH_VIEW_H_
#define TAPSIM_CLIENT_OUTPUT_WATCH_VIEW_H_

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/time/time.h"
#include "proto/tapsim/v1/tapsim.pb.h"

namespace tapsim::client {

class WatchView {
 public:
  static constexpr absl::Duration kRateWindow = absl::Seconds(30);

  explicit WatchView(std::string run_name);

  // Folds one event in; `now` is when it arrived (wall clock). Snapshots
  // replace the whole state (keeping rate measurements of known tasks).
  void Apply(const tapsim::v1::WatchRunEvent& event, absl::Time now);

  bool has_run() const { return has_run_; }
  const tapsim::v1::Run& run() const { return run_; }
  int finished_points() const { return static_cast<int>(summaries_.size()); }

  struct Totals {
    int64_t done = 0, total = 0;
    double rate = 0;          // taps per second, summed over running tasks
    double eta_seconds = -1;  // < 0: unknown
    int running = 0, queued = 0, finished = 0;
  };
  Totals ComputeTotals() const;
  // The rate of one task ("runs/12/tasks/3"), in taps per second; 0 unknown.
  double TaskRate(const std::string& task) const;

  // The live view at `now`: lines ending in '\n', each at most `columns`
  // wide, at most `rows` of them (0: no limit); the task and point lists are
  // shortened to fit. The notice (if any) is the last line.
  std::string Frame(absl::Time now, int columns = 100, int rows = 0) const;

  // Lines for a log, each without '\n': state changes, task leases, finished
  // points, and a progress line when `interval` has passed since the last
  // one and taps were done meanwhile. Returns them once.
  std::vector<std::string> TakeLogLines(absl::Time now, absl::Duration interval);

  // A line shown under the frame (e.g. "reconnecting in 2s"); empty: none.
  void SetNotice(std::string notice) { notice_ = std::move(notice); }
  // false: a final run's frame has no table of points (`tapsim run` prints
  // that table itself, once). Default true.
  void set_points_when_final(bool show) { points_when_final_ = show; }

 private:
  struct TaskView {
    tapsim::v1::TaskProgress progress;
    std::deque<std::pair<absl::Time, int64_t>> history;  // (when, taps_done), kRateWindow long
  };

  void ApplyProgress(const tapsim::v1::TaskProgress& progress, absl::Time when, bool log);
  void ApplyRun(const tapsim::v1::Run& run);
  std::string RunHeader() const;
  std::string TotalsLine() const;
  std::vector<std::string> TaskLines(absl::Time now, int max_lines) const;
  std::vector<std::string> PointLines(int max_lines) const;
  std::string PointName(int point) const;

  std::string name_;
  tapsim::v1::Run run_;
  bool has_run_ = false;
  std::map<int, TaskView> tasks_;  // by task index
  std::map<int, tapsim::v1::PointSummary> summaries_;
  std::vector<std::string> log_;
  std::string notice_;
  bool points_when_final_ = true;
  absl::Time last_progress_log_ = absl::InfinitePast();
  int64_t last_logged_done_ = -1;
};

// "[#####.....]" of `width` cells for a fraction in [0, 1].
std::string Bar(double fraction, int width);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_OUTPUT_WATCH_VIEW_H_
