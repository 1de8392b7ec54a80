#include "server/service_core.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "server/auth.h"
#include "server/result_checks.h"
#include "server/run_filter.h"
#include "sim/models/model_params.h"
#include "sim/sweep/spec_hash.h"
#include "util/status_macros.h"
#include "util/text.h"
#include "wire/json.h"

namespace tapsim::server {

ServiceCore::ServiceCore(std::unique_ptr<store::RunStore> store, ServiceOptions options)
    : options_(std::move(options)), store_(std::move(store)) {}

ServiceCore::~ServiceCore() { Shutdown(); }

void ServiceCore::Start() {
  if (!sweeper_.joinable()) sweeper_ = std::thread([this] { SweepLoop(); });
}

void ServiceCore::Drain() {
  draining_ = true;
  Notify();
}

void ServiceCore::Shutdown() {
  Drain();
  {
    absl::MutexLock lock(&notify_mu_);
    shutdown_ = true;
    changed_.SignalAll();
  }
  if (sweeper_.joinable()) sweeper_.join();
}

absl::Status ServiceCore::CheckHealth() {
  if (draining_) return absl::UnavailableError("the server is shutting down");
  return store_->CheckWritable();
}

void ServiceCore::Notify() {
  absl::MutexLock lock(&notify_mu_);
  ++generation_;
  changed_.SignalAll();
}

int64_t ServiceCore::generation() {
  absl::MutexLock lock(&notify_mu_);
  return generation_;
}

int64_t ServiceCore::WaitForChange(int64_t seen, absl::Time deadline) {
  absl::MutexLock lock(&notify_mu_);
  while (generation_ == seen && !shutdown_) {
    if (changed_.WaitWithDeadline(&notify_mu_, deadline)) break;
  }
  return generation_;
}

void ServiceCore::SweepLoop() {
  absl::Time next = absl::Now() + options_.sweep_interval;
  while (true) {
    {
      absl::MutexLock lock(&notify_mu_);
      // Notify() wakes this wait too; only the timer (or shutdown) ends it.
      while (!shutdown_ && absl::Now() < next) changed_.WaitWithDeadline(&notify_mu_, next);
      if (shutdown_) return;
    }
    next = absl::Now() + options_.sweep_interval;
    auto reclaimed = store_->ExpireLeases(Now());
    if (reclaimed.ok() && !reclaimed->empty()) Notify();
  }
}

absl::StatusOr<ServiceStats> ServiceCore::Stats() {
  ServiceStats stats;
  TAPSIM_ASSIGN_OR_RETURN(stats.queue, store_->GetQueueStats());
  stats.samples_stored = samples_stored_.load();
  stats.samples_duplicate = samples_duplicate_.load();
  absl::MutexLock lock(&mu_);
  for (const auto& key : stats.queue.leased) {
    if (auto it = live_.find(key); it != live_.end()) stats.taps_per_second += it->second.taps_per_second;
  }
  return stats;
}

// --- Users -------------------------------------------------------------------

absl::StatusOr<SubmitResult> ServiceCore::Submit(const SubmitRequest& request) {
  const sim::SweepSpec& spec = request.submitted.spec;
  if (!sim::ModelAvailable(spec.model)) {
    std::vector<std::string> available;
    for (sim::ModelKind m : {sim::ModelKind::kA, sim::ModelKind::kB, sim::ModelKind::kC,
                             sim::ModelKind::kD}) {
      if (sim::ModelAvailable(m)) available.emplace_back(sim::ModelName(m));
    }
    return absl::InvalidArgumentError(absl::StrCat(
        "spec.model: model ", sim::ModelName(spec.model), " is not available in this build yet "
        "(available: ", absl::StrJoin(available, ", "), "); nothing was stored"));
  }
  TAPSIM_RETURN_IF_ERROR(CheckText("request_id", request.request_id, 128));
  TAPSIM_RETURN_IF_ERROR(CheckRunLimits(spec, options_.limits));
  const std::string owner = request.owner.empty() ? "anonymous" : request.owner;
  // Every owner stored comes through here: whatever names the caller (a
  // token, a process token, --no-auth), it is a user name.
  if (absl::Status st = CheckUserName(owner); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("owner: not a user name (", st.message(), ")"));
  }
  // A run accepted now could not run: refused with the database's error
  // until the health check finds it writable again.
  TAPSIM_RETURN_IF_ERROR(store_->WriteError());
  store::NewRun run;
  run.spec = wire::SpecToJson(wire::ToProto(request.submitted));
  run.spec_hash = sim::SpecHash(spec);
  run.model = std::string(sim::ModelName(spec.model));
  run.owner = owner;
  run.label = request.submitted.label;
  run.tags = request.submitted.tags;
  run.request_id = request.request_id;
  run.code_version = options_.code_version;
  for (int t = 0; t < sim::TaskCount(spec); ++t) run.taps_per_task.push_back(sim::TapsPerTask(spec, t));
  TAPSIM_ASSIGN_OR_RETURN(store::CreateRunResult created,
                          store_->CreateRun(run, {request.force, options_.max_queued_runs}, Now()));
  Notify();
  SubmitResult result;
  result.existing = created.outcome != store::CreateRunResult::Outcome::kCreated;
  TAPSIM_ASSIGN_OR_RETURN(result.run, store_->GetRun(created.run_id));
  return result;
}

