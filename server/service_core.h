// ServiceCore: the service's domain logic over a RunStore, with no gRPC or
// HTTP in it (both faces call it; proto conversions live beside them). Users
// submit, read, list, watch, cancel and retry runs; workers lease tasks, stream
// samples and checkpoints, heartbeat, and complete or fail them.
//
//   auto core = std::make_unique<ServiceCore>(std::move(store), ServiceOptions{});
//   core->Start();  // the lease sweeper
//   TAPSIM_ASSIGN_OR_RETURN(SubmitResult r, core->Submit({submitted, "alice@lab", "", false}));
//
// What the core adds to the store: specs are parsed and validated at the edge
// (nothing invalid is stored), each lease gets a fresh random secret and is
// bound to the identity that took it, samples are range-checked against the
// task they are sent under and summaries recomputed from the stored samples
// (result_checks.h), a long-poll lease waits for work, a cancelled
// task is ended when its worker next heartbeats (and told to stop), expired
// leases are swept back to the queue, and watchers are woken on every change.
//
// Thread-safe. Blocking calls (LeaseTask, RunWatch::Next) wait at most until
// their deadline and return early on Shutdown().
#ifndef TAPSIM_SERVER_SERVICE_CORE_H_
#define TAPSIM_SERVER_SERVICE_CORE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "server/run_limits.h"
#include "server/store/records.h"
#include "server/store/run_store.h"

namespace tapsim::server {

struct ServiceOptions {
  // A lease lives this long unless a heartbeat renews it.
  absl::Duration lease_ttl = absl::Seconds(20);
  // Workers are asked to heartbeat this often; it bounds how late a worker
  // hears that its run was cancelled.
  absl::Duration heartbeat_interval = absl::Seconds(1);
  // The longest a LeaseTask long-poll waits.
  absl::Duration max_lease_wait = absl::Seconds(30);
  // How often expired leases are swept back to the queue.
  absl::Duration sweep_interval = absl::Seconds(1);
  // One identity may hold at most this many leased tasks at once; LeaseTask
  // is refused (RESOURCE_EXHAUSTED) beyond it.
  int max_leases_per_identity = 16;
  // Recorded with each run ("0.1.0 A1 B1 C1 D1").
  std::string code_version;
  // The time source (tests pass a fake); waits still use the real clock.
  std::function<absl::Time()> clock = [] { return absl::Now(); };
  // How big a run Submit accepts (server/run_limits.h).
  RunLimits limits;
  // Runs not finished yet (QUEUED or RUNNING) that one owner may have; the
  // next submit is refused with RESOURCE_EXHAUSTED. Admins too: the queue is
  // shared. 0: no limit.
  int max_queued_runs = 100;
};

struct SubmitRequest {
  wire::SubmittedSpec submitted;  // already validated by wire::SubmittedFromProto
  std::string owner;
  std::string request_id;  // empty: none
  bool force = false;
};

struct SubmitResult {
  store::RunRecord run;
  bool existing = false;  // an identical spec or a repeated request_id
};

// One task as a watcher sees it: the stored record and what its worker last
// reported.
struct TaskProgressInfo {
  store::TaskRecord task;
  std::vector<int> points;
  int current_point = 0;
  double taps_per_second = 0;  // measured by the worker over its lease
};

struct RunSnapshotInfo {
  store::RunRecord run;
  std::vector<TaskProgressInfo> tasks;
  std::vector<sim::PointSummary> summaries;
};

// One step of a watch stream.
struct WatchUpdate {
  enum class Kind { kSnapshot, kProgress, kSamples, kSummary, kRun };
  Kind kind = Kind::kRun;
  int64_t seq = 0;  // of the last event folded into it
  absl::Time time;
  RunSnapshotInfo snapshot;           // kSnapshot
  TaskProgressInfo progress;          // kProgress
  std::vector<sim::Sample> samples;   // kSamples
  sim::PointSummary summary;          // kSummary
  store::RunRecord run;               // kRun (and the final state)
};

class ServiceCore;

// One watcher's position in a run's event log. Not thread-safe: one per
// stream.
class RunWatch {
 public:
  // The next updates, waiting until `deadline` for some; empty when none came.
  // The first call of a watch started with after_seq 0 returns the snapshot.
  // After a final run state nothing more comes (done()).
  absl::StatusOr<std::vector<WatchUpdate>> Next(absl::Time deadline);
  bool done() const { return done_; }

