// SqliteStore: the RunStore on one SQLite database file.
//
// The connection runs in WAL mode (readers never block the writer; a crash
// mid-transaction leaves the last commit intact), with foreign keys on and a
// busy timeout. Every state change is one BEGIN IMMEDIATE transaction under
// the store's mutex: one writer, statements prepared once and cached.
//
// synchronous=NORMAL by default: in WAL mode it loses nothing on a process
// crash (SIGKILL of the server: every commit is already in the WAL file) and
// never corrupts; only an OS crash or power cut may undo the last commits
// before the next checkpoint. The queue heals that case by itself (a lost
// completion leaves a lease that expires; the task resumes from its last
// surviving checkpoint and its replayed samples are deduplicated), and
// NORMAL saves an fsync per transaction on the sample ingestion path.
// Options::synchronous_full trades that speed for durability of each commit
// across power loss.
//
// A write that fails for a reason of the file (locked by another process,
// full, read-only, I/O error) is refused with its error, naming the file, and
// rolled back whole; CheckWritable (the server's health) then reports it
// until a write succeeds again. Nothing committed is ever undone.
//
// Only the server opens the database; workers and clients go through it.
#ifndef TAPSIM_SERVER_STORE_SQLITE_STORE_H_
#define TAPSIM_SERVER_STORE_SQLITE_STORE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "server/store/run_store.h"
#include "server/store/schema.h"
#include "server/store/sqlite_db.h"
#include "server/store/token_store.h"
#include "util/status_macros.h"

namespace tapsim::store {

class SqliteStore final : public RunStore, public TokenStore {
 public:
  struct Options {
    // A task whose worker reported a failure (FailTask TRANSIENT) this many
    // times is FAILED, and so is its run.
    int max_attempts = 3;
    // A task whose lease expired this many times in a row with no progress
    // in between (no checkpoint further than the last) is FAILED too: a task
    // that kills or hangs its worker every time ends, while one that loses
    // leases to preempted or stopped workers but keeps checkpointing goes on.
    // Released tasks (FailTask RELEASED) count against neither limit.
    int max_lease_losses = 10;
    // How long a statement waits for a lock held by another connection
    // before UNAVAILABLE.
    absl::Duration busy_timeout = absl::Seconds(5);
    bool synchronous_full = false;  // see the file comment
    // The database may grow to about this many bytes (PRAGMA max_page_count;
    // never below its size at Open); 0: no limit. Past it every write that
    // needs a new page fails with RESOURCE_EXHAUSTED, as on a full disk.
    int64_t max_bytes = 0;
    // Where the store reports what it skipped while reading (a stored value
    // this build cannot read); may be empty. Called from any thread.
    std::function<void(absl::string_view)> log;
  };

  // Opens or creates the database at `path` (":memory:" for a private
  // in-memory one) and migrates it to the newest schema. FAILED_PRECONDITION
  // if the file has a newer schema than this build knows.
  static absl::StatusOr<std::unique_ptr<SqliteStore>> Open(const std::string& path,
                                                           const Options& options);
  static absl::StatusOr<std::unique_ptr<SqliteStore>> Open(const std::string& path) {
    return Open(path, Options());
  }
  // The same with a given migration list (tests of the migration mechanism).
  static absl::StatusOr<std::unique_ptr<SqliteStore>> OpenWithMigrations(
      const std::string& path, const Options& options,
      absl::Span<const internal::Migration> migrations);

  int schema_version() const { return schema_version_; }
  // Write transactions committed since Open (for tests and metrics).
  int64_t commits() const ABSL_LOCKS_EXCLUDED(mu_);

  absl::StatusOr<CreateRunResult> CreateRun(const NewRun& run, const CreateOptions& opt,
                                            absl::Time now) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<RunRecord> GetRun(int64_t run_id) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<RunPage> ListRuns(const RunFilter& filter, const PageRequest& page) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<int64_t> CountActiveRuns(absl::string_view owner) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<std::vector<TaskRecord>> ListTasks(int64_t run_id) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status CancelRun(int64_t run_id, absl::Time now) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status RetryRun(int64_t run_id, absl::Time now) override ABSL_LOCKS_EXCLUDED(mu_);

  absl::StatusOr<std::optional<Lease>> LeaseTask(const LeaseRequest& request, absl::Duration ttl,
                                                 absl::Time now) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status VerifyLease(const LeaseToken& token) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<HeartbeatResult> Heartbeat(const LeaseToken& token, absl::Time now,
                                            std::optional<int64_t> taps_done) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<AppendResult> AppendSamples(const LeaseToken& token,
                                             absl::Span<const sim::Sample> samples) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status PutSummary(const LeaseToken& token, const sim::PointSummary& summary) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status SaveCheckpoint(const LeaseToken& token, absl::string_view blob,
                              int64_t taps_done) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status CompleteTask(const LeaseToken& token, absl::Span<const sim::PointSummary> summaries,
                            absl::Time now) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status FailTask(const LeaseToken& token, absl::string_view error, FailKind kind,
                        absl::Time now) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status ReleaseTask(const LeaseToken& token, absl::Time now) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<std::vector<TaskRef>> ExpireLeases(absl::Time now) override
      ABSL_LOCKS_EXCLUDED(mu_);

  absl::Status CheckWritable() override ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<int> CountLeased() override ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status WriteError() override ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<QueueStats> GetQueueStats() override ABSL_LOCKS_EXCLUDED(mu_);