absl::StatusOr<store::RunRecord> ServiceCore::GetRun(int64_t run_id) {
  return store_->GetRun(run_id);
}

absl::StatusOr<store::RunPage> ServiceCore::ListRuns(absl::string_view filter,
                                                     const store::PageRequest& page) {
  TAPSIM_ASSIGN_OR_RETURN(store::RunFilter f, ParseRunFilter(filter));
  return store_->ListRuns(f, page);
}

absl::StatusOr<store::RunRecord> ServiceCore::CancelRun(int64_t run_id) {
  TAPSIM_RETURN_IF_ERROR(store_->CancelRun(run_id, Now()));
  Notify();
  return store_->GetRun(run_id);
}

absl::StatusOr<store::RunRecord> ServiceCore::RetryRun(int64_t run_id) {
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, store_->GetRun(run_id));
  if (run.state == store::RunState::kFailed || run.state == store::RunState::kCancelled) {
    TAPSIM_ASSIGN_OR_RETURN(wire::SubmittedSpec submitted, SpecOf(run));
    if (!sim::ModelAvailable(submitted.spec.model)) {
      return absl::FailedPreconditionError(
          absl::StrCat(RunName(run_id), ": model ", sim::ModelName(submitted.spec.model),
                       " is not available in this build; retrying would only fail again"));
    }
  }
  // The store checks the state again, in the transaction that requeues.
  TAPSIM_RETURN_IF_ERROR(store_->RetryRun(run_id, Now()));
  Notify();  // idle workers' long-polls and the run's watchers
  return store_->GetRun(run_id);
}

absl::StatusOr<wire::SubmittedSpec> ServiceCore::SpecOf(const store::RunRecord& run) {
  auto proto = wire::SpecFromJson(run.spec);
  if (!proto.ok()) {
    return absl::DataLossError(
        absl::StrCat("run ", run.id, ": stored spec unreadable: ", proto.status().message()));
  }
  auto submitted = wire::SubmittedFromProto(*proto);
  if (!submitted.ok()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "run ", run.id, ": its spec is not valid for this build: ", submitted.status().message()));
  }
  return submitted;
}

absl::StatusOr<wire::SubmittedSpec> ServiceCore::SubmittedOf(int64_t run_id) {
  {
    absl::MutexLock lock(&mu_);
    if (auto it = specs_.find(run_id); it != specs_.end()) return it->second;
  }
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, store_->GetRun(run_id));
  TAPSIM_ASSIGN_OR_RETURN(wire::SubmittedSpec submitted, SpecOf(run));
  absl::MutexLock lock(&mu_);
  specs_[run_id] = submitted;
  return submitted;
}