 private:
  friend class ServiceCore;
  RunWatch(ServiceCore* core, int64_t run_id, int64_t after_seq, bool include_samples)
      : core_(core), run_id_(run_id), seq_(after_seq), include_samples_(include_samples),
        need_snapshot_(after_seq == 0) {}

  // The events of one read folded: the seq of the newest event behind each
  // update to make.
  struct FoldedEvents {
    std::map<int, int64_t> progress, samples;  // task -> seq
    std::map<int, int64_t> summaries;          // point -> seq
    bool run_changed = false;
  };

  // The first update of a watch from the start: the snapshot (and, with
  // samples, every sample stored so far).
  absl::Status AddSnapshot(std::vector<WatchUpdate>& out);
  // The events after seq_, waiting until `deadline` for the first; empty if
  // none came.
  absl::StatusOr<std::vector<store::Event>> WaitForEvents(absl::Time deadline);
  // With no new event: the final run update if the run has finished.
  absl::Status AddEndIfFinished(std::vector<WatchUpdate>& out);
  FoldedEvents Fold(const std::vector<store::Event>& events) const;
  // One update per task of `seq_by_task` (by point for summaries), at `now`.
  absl::Status AddProgress(const std::map<int, int64_t>& seq_by_task, absl::Time now,
                           std::vector<WatchUpdate>& out);
  absl::Status AddSummaries(const std::map<int, int64_t>& seq_by_point, absl::Time now,
                            std::vector<WatchUpdate>& out);
  // Appends the task's samples not sent yet, labelled `seq`.
  absl::Status AddSamples(int task_index, int64_t seq, std::vector<WatchUpdate>& out);
  // The run's record as it is now, labelled seq_.
  absl::Status AddRun(absl::Time now, std::vector<WatchUpdate>& out);

  ServiceCore* const core_;
  const int64_t run_id_;
  int64_t seq_;
  const bool include_samples_;
  bool need_snapshot_;
  bool done_ = false;
  std::map<int, int64_t> last_tap_sent_;  // by point
};

// What a worker gets with a lease. lease.token.secret is the lease's fencing
// secret: it goes to the worker that took it and nowhere else.
struct LeaseGrant {
  store::Lease lease;
  wire::SubmittedSpec spec;
  std::vector<int> points;
  absl::Duration heartbeat_interval;
};

struct HeartbeatReply {
  absl::Time expires;
  bool cancelled = false;  // the task has been ended: the worker must stop
};

enum class FailKind { kPermanent, kTransient, kReleased };

// The service at a glance (the server's /metrics).
struct ServiceStats {
  store::QueueStats queue;
  double taps_per_second = 0;   // summed over the leased tasks, as their workers report
  int64_t samples_stored = 0;   // new samples stored since this core started
  int64_t samples_duplicate = 0;  // retried samples acknowledged without storing
};

class ServiceCore {
 public:
  ServiceCore(std::unique_ptr<store::RunStore> store, ServiceOptions options);
  ServiceCore(const ServiceCore&) = delete;
  ServiceCore& operator=(const ServiceCore&) = delete;
  ~ServiceCore();  // Shutdown()

  // Starts the lease sweeper thread.
  void Start();
  // Stops leasing (LeaseTask: UNAVAILABLE "draining") but keeps taking the
  // writes of running tasks, so workers can checkpoint and release; each
  // running task's worker is asked to (TaskStream Release) at its next
  // heartbeat.
  void Drain();
  // Drain(), wakes every waiter, stops the sweeper. Idempotent.
  void Shutdown();
  bool draining() const { return draining_.load(); }
  // OK when the database takes writes and the server is not draining.
  absl::Status CheckHealth();
  // Tasks leased now, by any worker (a draining server waits for them).
  absl::StatusOr<int> LeasedTasks() { return store_->CountLeased(); }
  absl::StatusOr<ServiceStats> Stats();

