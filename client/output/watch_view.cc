#include "client/output/watch_view.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "client/output/progress.h"
#include "report/results_format.h"
#include "client/output/run_format.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "util/format.h"
#include "util/text.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

constexpr int kBarCells = 20;

// "runs/12/tasks/3" -> 3; -1 when the name has no index.
int TaskIndex(const std::string& name) {
  int index = -1;
  const size_t slash = name.rfind('/');
  if (!absl::SimpleAtoi(name.substr(slash == std::string::npos ? 0 : slash + 1), &index)) return -1;
  return index;
}

std::string Eta(double seconds) { return seconds < 0 ? "?" : Progress::FormatDuration(seconds); }

std::string Age(double seconds) {
  seconds = std::max(0.0, seconds);
  return seconds < 10 ? absl::StrFormat("%.1fs", seconds) : Progress::FormatDuration(seconds);
}

// No control characters from the server reach the terminal.
// Text from the server, safe for a terminal (no escape sequences).
std::string Printable(const std::string& text) { return TerminalSafe(text); }

std::string Rate(double rate) { return rate > 0 ? absl::StrFormat("%.3g", rate) : "-"; }

}  // namespace

std::string Bar(double fraction, int width) {
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  return absl::StrCat("[", std::string(filled, '#'), std::string(width - filled, '.'), "]");
}

WatchView::WatchView(std::string run_name) : name_(std::move(run_name)) {}

void WatchView::Apply(const v1::WatchRunEvent& event, absl::Time now) {
  const absl::Time when = IsSet(event.time()) ? ToAbslTime(event.time()) : now;
  switch (event.event_case()) {
    case v1::WatchRunEvent::kSnapshot: {
      const v1::RunSnapshot& s = event.snapshot();
      std::map<int, TaskView> old = std::move(tasks_);
      tasks_.clear();
      for (const v1::TaskProgress& p : s.tasks()) {
        const int index = TaskIndex(p.task());
        if (auto it = old.find(index); it != old.end()) tasks_[index] = std::move(it->second);
        ApplyProgress(p, when, /*log=*/false);
      }
      summaries_.clear();
      for (const v1::PointSummary& p : s.summaries()) summaries_[p.point()] = p;
      run_ = s.run();
      has_run_ = true;
      const Totals t = ComputeTotals();
      log_.push_back(absl::StrFormat("%s: %s; %d of %s finished; %d/%d taps (%.1f%%)", name_,
                                     StateName(run_.state()), summaries_.size(),
                                     Count(run_.spec().intensities_size(), "point"), t.done, t.total,
                                     ProgressPercent(t.done, t.total)));
      last_progress_log_ = now;
      last_logged_done_ = t.done;
      break;
    }
    case v1::WatchRunEvent::kProgress:
      ApplyProgress(event.progress(), when, /*log=*/true);
      break;
    case v1::WatchRunEvent::kSummary: {
      const v1::PointSummary& p = event.summary();
      summaries_[p.point()] = p;
      log_.push_back(absl::StrFormat("%s: point %d (%s) finished: phi %.5f +- %s, %s", name_,
                                     p.point(), PointName(p.point()), p.phi().mean(),
                                     std::isnan(p.phi().err())
                                         ? std::string("n/a")
                                         : absl::StrFormat("%.5f", p.phi().err()),
                                     Count(p.samples(), "sample")));
      break;
    }
    case v1::WatchRunEvent::kRun:
      ApplyRun(event.run());
      break;
    default:  // samples (not asked for) and events of newer servers
      break;
  }
}

void WatchView::ApplyProgress(const v1::TaskProgress& p, absl::Time when, bool log) {
  int index = TaskIndex(p.task());
  if (index < 0) {
    index = tasks_.empty() ? 0 : tasks_.rbegin()->first + 1;
    for (const auto& [i, t] : tasks_) {
      if (t.progress.task() == p.task()) index = i;
    }
  }
  TaskView& t = tasks_[index];
  if (log && t.progress.state() != p.state()) {
    std::string what = TaskStateName(p.state());
    if (p.state() == v1::Task::LEASED) absl::StrAppend(&what, " by ", Printable(p.worker()));
    if (p.state() == v1::Task::QUEUED && t.progress.state() == v1::Task::LEASED) {
      what = "lease lost; queued again";
    }
    log_.push_back(absl::StrFormat("%s: task %d (point %s): %s", name_, index,
                                   PointName(p.current_point()), what));
  }
  if (p.taps_done() < t.progress.taps_done()) t.history.clear();  // resumed from a checkpoint
  t.history.emplace_back(when, p.taps_done());
  while (t.history.size() > 2 && t.history.front().first < when - kRateWindow) {
    t.history.pop_front();
  }
  t.progress = p;
}