absl::StatusOr<sim::SweepSpec> ServiceCore::PhysicsOf(int64_t run_id) {
  TAPSIM_ASSIGN_OR_RETURN(wire::SubmittedSpec submitted, SubmittedOf(run_id));
  return std::move(submitted.spec);
}

absl::StatusOr<std::vector<TaskProgressInfo>> ServiceCore::Tasks(int64_t run_id) {
  TAPSIM_ASSIGN_OR_RETURN(sim::SweepSpec spec, PhysicsOf(run_id));
  TAPSIM_ASSIGN_OR_RETURN(std::vector<store::TaskRecord> tasks, store_->ListTasks(run_id));
  std::vector<TaskProgressInfo> out;
  absl::MutexLock lock(&mu_);
  for (store::TaskRecord& t : tasks) {
    TaskProgressInfo info;
    info.points = sim::PointsOfTask(spec, t.task_index);
    info.current_point = info.points.front();
    if (auto it = live_.find(TaskKey{run_id, t.task_index}); it != live_.end()) {
      info.current_point = it->second.current_point;
      if (t.state == store::TaskState::kLeased) info.taps_per_second = it->second.taps_per_second;
    }
    info.task = std::move(t);
    out.push_back(std::move(info));
  }
  return out;
}

absl::StatusOr<RunSnapshotInfo> ServiceCore::Snapshot(int64_t run_id) {
  RunSnapshotInfo snap;
  TAPSIM_ASSIGN_OR_RETURN(snap.run, store_->GetRun(run_id));
  TAPSIM_ASSIGN_OR_RETURN(snap.tasks, Tasks(run_id));
  TAPSIM_ASSIGN_OR_RETURN(snap.summaries, store_->GetSummaries(run_id));
  return snap;
}

absl::StatusOr<store::SamplePage> ServiceCore::GetSamples(int64_t run_id, std::optional<int> point,
                                                         const store::PageRequest& page) {
  if (!point) return store_->GetSamples(run_id, page);
  // One point: the token is "p<point>t<last tap>".
  int64_t after_tap = 0;
  if (!page.page_token.empty()) {
    absl::string_view t = page.page_token;
    const std::string prefix = absl::StrCat("p", *point, "t");
    if (!absl::ConsumePrefix(&t, prefix) || !absl::SimpleAtoi(t, &after_tap) || after_tap < 0) {
      return absl::InvalidArgumentError(
          "page_token: not a token of this request; repeat the first call's point");
    }
  }
  TAPSIM_ASSIGN_OR_RETURN(sim::SweepSpec spec, PhysicsOf(run_id));
  if (*point < 0 || *point >= sim::PointCount(spec)) {
    return absl::InvalidArgumentError(absl::StrCat("point: must be in [0, ",
                                                   sim::PointCount(spec) - 1, "], got ", *point));
  }
  int size = page.page_size <= 0 ? 10000 : std::min(page.page_size, store::kMaxSamplePageSize);
  store::SamplePage out;
  TAPSIM_ASSIGN_OR_RETURN(out.samples, store_->SamplesAfter(run_id, *point, after_tap, size + 1));
  if (out.samples.size() > static_cast<size_t>(size)) {
    out.samples.resize(size);
    out.next_page_token = absl::StrCat("p", *point, "t", out.samples.back().tap);
  }
  return out;
}

absl::StatusOr<std::vector<sim::PointSummary>> ServiceCore::GetSummaries(int64_t run_id) {
  return store_->GetSummaries(run_id);
}

absl::StatusOr<store::PackingRecord> ServiceCore::GetPacking(int64_t run_id, int point) {
  TAPSIM_ASSIGN_OR_RETURN(sim::SweepSpec spec, PhysicsOf(run_id));
  if (point < 0 || point >= sim::PointCount(spec)) {
    return absl::InvalidArgumentError(absl::StrCat("point: must be in [0, ",
                                                   sim::PointCount(spec) - 1, "], got ", point));
  }
  absl::StatusOr<store::PackingRecord> packing = store_->GetPacking(run_id, point);
  if (packing.status().code() != absl::StatusCode::kNotFound) return packing;
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, store_->GetRun(run_id));
  return absl::NotFoundError(absl::StrCat(
      RunName(run_id), " has no packing of point ", point,
      run.state == store::RunState::kSucceeded
          ? " (its worker sent none)"
          : absl::StrCat(" yet (the run is ", store::RunStateName(run.state),
                         "; a point's packing is stored when the point finishes)")));
}