  // --- Users -----------------------------------------------------------------
  // Refused with the database's error (UNAVAILABLE locked, RESOURCE_EXHAUSTED
  // full, ...) while its last write failed for a reason of the file, until
  // the health check finds it writable again. INVALID_ARGUMENT for a spec
  // beyond options.limits or an owner that is not a user name
  // (CheckUserName); RESOURCE_EXHAUSTED when the owner already has
  // max_queued_runs unfinished runs (a repeated request_id or an identical
  // spec still returns its run). Nothing is stored when refused.
  absl::StatusOr<SubmitResult> Submit(const SubmitRequest& request);
  absl::StatusOr<store::RunRecord> GetRun(int64_t run_id);
  // `filter` in the language of run_filter.h.
  absl::StatusOr<store::RunPage> ListRuns(absl::string_view filter, const store::PageRequest& page);
  absl::StatusOr<store::RunRecord> CancelRun(int64_t run_id);
  // Requeues the FAILED and CANCELLED tasks of a FAILED or CANCELLED run
  // (checkpoints kept, failure counts reset) and wakes idle workers and
  // watchers; returns the run, active again. FAILED_PRECONDITION for a run
  // that has not finished or has succeeded, or whose spec this build cannot
  // run (it would only fail again); NOT_FOUND for an unknown run.
  absl::StatusOr<store::RunRecord> RetryRun(int64_t run_id);
  absl::StatusOr<RunSnapshotInfo> Snapshot(int64_t run_id);
  // Samples by (point, tap), paged; with `point`, that point's only.
  absl::StatusOr<store::SamplePage> GetSamples(int64_t run_id, std::optional<int> point,
                                               const store::PageRequest& page);
  absl::StatusOr<std::vector<sim::PointSummary>> GetSummaries(int64_t run_id);
  // The final packing of one point. INVALID_ARGUMENT for a point outside the
  // run's intensities; NOT_FOUND for an unknown run or a point without a
  // packing yet (the message says the run's state).
  absl::StatusOr<store::PackingRecord> GetPacking(int64_t run_id, int point);
  absl::StatusOr<std::unique_ptr<RunWatch>> Watch(int64_t run_id, int64_t after_seq,
                                                  bool include_samples);
  // The submitted spec of a stored run.
  absl::StatusOr<wire::SubmittedSpec> SpecOf(const store::RunRecord& run);

  // --- Workers ---------------------------------------------------------------
  // Every write names its lease with a token whose secret is the one its
  // grant carried and whose identity is the authenticated caller's (the
  // faces fill it): ABORTED for a stale lease or a wrong secret,
  // PERMISSION_DENIED for another identity than the one that took the lease.
  // What a write carries is checked before anything of it is stored
  // (INVALID_ARGUMENT naming the field).

  // Waits up to `wait` (capped by max_lease_wait) for a queued task and
  // leases it to `identity` (the authenticated caller) under a new secret.
  // `worker` (1 to 256 bytes, one line) names the worker in the watch.
  // UNAVAILABLE while draining, and while the last write failed for a reason
  // of the database file (store::RunStore::WriteError) until the health check
  // finds it writable again; RESOURCE_EXHAUSTED while `identity` holds
  // max_leases_per_identity leased tasks.
  absl::StatusOr<std::optional<LeaseGrant>> LeaseTask(absl::string_view identity,
                                                      absl::string_view worker,
                                                      absl::Duration wait);
  absl::StatusOr<HeartbeatReply> Heartbeat(const store::LeaseToken& token, int64_t taps_done,
                                           int current_point, double taps_per_second);
  // Each sample is range-checked (result_checks.h CheckSample); one bad
  // sample refuses the batch whole.
  absl::StatusOr<store::AppendResult> AppendSamples(const store::LeaseToken& token,
                                                    absl::Span<const sim::Sample> samples);
  absl::Status SaveCheckpoint(const store::LeaseToken& token, absl::string_view blob,
                              int64_t taps_done);
  // A point of the task finished: its summary and (summary.final_packing,
  // may be empty) its packing, stored together; resending is harmless.
  // INVALID_ARGUMENT for a point that is not the task's, or a summary that
  // is not the one of the point's stored samples (result_checks.h
  // CheckSummary). What is stored is the server's recomputation, with the
  // worker's n(s) and packing.
  absl::Status FinishPoint(const store::LeaseToken& token, const sim::PointSummary& summary);
  // REQUIRES of the request: one summary per point of the task, each checked
  // and stored as FinishPoint's; taps_done equals the task's total.
  absl::Status CompleteTask(const store::LeaseToken& token,
                            absl::Span<const sim::PointSummary> summaries, int64_t taps_done);
  // Returns whether the task was queued again. `error`: valid UTF-8 without
  // control characters but newlines and tabs (INVALID_ARGUMENT otherwise),
  // cut to kMaxErrorBytes.
  absl::StatusOr<bool> FailTask(const store::LeaseToken& token, FailKind kind,
                                absl::string_view error);

