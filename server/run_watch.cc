// RunWatch: turns a run's event log into watch updates. Progress is state
// (the latest wins), so the events of one read are folded: one progress
// update per task, one sample update per task, one per finished point, and
// the run's state last.
//
// The snapshot is paged: it carries at most kSnapshotTasks tasks and
// kSnapshotSummaries summaries; the rest follow at once as progress and
// summary updates of the snapshot's seq (what a watcher does with any
// progress or summary), so no run makes one huge message or event.
#include <algorithm>
#include <map>
#include <vector>

#include "server/service_core.h"
#include "util/status_macros.h"

namespace tapsim::server {
namespace {

constexpr int kEventsPerRead = 1000;
constexpr int kSamplesPerUpdate = 5000;
// A task's progress is ~100 bytes (an annealing run's one task lists every
// point, at most RunLimits::max_points); a summary, with its arch size
// distribution, up to a few KB.
constexpr size_t kSnapshotTasks = 1000;
constexpr size_t kSnapshotSummaries = 200;

}  // namespace

absl::Status RunWatch::AddSamples(int task_index, int64_t seq, std::vector<WatchUpdate>& out) {
  TAPSIM_ASSIGN_OR_RETURN(sim::SweepSpec spec, core_->PhysicsOf(run_id_));
  for (int point : sim::PointsOfTask(spec, task_index)) {
    while (true) {
      int64_t& last = last_tap_sent_[point];
      TAPSIM_ASSIGN_OR_RETURN(std::vector<sim::Sample> batch,
                              core_->store_->SamplesAfter(run_id_, point, last, kSamplesPerUpdate));
      if (batch.empty()) break;
      last = batch.back().tap;
      WatchUpdate u;
      u.kind = WatchUpdate::Kind::kSamples;
      u.seq = seq;
      u.time = absl::Now();
      const bool full = batch.size() == static_cast<size_t>(kSamplesPerUpdate);
      u.samples = std::move(batch);
      out.push_back(std::move(u));
      if (!full) break;
    }
  }
  return absl::OkStatus();
}

namespace {

// The tasks and summaries of `snap` past the first page, as updates of its
// seq, moved out of it.
std::vector<WatchUpdate> SnapshotOverflow(RunSnapshotInfo& snap, int64_t seq, absl::Time time) {
  std::vector<WatchUpdate> rest;
  for (size_t i = kSnapshotTasks; i < snap.tasks.size(); ++i) {
    WatchUpdate u;
    u.kind = WatchUpdate::Kind::kProgress;
    u.seq = seq;
    u.time = time;
    u.progress = std::move(snap.tasks[i]);
    rest.push_back(std::move(u));
  }
  if (snap.tasks.size() > kSnapshotTasks) snap.tasks.resize(kSnapshotTasks);
  for (size_t i = kSnapshotSummaries; i < snap.summaries.size(); ++i) {
    WatchUpdate u;
    u.kind = WatchUpdate::Kind::kSummary;
    u.seq = seq;
    u.time = time;
    u.summary = std::move(snap.summaries[i]);
    rest.push_back(std::move(u));
  }
  if (snap.summaries.size() > kSnapshotSummaries) snap.summaries.resize(kSnapshotSummaries);
  return rest;
}

}  // namespace

absl::Status RunWatch::AddSnapshot(std::vector<WatchUpdate>& out) {
  need_snapshot_ = false;
  WatchUpdate u;
  u.kind = WatchUpdate::Kind::kSnapshot;
  u.time = absl::Now();
  TAPSIM_ASSIGN_OR_RETURN(u.snapshot, core_->Snapshot(run_id_));
  u.seq = seq_ = u.snapshot.run.last_event_seq;
  done_ = store::IsFinished(u.snapshot.run.state);
  const int tasks = u.snapshot.run.tasks_total;
  std::vector<WatchUpdate> rest = SnapshotOverflow(u.snapshot, u.seq, u.time);
  out.push_back(std::move(u));
  for (WatchUpdate& r : rest) out.push_back(std::move(r));
  if (include_samples_) {
    for (int t = 0; t < tasks; ++t) TAPSIM_RETURN_IF_ERROR(AddSamples(t, seq_, out));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<store::Event>> RunWatch::WaitForEvents(absl::Time deadline) {
  std::vector<store::Event> events;
  int64_t seen = core_->generation();
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(events, core_->store_->EventsAfter(run_id_, seq_, kEventsPerRead));
    if (!events.empty() || absl::Now() >= deadline) break;
    const int64_t now_seen = core_->WaitForChange(seen, deadline);
    if (now_seen == seen) break;  // deadline or shutdown
    seen = now_seen;
  }
  return events;
}

absl::Status RunWatch::AddEndIfFinished(std::vector<WatchUpdate>& out) {
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, core_->GetRun(run_id_));
  if (!store::IsFinished(run.state) || run.last_event_seq > seq_) return absl::OkStatus();
  WatchUpdate u;
  u.kind = WatchUpdate::Kind::kRun;
  u.seq = seq_;
  u.time = absl::Now();
  u.run = std::move(run);
  done_ = true;
  out.push_back(std::move(u));
  return absl::OkStatus();
}

RunWatch::FoldedEvents RunWatch::Fold(const std::vector<store::Event>& events) const {
  FoldedEvents f;
  for (const store::Event& e : events) {
    switch (e.kind) {
      case store::EventKind::kRunCreated:
        break;
      case store::EventKind::kRunState:
        f.run_changed = true;
        break;
      case store::EventKind::kTaskState:
      case store::EventKind::kProgress:
      case store::EventKind::kCheckpoint:
        if (e.task_index >= 0) f.progress[e.task_index] = e.seq;
        break;
      case store::EventKind::kSamples:
        if (e.task_index >= 0) {
          f.progress[e.task_index] = e.seq;
          if (include_samples_) f.samples[e.task_index] = e.seq;
        }
        break;
      case store::EventKind::kSummary:
        if (e.point) f.summaries[*e.point] = e.seq;
        break;
    }
  }
  return f;
}

absl::Status RunWatch::AddProgress(const std::map<int, int64_t>& seq_by_task, absl::Time now,
                                   std::vector<WatchUpdate>& out) {
  if (seq_by_task.empty()) return absl::OkStatus();
  TAPSIM_ASSIGN_OR_RETURN(std::vector<TaskProgressInfo> tasks, core_->Tasks(run_id_));
  for (const auto& [task, seq] : seq_by_task) {
    if (task >= static_cast<int>(tasks.size())) continue;
    WatchUpdate u;
    u.kind = WatchUpdate::Kind::kProgress;
    u.seq = seq;
    u.time = now;
    u.progress = tasks[task];
    out.push_back(std::move(u));
  }
  return absl::OkStatus();
}

absl::Status RunWatch::AddSummaries(const std::map<int, int64_t>& seq_by_point, absl::Time now,
                                    std::vector<WatchUpdate>& out) {
  if (seq_by_point.empty()) return absl::OkStatus();
  TAPSIM_ASSIGN_OR_RETURN(std::vector<sim::PointSummary> all, core_->GetSummaries(run_id_));
  for (const sim::PointSummary& s : all) {
    auto it = seq_by_point.find(s.point);
    if (it == seq_by_point.end()) continue;
    WatchUpdate u;
    u.kind = WatchUpdate::Kind::kSummary;
    u.seq = it->second;
    u.time = now;
    u.summary = s;
    out.push_back(std::move(u));
  }
  return absl::OkStatus();
}

absl::Status RunWatch::AddRun(absl::Time now, std::vector<WatchUpdate>& out) {
  WatchUpdate u;
  u.kind = WatchUpdate::Kind::kRun;
  u.seq = seq_;
  u.time = now;
  TAPSIM_ASSIGN_OR_RETURN(u.run, core_->GetRun(run_id_));
  done_ = store::IsFinished(u.run.state);
  out.push_back(std::move(u));
  return absl::OkStatus();
}

absl::StatusOr<std::vector<WatchUpdate>> RunWatch::Next(absl::Time deadline) {
  std::vector<WatchUpdate> out;
  if (done_) return out;
  if (need_snapshot_) {
    TAPSIM_RETURN_IF_ERROR(AddSnapshot(out));
    return out;
  }
  TAPSIM_ASSIGN_OR_RETURN(const std::vector<store::Event> events, WaitForEvents(deadline));
  if (events.empty()) {
    // Nothing new: a watch resumed after the run's last event must still end.
    TAPSIM_RETURN_IF_ERROR(AddEndIfFinished(out));
    return out;
  }
  const FoldedEvents folded = Fold(events);
  seq_ = events.back().seq;
  const absl::Time now = absl::Now();
  TAPSIM_RETURN_IF_ERROR(AddProgress(folded.progress, now, out));
  for (const auto& [task, seq] : folded.samples) TAPSIM_RETURN_IF_ERROR(AddSamples(task, seq, out));
  TAPSIM_RETURN_IF_ERROR(AddSummaries(folded.summaries, now, out));
  // Each update in the order of the newest event behind it; the run's state last.
  std::stable_sort(out.begin(), out.end(),
                   [](const WatchUpdate& a, const WatchUpdate& b) { return a.seq < b.seq; });
  if (folded.run_changed) TAPSIM_RETURN_IF_ERROR(AddRun(now, out));
  return out;
}

}  // namespace tapsim::server