absl::StatusOr<std::unique_ptr<RunWatch>> ServiceCore::Watch(int64_t run_id, int64_t after_seq,
                                                             bool include_samples) {
  if (after_seq < 0) return absl::InvalidArgumentError("after_seq: must be >= 0");
  TAPSIM_RETURN_IF_ERROR(store_->GetRun(run_id).status());
  return std::unique_ptr<RunWatch>(new RunWatch(this, run_id, after_seq, include_samples));
}

// --- Workers -----------------------------------------------------------------

absl::StatusOr<std::optional<LeaseGrant>> ServiceCore::LeaseTask(absl::string_view identity,
                                                                 absl::string_view worker,
                                                                 absl::Duration wait) {
  if (identity.empty()) return absl::UnauthenticatedError("LeaseTask needs the caller's identity");
  if (worker.empty()) return absl::InvalidArgumentError("worker: must name the worker");
  TAPSIM_RETURN_IF_ERROR(CheckText("worker", worker, kMaxWorkerBytes));
  if (wait <= absl::ZeroDuration() || wait > options_.max_lease_wait) wait = options_.max_lease_wait;
  const absl::Time deadline = absl::Now() + wait;
  int64_t seen = generation();
  while (true) {
    if (draining_) return absl::UnavailableError("the server is shutting down; lease elsewhere");
    // A task leased now could store nothing (its attempt would only fail):
    // workers wait until the database takes writes again.
    if (absl::Status st = store_->WriteError(); !st.ok()) {
      return absl::UnavailableError(
          absl::StrCat(st.message(), "; no task is leased until it can be written again"));
    }
    // 128 bits: the lease's fencing secret, which only its holder learns.
    TAPSIM_ASSIGN_OR_RETURN(std::string secret, RandomHex(16));
    const store::LeaseRequest request{std::string(worker), std::string(identity),
                                      std::move(secret), options_.max_leases_per_identity};
    TAPSIM_ASSIGN_OR_RETURN(std::optional<store::Lease> lease,
                            store_->LeaseTask(request, options_.lease_ttl, Now()));
    if (lease) {
      Notify();
      auto submitted = SubmittedOf(lease->token.run_id);
      if (!submitted.ok()) {
        // A run this build cannot read can never run here: fail it, look on.
        (void)store_->FailTask(lease->token, submitted.status().message(),
                               store::FailKind::kPermanent, Now());
        continue;
      }
      LeaseGrant grant;
      grant.points = sim::PointsOfTask(submitted->spec, lease->token.task_index);
      grant.spec = std::move(*submitted);
      grant.lease = std::move(*lease);
      grant.heartbeat_interval = options_.heartbeat_interval;
      absl::MutexLock lock(&mu_);
      live_[TaskKey{grant.lease.token.run_id, grant.lease.token.task_index}] =
          Live{grant.points.front(), 0};
      return grant;
    }
    if (absl::Now() >= deadline) return std::optional<LeaseGrant>();
    seen = WaitForChange(seen, deadline);
  }
}

absl::Status ServiceCore::EndCancelled(const store::LeaseToken& token) {
  // The task is flagged, so a release ends it CANCELLED.
  absl::Status st = store_->ReleaseTask(token, Now());
  Notify();
  return st;
}