  // The longest worker id and failure text kept.
  static constexpr size_t kMaxWorkerBytes = 256;
  static constexpr size_t kMaxErrorBytes = 4096;

 private:
  friend class RunWatch;
  using TaskKey = std::pair<int64_t, int>;  // (run id, task index)
  struct Live {
    int current_point = 0;
    double taps_per_second = 0;
  };
  struct TaskPlan {
    sim::SweepSpec spec;
    std::vector<int> points;
    int64_t taps_per_point = 0;
  };

  absl::Time Now() const { return options_.clock(); }
  // Wakes every waiter (lease long-polls, watches).
  void Notify();
  // Waits until Notify() has been called since `seen` or `deadline`; returns
  // the generation now.
  int64_t WaitForChange(int64_t seen, absl::Time deadline);
  int64_t generation();
  void SweepLoop();

  // A run's submitted spec, parsed once and cached; PhysicsOf is its physics.
  absl::StatusOr<wire::SubmittedSpec> SubmittedOf(int64_t run_id);
  absl::StatusOr<sim::SweepSpec> PhysicsOf(int64_t run_id);
  absl::StatusOr<TaskPlan> PlanOf(const store::LeaseToken& token);
  // `sent` checked against the point's stored samples (INVALID_ARGUMENT for
  // a point not of the task, or a mismatch); returns the summary to store:
  // the recomputed one, with sent's n(s) and packing.
  absl::StatusOr<sim::PointSummary> VerifiedSummary(const store::LeaseToken& token,
                                                    const TaskPlan& plan,
                                                    const sim::PointSummary& sent);
  absl::StatusOr<std::vector<TaskProgressInfo>> Tasks(int64_t run_id);
  // A task whose run was cancelled: ended now so its worker can be told.
  absl::Status EndCancelled(const store::LeaseToken& token);

  const ServiceOptions options_;
  const std::unique_ptr<store::RunStore> store_;
  std::atomic<bool> draining_{false};
  std::atomic<int64_t> samples_stored_{0}, samples_duplicate_{0};

  absl::Mutex notify_mu_;
  absl::CondVar changed_;
  int64_t generation_ ABSL_GUARDED_BY(notify_mu_) = 0;
  bool shutdown_ ABSL_GUARDED_BY(notify_mu_) = false;

  absl::Mutex mu_;
  absl::flat_hash_map<TaskKey, Live> live_ ABSL_GUARDED_BY(mu_);
  absl::flat_hash_map<int64_t, wire::SubmittedSpec> specs_ ABSL_GUARDED_BY(mu_);  // parsed, by run

  std::thread sweeper_;
};

// "runs/12" or "12" -> 12; INVALID_ARGUMENT otherwise.
absl::StatusOr<int64_t> ParseRunName(absl::string_view name);
std::string RunName(int64_t run_id);
// "runs/12/tasks/3" -> (12, 3).
absl::StatusOr<std::pair<int64_t, int>> ParseTaskName(absl::string_view name);
std::string TaskName(int64_t run_id, int task_index);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_SERVICE_CORE_H_
