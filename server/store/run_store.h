// RunStore: the service's durable state (runs, their tasks, the lease queue,
// samples, summaries and the event log) behind one interface, in the manner of
// leveldb's Env. SqliteStore (sqlite_store.h) is the implementation; the
// service core and its tests see only this.
//
//   auto store = SqliteStore::Open(":memory:");
//   auto created = (*store)->CreateRun(new_run, {}, now);
//   auto lease = (*store)->LeaseTask({"worker-1", "alice", secret}, absl::Seconds(30), now);
//   if (lease.ok() && lease->has_value()) {
//     (*store)->AppendSamples((*lease)->token, samples);
//     (*store)->CompleteTask((*lease)->token, summaries, now);
//   }
//
// Contracts common to every method:
// - Every state change is one transaction: it happens whole or not at all.
// - Time is passed in (`now`); the store reads no clock, so tests drive it.
// - Errors: NOT_FOUND for an unknown run or task; ABORTED for a write under a
//   stale lease token (the task was re-leased, expired or finished: stop and
//   drop the task) or one without the lease's secret; PERMISSION_DENIED for
//   a write from another identity than the lease holder's;
//   FAILED_PRECONDITION for an operation the run's state forbids;
//   INVALID_ARGUMENT for malformed input (page tokens included); UNAVAILABLE
//   when the database is busy (retry); others as the database reports them.
// - Thread-safe: any thread may call any method.
#ifndef TAPSIM_SERVER_STORE_RUN_STORE_H_
#define TAPSIM_SERVER_STORE_RUN_STORE_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "absl/types/span.h"
#include "server/store/records.h"
#include "sim/sweep/sample.h"

namespace tapsim::store {

class RunStore {
 public:
  RunStore() = default;
  RunStore(const RunStore&) = delete;
  RunStore& operator=(const RunStore&) = delete;
  virtual ~RunStore() = default;

  // --- Runs ---------------------------------------------------------------

  // Stores a QUEUED run with one QUEUED task per entry of taps_per_task.
  // Idempotent: a request_id this owner used before returns that run (and
  // INVALID_ARGUMENT if its spec hash differs). Unless opt.force, a run with
  // the same spec_hash that is QUEUED, RUNNING or SUCCEEDED is returned
  // instead of a new one (the newest such run). A new run past
  // opt.max_active_per_owner is RESOURCE_EXHAUSTED, counted in the same
  // transaction.
  virtual absl::StatusOr<CreateRunResult> CreateRun(const NewRun& run, const CreateOptions& opt,
                                                    absl::Time now) = 0;
  virtual absl::StatusOr<RunRecord> GetRun(int64_t run_id) = 0;
  // Newest first. The page token resumes exactly after the last run returned,
  // whatever was created since; it is only valid with the same filter.
  virtual absl::StatusOr<RunPage> ListRuns(const RunFilter& filter, const PageRequest& page) = 0;
  // Runs of `owner` that have not finished (QUEUED or RUNNING).
  virtual absl::StatusOr<int64_t> CountActiveRuns(absl::string_view owner) = 0;
  // By task index.
  virtual absl::StatusOr<std::vector<TaskRecord>> ListTasks(int64_t run_id) = 0;
  // The run becomes CANCELLED; its queued tasks CANCELLED; its leased tasks
  // are flagged (Heartbeat reports it) and end CANCELLED when their worker
  // completes, fails or releases them, or their lease expires.
  // FAILED_PRECONDITION if the run has already finished.
  virtual absl::Status CancelRun(int64_t run_id, absl::Time now) = 0;
  // Requeues the FAILED and CANCELLED tasks of a FAILED or CANCELLED run
  // (checkpoints kept, failure counts reset); the run is active again.
  // FAILED_PRECONDITION for a run that has not finished or has succeeded.
  virtual absl::Status RetryRun(int64_t run_id, absl::Time now) = 0;

  // --- The lease queue ----------------------------------------------------