absl::StatusOr<HeartbeatReply> ServiceCore::Heartbeat(const store::LeaseToken& token,
                                                      int64_t taps_done, int current_point,
                                                      double taps_per_second) {
  TAPSIM_ASSIGN_OR_RETURN(store::HeartbeatResult hb, store_->Heartbeat(token, Now(), taps_done));
  HeartbeatReply reply{hb.expires, hb.cancel_requested};
  {
    absl::MutexLock lock(&mu_);
    live_[TaskKey{token.run_id, token.task_index}] = Live{current_point, taps_per_second};
  }
  if (hb.cancel_requested) TAPSIM_RETURN_IF_ERROR(EndCancelled(token));
  Notify();
  return reply;
}

absl::StatusOr<ServiceCore::TaskPlan> ServiceCore::PlanOf(const store::LeaseToken& token) {
  TAPSIM_ASSIGN_OR_RETURN(sim::SweepSpec spec, PhysicsOf(token.run_id));
  if (token.task_index < 0 || token.task_index >= sim::TaskCount(spec)) {
    return absl::NotFoundError(absl::StrCat("run ", token.run_id, " has no task ", token.task_index));
  }
  std::vector<int> points = sim::PointsOfTask(spec, token.task_index);
  const int64_t taps = static_cast<int64_t>(spec.equilibrate) + spec.average;
  return TaskPlan{std::move(spec), std::move(points), taps};
}

absl::StatusOr<sim::PointSummary> ServiceCore::VerifiedSummary(const store::LeaseToken& token,
                                                               const TaskPlan& plan,
                                                               const sim::PointSummary& sent) {
  if (std::find(plan.points.begin(), plan.points.end(), sent.point) == plan.points.end()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "summary.point: ", sent.point, " does not belong to task ", token.task_index));
  }
  // At most one stored sample per tap of the point.
  TAPSIM_ASSIGN_OR_RETURN(
      std::vector<sim::Sample> stored,
      store_->SamplesAfter(token.run_id, sent.point, 0, static_cast<int>(plan.taps_per_point)));
  StoredPoint mine = RecountPoint(plan.spec, sent.point, stored);
  TAPSIM_RETURN_IF_ERROR(CheckSummary(plan.spec, sent, mine));
  // What is stored follows from the stored samples; n(s) (checked against
  // them) and the packing only the worker has.
  mine.summary.arch_sizes = sent.arch_sizes;
  mine.summary.final_packing = sent.final_packing;
  return std::move(mine.summary);
}

absl::StatusOr<store::AppendResult> ServiceCore::AppendSamples(
    const store::LeaseToken& token, absl::Span<const sim::Sample> samples) {
  // Only the lease's holder hears what is wrong with its samples.
  TAPSIM_RETURN_IF_ERROR(store_->VerifyLease(token));
  TAPSIM_ASSIGN_OR_RETURN(TaskPlan plan, PlanOf(token));
  for (const sim::Sample& s : samples) {
    TAPSIM_RETURN_IF_ERROR(CheckSample(plan.spec, plan.points, s));
  }
  TAPSIM_ASSIGN_OR_RETURN(store::AppendResult r, store_->AppendSamples(token, samples));
  samples_stored_ += r.inserted;
  samples_duplicate_ += r.duplicates;
  if (r.inserted > 0) Notify();
  return r;
}

absl::Status ServiceCore::SaveCheckpoint(const store::LeaseToken& token, absl::string_view blob,
                                         int64_t taps_done) {
  TAPSIM_RETURN_IF_ERROR(store_->SaveCheckpoint(token, blob, taps_done));
  Notify();
  return absl::OkStatus();
}

absl::Status ServiceCore::FinishPoint(const store::LeaseToken& token,
                                      const sim::PointSummary& summary) {
  // Checked before the point's samples are read to verify the summary.
  TAPSIM_RETURN_IF_ERROR(store_->VerifyLease(token));
  TAPSIM_ASSIGN_OR_RETURN(TaskPlan plan, PlanOf(token));
  TAPSIM_ASSIGN_OR_RETURN(sim::PointSummary verified, VerifiedSummary(token, plan, summary));
  TAPSIM_RETURN_IF_ERROR(store_->PutSummary(token, verified));
  Notify();
  return absl::OkStatus();
}