void WatchView::ApplyRun(const v1::Run& run) {
  const bool changed = !has_run_ || run.state() != run_.state();
  run_ = run;
  has_run_ = true;
  if (!changed) return;
  std::string line = absl::StrCat(name_, ": ", StateName(run.state()));
  if (!run.error().empty()) absl::StrAppend(&line, ": ", Printable(run.error()));
  if (run.state() == v1::Run::SUCCEEDED && IsSet(run.start_time()) && IsSet(run.finish_time())) {
    absl::StrAppend(&line, " (", summaries_.size(), " points in ",
                    Progress::FormatDuration(absl::ToDoubleSeconds(ToAbslTime(run.finish_time()) -
                                                                   ToAbslTime(run.start_time()))),
                    ")");
  }
  log_.push_back(line);
}

double WatchView::TaskRate(const std::string& task) const {
  for (const auto& [index, t] : tasks_) {
    if (t.progress.task() != task) continue;
    if (t.progress.taps_per_second() > 0) return t.progress.taps_per_second();
    if (t.history.size() < 2) return 0;
    const double dt = absl::ToDoubleSeconds(t.history.back().first - t.history.front().first);
    const int64_t dn = t.history.back().second - t.history.front().second;
    return dt >= 0.5 && dn > 0 ? dn / dt : 0;
  }
  return 0;
}

WatchView::Totals WatchView::ComputeTotals() const {
  Totals t;
  for (const auto& [index, task] : tasks_) {
    t.done += task.progress.taps_done();
    t.total += task.progress.taps_total();
    switch (task.progress.state()) {
      case v1::Task::LEASED:
        ++t.running;
        t.rate += TaskRate(task.progress.task());
        break;
      case v1::Task::QUEUED:
        ++t.queued;
        break;
      default:
        ++t.finished;
    }
  }
  if (tasks_.empty() || (IsFinal(run_.state()) && run_.taps_total() > 0)) {
    t.done = run_.taps_done();
    t.total = run_.taps_total();
  }
  // Tasks run side by side: the run ends with its slowest unfinished task,
  // and not before the work left at the summed rate (queued tasks wait for
  // a slot). Either alone is optimistic.
  if (t.rate > 0) t.eta_seconds = std::max<double>(0, t.total - t.done) / t.rate;
  for (const auto& [index, task] : tasks_) {
    if (task.progress.state() != v1::Task::LEASED) continue;
    const double rate = TaskRate(task.progress.task());
    const int64_t left = task.progress.taps_total() - task.progress.taps_done();
    if (rate > 0 && left > 0) t.eta_seconds = std::max(t.eta_seconds, left / rate);
  }
  return t;
}

std::string WatchView::PointName(int point) const {
  const v1::SweepSpec& s = run_.spec();
  if (point < 0 || point >= s.intensities_size()) return absl::StrCat(point);
  const char* kind = s.intensity_kind() == v1::SweepSpec::EXPANSION ? "A"
                     : s.intensity_kind() == v1::SweepSpec::GAMMA   ? "Gamma"
                                                                    : "epsilon";
  return absl::StrCat(kind, " ", ShortestDouble(s.intensities(point)));
}

std::string WatchView::RunHeader() const {
  std::string line = absl::StrCat(name_, "  ", has_run_ ? StateName(run_.state()) : "connecting",
                                  "  ", has_run_ ? SpecSummary(run_.spec()) : "");
  if (!run_.label().empty()) absl::StrAppend(&line, "  \"", Printable(run_.label()), "\"");
  return line;
}

std::string WatchView::TotalsLine() const {
  const Totals t = ComputeTotals();
  const double pct = ProgressPercent(t.done, t.total);
  if (IsFinal(run_.state())) {
    std::string line = absl::StrFormat("%s %5.1f%%  %d/%d taps  %s", Bar(pct / 100, kBarCells), pct,
                                       t.done, t.total, StateName(run_.state()));
    if (IsSet(run_.start_time()) && IsSet(run_.finish_time())) {
      absl::StrAppend(&line, " in ",
                      Progress::FormatDuration(absl::ToDoubleSeconds(
                          ToAbslTime(run_.finish_time()) - ToAbslTime(run_.start_time()))));
    }
    return line;
  }
  return absl::StrFormat(
      "%s %5.1f%%  %d/%d taps  %s taps/s  ETA %s  %d running, %d queued, %d done",
      Bar(pct / 100, kBarCells), pct, t.done, t.total, Rate(t.rate), Eta(t.eta_seconds), t.running,
      t.queued, t.finished);
}