  absl::StatusOr<SamplePage> GetSamples(int64_t run_id, const PageRequest& page) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<std::vector<sim::Sample>> SamplesAfter(int64_t run_id, int point,
                                                        int64_t after_tap, int limit) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<std::vector<sim::PointSummary>> GetSummaries(int64_t run_id) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<PackingRecord> GetPacking(int64_t run_id, int point) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<std::vector<Event>> EventsAfter(int64_t run_id, int64_t after_seq,
                                                 int limit) override ABSL_LOCKS_EXCLUDED(mu_);

  absl::StatusOr<int64_t> CreateToken(absl::string_view user, int role,
                                      absl::string_view secret_hash, absl::Time now) override
      ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<std::vector<TokenRecord>> ListTokens() override ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<TokenRecord> GetToken(int64_t id) override ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status RevokeToken(int64_t id, absl::Time now) override ABSL_LOCKS_EXCLUDED(mu_);

 private:
  // The columns of a task that lease checks and state changes need.
  struct TaskRow {
    TaskRef ref;
    TaskState state = TaskState::kQueued;
    int64_t attempt = 0;
    int failures = 0;
    int lease_losses = 0;
    bool cancel_requested = false;
    int64_t lease_ttl_us = 0;
    int64_t lease_expires_us = 0;
    int64_t taps_done = 0, taps_total = 0;
    std::string lease_owner;
    std::string lease_secret_hash;  // SHA-256 (hex) of the live lease's secret; '' unless LEASED
    std::string lease_identity;
  };
  enum class AttemptEnd { kSucceeded, kFailed, kFailedForGood, kReleased, kExpired };

  SqliteStore(std::unique_ptr<internal::Db> db, const Options& options, int schema_version)
      : options_(options), schema_version_(schema_version), db_(std::move(db)) {}

  static absl::StatusOr<std::unique_ptr<SqliteStore>> OpenImpl(
      const std::string& path, const Options& options,
      absl::Span<const internal::Migration> migrations);

  // Runs `body` in one BEGIN IMMEDIATE transaction, committed if it returns
  // OK and rolled back otherwise. Refused with write_error_ while it is set.
  template <typename F>
  absl::Status InTransaction(F&& body) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  absl::Status AddEvent(int64_t run_id, int task_index, EventKind kind, absl::string_view payload,
                        std::optional<int> point = std::nullopt) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status CheckRunExists(int64_t run_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<RunRecord> ReadRun(int64_t run_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<std::optional<int64_t>> FindExisting(const NewRun& run, const CreateOptions& opt,
                                                      CreateRunResult::Outcome* outcome)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<int64_t> InsertRun(const NewRun& run, absl::Time now)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // sqlite_run_quota.cc: the owner's QUEUED and RUNNING runs, and the check
  // of CreateOptions::max_active_per_owner before a new run is inserted.
  absl::StatusOr<int64_t> CountActiveRunsLocked(absl::string_view owner)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status CheckActiveQuota(const NewRun& run, const CreateOptions& opt)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status SetRunState(int64_t run_id, RunState state, absl::Time now, absl::string_view error)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Ends an active run: its queued tasks CANCELLED, leased ones flagged.
  absl::Status StopRun(int64_t run_id, RunState state, absl::Time now, absl::string_view error)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  absl::StatusOr<std::optional<TaskRow>> LoadTask(const TaskRef& ref)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // NOT_FOUND for no such task; ABORTED unless it is LEASED under
  // token.attempt with token.secret; PERMISSION_DENIED if token.identity is
  // not the one that took the lease.
  absl::StatusOr<TaskRow> CheckLease(const LeaseToken& token) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Ends the task's lease in `state` (QUEUED, SUCCEEDED, FAILED, CANCELLED).
  // `failures` and `lease_losses` are the task's counts afterwards.
  absl::Status SetTaskState(const TaskRow& task, TaskState state, int failures, int lease_losses,
                            absl::string_view error) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status EndAttempt(const TaskRow& task, AttemptEnd how, absl::string_view error,
                          absl::Time now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status WriteSummary(const TaskRow& task, const sim::PointSummary& s)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  // In CheckWritable's open transaction: a write of 64 KiB, rolled back after
  // (whether the size limit or the disk has room again).
  absl::Status ProbeRoom() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // A commit that changes nothing (whether the file takes writes again).
  absl::Status ProbeCommit() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const Options options_;
  const int schema_version_;
  mutable absl::Mutex mu_;
  std::unique_ptr<internal::Db> db_ ABSL_GUARDED_BY(mu_);
  int64_t commits_ ABSL_GUARDED_BY(mu_) = 0;
  // The storage error (internal::IsStorageError) of the last failed write
  // transaction; OK again once CheckWritable's probe succeeds.
  absl::Status write_error_ ABSL_GUARDED_BY(mu_);
};

template <typename F>
absl::Status SqliteStore::InTransaction(F&& body) {
  // Until the health check finds the file writable again, every write is
  // refused at once with the error that stopped the last one, rather than
  // each waiting out the busy timeout (and holding every other call back).
  if (!write_error_.ok()) return write_error_;
  const absl::Status st = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    internal::Transaction txn(db_.get());
    TAPSIM_RETURN_IF_ERROR(txn.Begin());
    TAPSIM_RETURN_IF_ERROR(body());
    return txn.Commit();
  }();
  if (st.ok()) {
    ++commits_;  // a small write may fit where a larger one did not: write_error_ stays
  } else if (internal::IsStorageError(st)) {
    write_error_ = st;
  }
  return st;
}

}  // namespace tapsim::store

#endif  // TAPSIM_SERVER_STORE_SQLITE_STORE_H_