absl::Status ServiceCore::CompleteTask(const store::LeaseToken& token,
                                       absl::Span<const sim::PointSummary> summaries,
                                       int64_t taps_done) {
  TAPSIM_RETURN_IF_ERROR(store_->VerifyLease(token));
  TAPSIM_ASSIGN_OR_RETURN(TaskPlan plan, PlanOf(token));
  const int64_t total = plan.taps_per_point * static_cast<int64_t>(plan.points.size());
  if (taps_done != total) {
    return absl::InvalidArgumentError(
        absl::StrCat("taps_done: the task makes ", total, " taps, got ", taps_done));
  }
  std::set<int> want(plan.points.begin(), plan.points.end()), got;
  for (const sim::PointSummary& s : summaries) got.insert(s.point);
  if (got != want || summaries.size() != want.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "summaries: need exactly one per point of task ", token.task_index, " (",
        want.size(), " points), got ", summaries.size()));
  }
  std::vector<sim::PointSummary> verified;
  verified.reserve(summaries.size());
  for (const sim::PointSummary& s : summaries) {
    TAPSIM_ASSIGN_OR_RETURN(sim::PointSummary checked, VerifiedSummary(token, plan, s));
    verified.push_back(std::move(checked));
  }
  TAPSIM_RETURN_IF_ERROR(store_->CompleteTask(token, verified, Now()));
  {
    absl::MutexLock lock(&mu_);
    live_.erase(TaskKey{token.run_id, token.task_index});
  }
  Notify();
  return absl::OkStatus();
}

absl::StatusOr<bool> ServiceCore::FailTask(const store::LeaseToken& token, FailKind kind,
                                           absl::string_view raw_error) {
  // Only the lease's holder hears what is wrong with its text.
  TAPSIM_RETURN_IF_ERROR(store_->VerifyLease(token));
  const std::string error = TruncateUtf8(raw_error, kMaxErrorBytes);
  TAPSIM_RETURN_IF_ERROR(CheckText("error", error, kMaxErrorBytes, TextKind::kMultiline));
  switch (kind) {
    case FailKind::kReleased:
      TAPSIM_RETURN_IF_ERROR(store_->ReleaseTask(token, Now()));
      break;
    case FailKind::kPermanent:
    case FailKind::kTransient:
      TAPSIM_RETURN_IF_ERROR(store_->FailTask(
          token, error,
          kind == FailKind::kPermanent ? store::FailKind::kPermanent : store::FailKind::kTransient,
          Now()));
      break;
  }
  Notify();
  TAPSIM_ASSIGN_OR_RETURN(std::vector<store::TaskRecord> tasks, store_->ListTasks(token.run_id));
  for (const store::TaskRecord& t : tasks) {
    if (t.task_index == token.task_index) return t.state == store::TaskState::kQueued;
  }
  return false;
}

// --- Names -------------------------------------------------------------------

absl::StatusOr<int64_t> ParseRunName(absl::string_view name) {
  absl::string_view id = name;
  absl::ConsumePrefix(&id, "runs/");
  int64_t run = 0;
  if (!absl::SimpleAtoi(id, &run) || run <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("name: '", name, "' is not a run name such as runs/12 (or 12)"));
  }
  return run;
}

std::string RunName(int64_t run_id) { return absl::StrCat("runs/", run_id); }

absl::StatusOr<std::pair<int64_t, int>> ParseTaskName(absl::string_view name) {
  const size_t at = name.find("/tasks/");
  int task = -1;
  if (at == absl::string_view::npos || !absl::SimpleAtoi(name.substr(at + 7), &task) || task < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("task: '", name, "' is not a task name such as runs/12/tasks/0"));
  }
  TAPSIM_ASSIGN_OR_RETURN(int64_t run, ParseRunName(name.substr(0, at)));
  return std::make_pair(run, task);
}

std::string TaskName(int64_t run_id, int task_index) {
  return absl::StrCat("runs/", run_id, "/tasks/", task_index);
}

}  // namespace tapsim::server