std::vector<std::string> WatchView::TaskLines(absl::Time now, int max_lines) const {
  std::vector<const TaskView*> shown;
  for (const auto& [index, t] : tasks_) {
    if (t.progress.state() == v1::Task::LEASED) shown.push_back(&t);
  }
  for (const auto& [index, t] : tasks_) {
    if (t.progress.state() == v1::Task::QUEUED) shown.push_back(&t);
  }
  if (shown.empty() || max_lines < 2) return {};
  std::vector<std::string> lines = {absl::StrFormat("  %-7s %-16s %-22s %5s %13s %8s %7s  %-22s %s",
                                                    "point", "intensity", "progress", "", "taps",
                                                    "taps/s", "ETA", "worker", "heartbeat")};
  const size_t room = static_cast<size_t>(max_lines) - 1;
  const size_t rows = shown.size() <= room ? shown.size() : room - 1;
  for (size_t i = 0; i < rows; ++i) {
    const v1::TaskProgress& p = shown[i]->progress;
    const bool leased = p.state() == v1::Task::LEASED;
    const double rate = leased ? TaskRate(p.task()) : 0;
    const int64_t left = std::max<int64_t>(0, p.taps_total() - p.taps_done());
    const double pct = ProgressPercent(p.taps_done(), p.taps_total());
    std::string point = absl::StrCat(p.current_point());
    if (p.points_size() > 1) absl::StrAppend(&point, "/", p.points_size());
    const std::string beat =
        IsSet(p.last_heartbeat_time())
            ? absl::StrCat(Age(absl::ToDoubleSeconds(now - ToAbslTime(p.last_heartbeat_time()))),
                           " ago")
            : "-";
    lines.push_back(absl::StrFormat(
        "  %-7s %-16s %s %4.0f%% %13s %8s %7s  %-22s %s", point, PointName(p.current_point()),
        Bar(pct / 100, kBarCells), pct, absl::StrCat(p.taps_done(), "/", p.taps_total()),
        Rate(rate), rate > 0 ? Eta(left / rate) : "-", leased ? Printable(p.worker()) : "(queued)",
        leased ? beat : "-"));
  }
  if (rows < shown.size()) {
    lines.push_back(absl::StrFormat("  ... and %d more tasks", shown.size() - rows));
  }
  return lines;
}

std::vector<std::string> WatchView::PointLines(int max_lines) const {
  if (summaries_.empty() || max_lines < 3) return {};
  std::vector<sim::PointSummary> points;
  for (const auto& [point, p] : summaries_) points.push_back(wire::FromProto(p));
  std::vector<std::string> table =
      absl::StrSplit(report::SummaryTable(sim::SweepSpec{}, points), '\n', absl::SkipEmpty());
  std::vector<std::string> lines = {absl::StrFormat(
      "%d of %s finished:", summaries_.size(), Count(run_.spec().intensities_size(), "point"))};
  const size_t room = static_cast<size_t>(max_lines) - 1;
  if (table.size() > room) {
    const size_t skipped = table.size() - room + 1;  // the header stays, one line says how many
    lines.push_back(table[0]);
    lines.push_back(absl::StrFormat("  ... %d earlier points", skipped));
    table.erase(table.begin(), table.begin() + 1 + skipped);
  }
  lines.insert(lines.end(), table.begin(), table.end());
  return lines;
}

std::string WatchView::Frame(absl::Time now, int columns, int rows) const {
  std::vector<std::string> lines = {RunHeader(), TotalsLine()};
  const int fixed = static_cast<int>(lines.size()) + (notice_.empty() ? 0 : 1);
  const int avail = rows > 0 ? rows - fixed : 1 << 20;
  const std::vector<std::string> all_tasks = TaskLines(now, avail);
  const int task_room =
      std::min({static_cast<int>(all_tasks.size()), std::max(3, avail / 2), avail});
  const std::vector<std::string> tasks = TaskLines(now, task_room);
  // A finished run's table is left out where the caller prints it anyway.
  const bool final = has_run_ && IsFinal(run_.state());
  const std::vector<std::string> points =
      final && !points_when_final_ ? std::vector<std::string>()
                                   : PointLines(avail - static_cast<int>(tasks.size()));
  lines.insert(lines.end(), tasks.begin(), tasks.end());
  lines.insert(lines.end(), points.begin(), points.end());
  if (!notice_.empty()) lines.push_back(notice_);
  std::string out;
  for (std::string& line : lines) {
    if (columns > 0 && static_cast<int>(line.size()) > columns) line.resize(columns);
    absl::StrAppend(&out, line, "\n");
  }
  return out;
}

std::vector<std::string> WatchView::TakeLogLines(absl::Time now, absl::Duration interval) {
  std::vector<std::string> out = std::move(log_);
  log_.clear();
  if (has_run_ && !IsFinal(run_.state()) && now - last_progress_log_ >= interval) {
    const Totals t = ComputeTotals();
    if (t.done != last_logged_done_) {
      out.push_back(
          absl::StrFormat("%s: %d/%d taps (%.1f%%), %s taps/s, ETA %s; %d task%s running, %d "
                          "queued",
                          name_, t.done, t.total, ProgressPercent(t.done, t.total), Rate(t.rate),
                          Eta(t.eta_seconds), t.running, t.running == 1 ? "" : "s", t.queued));
      last_logged_done_ = t.done;
    }
    last_progress_log_ = now;
  }
  return out;
}

}  // namespace tapsim::client