  // Leases the oldest queued task (lowest run id, then task index) to
  // request.worker until now + ttl, or returns nullopt when none is queued.
  // The task's attempt is incremented; the lease is fenced by
  // request.secret (its SHA-256 is stored) and bound to request.identity.
  // The run becomes RUNNING (started = now on its first lease).
  // RESOURCE_EXHAUSTED when the identity already holds request.max_leases
  // leased tasks; INVALID_ARGUMENT for an empty worker or secret.
  virtual absl::StatusOr<std::optional<Lease>> LeaseTask(const LeaseRequest& request,
                                                         absl::Duration ttl, absl::Time now) = 0;
  // OK if `token` names the live lease of its task, as every write below
  // checks it in its own transaction (the same errors); writes nothing. A
  // caller checks first when the write is costly to prepare.
  virtual absl::Status VerifyLease(const LeaseToken& token) = 0;
  // Extends the lease to now + its ttl and records progress (taps done in the
  // task, if given). A lease is valid until ExpireLeases reclaims it.
  virtual absl::StatusOr<HeartbeatResult> Heartbeat(const LeaseToken& token, absl::Time now,
                                                    std::optional<int64_t> taps_done) = 0;
  // Stores each sample once, keyed (run, point, tap): samples already stored
  // (a retried batch, or taps replayed after a resume) are counted as
  // duplicates and left as they are. One transaction per call; a batch that
  // stores nothing new logs no event.
  virtual absl::StatusOr<AppendResult> AppendSamples(const LeaseToken& token,
                                                     absl::Span<const sim::Sample> samples) = 0;
  // Stores (or replaces) the summary of one point and, when
  // summary.final_packing is not empty, its packing, in one transaction. A
  // summary (or packing) equal to the stored one changes nothing and logs no
  // event: resending is safe.
  virtual absl::Status PutSummary(const LeaseToken& token, const sim::PointSummary& summary) = 0;
  // Replaces the task's checkpoint; taps_done is the tap count it holds.
  virtual absl::Status SaveCheckpoint(const LeaseToken& token, absl::string_view blob,
                                      int64_t taps_done) = 0;
  // The task SUCCEEDED, with its summaries (stored as PutSummary does,
  // packings included when given), in one transaction; the run SUCCEEDED
  // when it was its last task. A task whose run was cancelled meanwhile ends
  // CANCELLED instead.
  virtual absl::Status CompleteTask(const LeaseToken& token,
                                    absl::Span<const sim::PointSummary> summaries,
                                    absl::Time now) = 0;
  // The attempt failed with `error`. A kTransient failure queues the task
  // again (checkpoint kept) until it has failed max_attempts times; then, or
  // at once for kPermanent, it is FAILED and so is its run (its other queued
  // tasks CANCELLED, leased ones flagged).
  virtual absl::Status FailTask(const LeaseToken& token, absl::string_view error,
                                FailKind kind, absl::Time now) = 0;
  // The worker gives the task back (it is shutting down, preempted, or the
  // server drains): QUEUED again with its checkpoint, counted against
  // neither limit.
  virtual absl::Status ReleaseTask(const LeaseToken& token, absl::Time now) = 0;
  // Reclaims every lease that expired at or before `now`: each task goes back
  // to QUEUED with its checkpoint (taps_done rewinds to it) and one more lease
  // loss counted; a task that has lost max_lease_losses leases in a row with
  // no checkpoint progress between them is FAILED, and so is its run. A
  // checkpoint further than the last resets the count. Returns the tasks
  // reclaimed.
  virtual absl::StatusOr<std::vector<TaskRef>> ExpireLeases(absl::Time now) = 0;

  // --- Health -------------------------------------------------------------

  // OK if the database can take a write now: it takes the write lock and
  // lets go (UNAVAILABLE while another connection holds it) and, after a
  // write failed for a reason of the file, tries a write of 64 KiB and rolls
  // it back (RESOURCE_EXHAUSTED while the disk or the size limit is full),
  // then commits a write that changes nothing (FAILED_PRECONDITION or
  // INTERNAL while the file cannot be written). The server's health check;
  // the only way WriteError() becomes OK again.
  virtual absl::Status CheckWritable() = 0;
  // Tasks LEASED now (a draining server waits for them to be released).
  virtual absl::StatusOr<int> CountLeased() = 0;
  // OK, or the error of the last write that failed for a reason of the
  // database file (locked, full, read-only, I/O) until CheckWritable finds
  // that a write would succeed again. Cheap: no database access.
  virtual absl::Status WriteError() = 0;
  // Tasks by state and the workers holding leases (read only).
  virtual absl::StatusOr<QueueStats> GetQueueStats() = 0;

  // --- Results and events -------------------------------------------------

  virtual absl::StatusOr<SamplePage> GetSamples(int64_t run_id, const PageRequest& page) = 0;
  // Up to `limit` samples of one point with tap > after_tap, by tap: what a
  // watcher that has seen taps up to after_tap has not (a point's samples
  // arrive in tap order).
  virtual absl::StatusOr<std::vector<sim::Sample>> SamplesAfter(int64_t run_id, int point,
                                                                int64_t after_tap, int limit) = 0;
  // Summaries by point, without their packings (final_packing empty).
  virtual absl::StatusOr<std::vector<sim::PointSummary>> GetSummaries(int64_t run_id) = 0;
  // The stored packing of one point. NOT_FOUND for an unknown run or a point
  // with no packing (not finished, or finished without one).
  virtual absl::StatusOr<PackingRecord> GetPacking(int64_t run_id, int point) = 0;
  // Up to `limit` events of the run (run_id 0: of every run) with seq >
  // after_seq, oldest first.
  virtual absl::StatusOr<std::vector<Event>> EventsAfter(int64_t run_id, int64_t after_seq,
                                                         int limit) = 0;
};

}  // namespace tapsim::store

#endif  // TAPSIM_SERVER_STORE_RUN_STORE_H_
