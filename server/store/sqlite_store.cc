// SqliteStore: opening and runs. The lease queue is in sqlite_queue.cc,
// results and events in sqlite_results.cc.
#include "server/store/sqlite_store.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <sqlite3.h>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/store/page_token.h"
#include "server/store/record_columns.h"

namespace tapsim::store {
namespace {

using internal::Stmt;
using internal::ToMicros;

// SELECT of a RunRecord's columns; a WHERE clause follows.
const std::string& RunSelect() {
  static const std::string* const kSql = new std::string(absl::StrCat(
      "SELECT ", internal::ColumnList<RunRecord>(internal::RunColumns{}), " FROM runs r"));
  return *kSql;
}

const std::string& TaskSelect() {
  static const std::string* const kSql = new std::string(absl::StrCat(
      "SELECT ", internal::ColumnList<TaskRecord>(internal::TaskColumns{}),
      " FROM tasks t LEFT JOIN checkpoints c ON c.run_id = t.run_id AND c.task_index = "
      "t.task_index WHERE t.run_id = ? ORDER BY t.task_index"));
  return *kSql;
}

// 64-bit FNV-1a: a stable fingerprint of a filter, so that a page token is
// refused with a different filter (and across restarts it stays valid).
uint64_t Fingerprint(absl::string_view s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string FilterKey(const RunFilter& f) {
  auto opt = [](const std::optional<std::string>& s) { return s ? "=" + *s : std::string("-"); };
  auto time = [](const std::optional<absl::Time>& t) {
    return t ? absl::StrCat(ToMicros(*t)) : std::string("-");
  };
  // A filter without a model keys as before version 2, so old page tokens stay valid.
  return absl::StrCat(f.state ? static_cast<int>(*f.state) : 0, "|", opt(f.label), "|", opt(f.tag),
                      "|", opt(f.owner), "|", time(f.created_after), "|", time(f.created_before),
                      f.model ? "|model" + opt(f.model) : std::string());
}

// A value bound to a dynamically built query.
struct SqlValue {
  SqlValue(int64_t v) : is_text(false), i(v) {}                // NOLINT: implicit on purpose
  SqlValue(std::string v) : is_text(true), s(std::move(v)) {}  // NOLINT
  bool is_text;
  int64_t i = 0;
  std::string s;
};

}  // namespace

// --- Opening ---------------------------------------------------------------

absl::StatusOr<std::unique_ptr<SqliteStore>> SqliteStore::Open(const std::string& path,
                                                               const Options& options) {
  return OpenWithMigrations(path, options, internal::Migrations());
}

absl::StatusOr<std::unique_ptr<SqliteStore>> SqliteStore::OpenWithMigrations(
    const std::string& path, const Options& options,
    absl::Span<const internal::Migration> migrations) {
  if (options.max_attempts < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_attempts: must be >= 1, got ", options.max_attempts));
  }
  if (options.max_lease_losses < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_lease_losses: must be >= 1, got ", options.max_lease_losses));
  }
  if (options.max_bytes < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_bytes: must be >= 0, got ", options.max_bytes));
  }
  absl::StatusOr<std::unique_ptr<SqliteStore>> store = OpenImpl(path, options, migrations);
  if (store.ok()) return store;
  // Every failure names the file, so "--db" mistakes are plain to see.
  // (SqliteError names it already.)
  if (absl::StartsWith(store.status().message(), absl::StrCat("database ", path, ": "))) {
    return store.status();
  }
  return absl::Status(store.status().code(),
                      absl::StrCat("database ", path, ": ", store.status().message()));
}

absl::StatusOr<std::unique_ptr<SqliteStore>> SqliteStore::OpenImpl(
    const std::string& path, const Options& options,
    absl::Span<const internal::Migration> migrations) {
  TAPSIM_ASSIGN_OR_RETURN(std::unique_ptr<internal::Db> db, internal::Db::Open(path));
  TAPSIM_RETURN_IF_ERROR(db->Exec(
      absl::StrCat("PRAGMA busy_timeout = ", absl::ToInt64Milliseconds(options.busy_timeout))));
  {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db->Prepare("PRAGMA journal_mode = WAL"));
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    std::string mode = row ? q.Text(0) : "";
    // An in-memory database has no journal file to speak of: "memory".
    if (mode != "wal" && mode != "memory") {
      return absl::FailedPreconditionError(
          absl::StrCat("cannot put ", path, " in WAL mode (journal_mode is '", mode,
                       "'); is it on a network file system? Put the database on a local disk"));
    }
  }
  TAPSIM_RETURN_IF_ERROR(db->Exec(options.synchronous_full ? "PRAGMA synchronous = FULL"
                                                           : "PRAGMA synchronous = NORMAL"));
  TAPSIM_RETURN_IF_ERROR(db->Exec("PRAGMA foreign_keys = ON"));
  TAPSIM_ASSIGN_OR_RETURN(int version, internal::ApplyMigrations(db.get(), migrations));
  if (options.max_bytes > 0) {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db->Prepare("PRAGMA page_size"));
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    const int64_t page = row && q.Int(0) > 0 ? q.Int(0) : 4096;
    TAPSIM_RETURN_IF_ERROR(db->Exec(absl::StrCat(
        "PRAGMA max_page_count = ", std::max<int64_t>(1, options.max_bytes / page))));
  }
  return std::unique_ptr<SqliteStore>(new SqliteStore(std::move(db), options, version));
}

int64_t SqliteStore::commits() const {
  absl::MutexLock lock(&mu_);
  return commits_;
}

// --- Shared helpers -----------------------------------------------------------

absl::Status SqliteStore::AddEvent(int64_t run_id, int task_index, EventKind kind,
                                   absl::string_view payload, std::optional<int> point) {
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("INSERT INTO events(run_id, task_index, kind, "
                                               "payload, point) VALUES (?, ?, ?, ?, ?)"));
  return q.BindAll(run_id, task_index, kind, payload, point).Run();
}

absl::Status SqliteStore::CheckRunExists(int64_t run_id) {
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("SELECT 1 FROM runs WHERE id = ?"));
  TAPSIM_ASSIGN_OR_RETURN(bool row, q.Bind(1, run_id).Step());
  if (!row) return absl::NotFoundError(absl::StrCat("run ", run_id, " not found"));
  return absl::OkStatus();
}

absl::StatusOr<RunRecord> SqliteStore::ReadRun(int64_t run_id) {
  RunRecord r;
  {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(absl::StrCat(RunSelect(), " WHERE r.id = ?")));
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Bind(1, run_id).Step());
    if (!row) return absl::NotFoundError(absl::StrCat("run ", run_id, " not found"));
    TAPSIM_RETURN_IF_ERROR(internal::ReadColumns(q, 0, internal::RunColumns{}, r));
  }
  TAPSIM_ASSIGN_OR_RETURN(Stmt t,
                          db_->Prepare("SELECT tag FROM run_tags WHERE run_id = ? ORDER BY tag"));
  t.Bind(1, run_id);
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, t.Step());
    if (!row) break;
    r.tags.push_back(t.Text(0));
  }
  return r;
}

absl::Status SqliteStore::SetRunState(int64_t run_id, RunState state, absl::Time now,
                                      absl::string_view error) {
  if (IsFinished(state)) {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("UPDATE runs SET state = ?, finished_us = ?, error = ? WHERE id = ?"));
    TAPSIM_RETURN_IF_ERROR(q.BindAll(state, ToMicros(now), error, run_id).Run());
  } else if (state == RunState::kRunning) {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("UPDATE runs SET state = ?, started_us = COALESCE(started_us, ?), "
                             "finished_us = NULL, error = '' WHERE id = ?"));
    TAPSIM_RETURN_IF_ERROR(q.BindAll(state, ToMicros(now), run_id).Run());
  } else {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q,
        db_->Prepare("UPDATE runs SET state = ?, finished_us = NULL, error = '' WHERE id = ?"));
    TAPSIM_RETURN_IF_ERROR(q.BindAll(state, run_id).Run());
  }
  return AddEvent(run_id, -1, EventKind::kRunState, RunStateName(state));
}

absl::Status SqliteStore::StopRun(int64_t run_id, RunState state, absl::Time now,
                                  absl::string_view error) {
  TAPSIM_RETURN_IF_ERROR(SetRunState(run_id, state, now, error));
  std::vector<int> queued;
  {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("SELECT task_index FROM tasks WHERE run_id = ? AND state = ?"));
    q.BindAll(run_id, TaskState::kQueued);
    while (true) {
      TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
      if (!row) break;
      queued.push_back(static_cast<int>(q.Int(0)));
    }
  }
  {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("UPDATE tasks SET state = ? WHERE run_id = ? AND state = ?"));
    TAPSIM_RETURN_IF_ERROR(q.BindAll(TaskState::kCancelled, run_id, TaskState::kQueued).Run());
  }
  for (int task : queued) {
    TAPSIM_RETURN_IF_ERROR(AddEvent(run_id, task, EventKind::kTaskState, "state=CANCELLED"));
  }
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt q, db_->Prepare("UPDATE tasks SET cancel_requested = 1 WHERE run_id = ? AND state = ?"));
  return q.BindAll(run_id, TaskState::kLeased).Run();
}

// --- Runs ----------------------------------------------------------------------

absl::StatusOr<std::optional<int64_t>> SqliteStore::FindExisting(
    const NewRun& run, const CreateOptions& opt, CreateRunResult::Outcome* outcome) {
  if (!run.request_id.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("SELECT id, spec_hash FROM runs WHERE owner = ? AND request_id = ?"));
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(run.owner, run.request_id).Step());
    if (row) {
      if (q.Text(1) != run.spec_hash) {
        return absl::InvalidArgumentError(
            absl::StrCat("request_id: '", run.request_id, "' was already used for run ", q.Int(0),
                         " with a different spec; use a new request_id for a new submit"));
      }
      *outcome = CreateRunResult::Outcome::kSameRequest;
      return q.Int(0);
    }
  }
  if (opt.force) return std::nullopt;
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("SELECT id FROM runs WHERE spec_hash = ? AND "
                                               "state IN (?, ?, ?) ORDER BY id DESC LIMIT 1"));
  TAPSIM_ASSIGN_OR_RETURN(
      bool row,
      q.BindAll(run.spec_hash, RunState::kQueued, RunState::kRunning, RunState::kSucceeded).Step());
  if (!row) return std::nullopt;
  *outcome = CreateRunResult::Outcome::kSameSpec;
  return q.Int(0);
}

absl::StatusOr<int64_t> SqliteStore::InsertRun(const NewRun& run, absl::Time now) {
  int64_t id;
  {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("INSERT INTO runs(spec, spec_hash, owner, label, request_id, "
                             "code_version, state, created_us, model) VALUES (?, ?, ?, ?, ?, ?, ?, "
                             "?, ?)"));
    TAPSIM_RETURN_IF_ERROR(q.BindAll(run.spec, run.spec_hash, run.owner, run.label, run.request_id,
                                     run.code_version, RunState::kQueued, ToMicros(now), run.model)
                               .Run());
    id = db_->LastInsertRowId();
  }
  {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("INSERT OR IGNORE INTO run_tags(run_id, tag) VALUES (?, ?)"));
    for (const std::string& tag : run.tags) {
      TAPSIM_RETURN_IF_ERROR(q.BindAll(id, tag).Run());
    }
  }
  {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q,
                            db_->Prepare("INSERT INTO tasks(run_id, task_index, state, taps_total) "
                                         "VALUES (?, ?, ?, ?)"));
    for (size_t i = 0; i < run.taps_per_task.size(); ++i) {
      TAPSIM_RETURN_IF_ERROR(
          q.BindAll(id, static_cast<int64_t>(i), TaskState::kQueued, run.taps_per_task[i]).Run());
    }
  }
  TAPSIM_RETURN_IF_ERROR(AddEvent(id, -1, EventKind::kRunCreated, "state=QUEUED"));
  return id;
}

absl::StatusOr<CreateRunResult> SqliteStore::CreateRun(const NewRun& run, const CreateOptions& opt,
                                                       absl::Time now) {
  if (run.spec_hash.empty()) return absl::InvalidArgumentError("spec_hash: must not be empty");
  if (run.taps_per_task.empty()) {
    return absl::InvalidArgumentError("taps_per_task: a run needs at least one task");
  }
  for (size_t i = 0; i < run.taps_per_task.size(); ++i) {
    if (run.taps_per_task[i] < 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("taps_per_task[", i, "]: must be >= 1, got ", run.taps_per_task[i]));
    }
  }
  absl::MutexLock lock(&mu_);
  CreateRunResult result;
  const absl::Status st = InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(std::optional<int64_t> existing,
                            FindExisting(run, opt, &result.outcome));
    if (existing) {
      result.run_id = *existing;
      return absl::OkStatus();
    }
    TAPSIM_RETURN_IF_ERROR(CheckActiveQuota(run, opt));
    result.outcome = CreateRunResult::Outcome::kCreated;
    TAPSIM_ASSIGN_OR_RETURN(result.run_id, InsertRun(run, now));
    return absl::OkStatus();
  });
  if (!st.ok()) return st;
  return result;
}

absl::StatusOr<RunRecord> SqliteStore::GetRun(int64_t run_id) {
  absl::MutexLock lock(&mu_);
  return ReadRun(run_id);
}

absl::StatusOr<RunPage> SqliteStore::ListRuns(const RunFilter& filter, const PageRequest& page) {
  TAPSIM_ASSIGN_OR_RETURN(int size, internal::PageSize(page.page_size, kMaxRunPageSize));
  const uint64_t fp = Fingerprint(FilterKey(filter));
  // Only the ids: each run of the page is read whole by ReadRun.
  std::string sql = "SELECT r.id FROM runs r WHERE 1 = 1";
  std::vector<SqlValue> args;
  auto where = [&](absl::string_view cond, SqlValue v) {
    absl::StrAppend(&sql, " AND ", cond);
    args.push_back(std::move(v));
  };
  if (filter.state) where("r.state = ?", static_cast<int64_t>(*filter.state));
  if (filter.model) where("r.model = ?", *filter.model);
  if (filter.label) where("r.label = ?", *filter.label);
  if (filter.owner) where("r.owner = ?", *filter.owner);
  if (filter.tag) {
    where("EXISTS (SELECT 1 FROM run_tags g WHERE g.run_id = r.id AND g.tag = ?)", *filter.tag);
  }
  if (filter.created_after) where("r.created_us > ?", ToMicros(*filter.created_after));
  if (filter.created_before) where("r.created_us < ?", ToMicros(*filter.created_before));
  if (!page.page_token.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(std::vector<int64_t> t,
                            internal::ParsePageToken(page.page_token, "runs", 2));
    if (static_cast<uint64_t>(t[1]) != fp) {
      return absl::InvalidArgumentError(
          "page_token: it was issued for a different filter; repeat the filter of the first call");
    }
    where("r.id < ?", t[0]);
  }
  absl::StrAppend(&sql, " ORDER BY r.id DESC LIMIT ?");
  args.push_back(static_cast<int64_t>(size) + 1);

  absl::MutexLock lock(&mu_);
  std::vector<int64_t> ids;
  {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(sql));
    for (size_t i = 0; i < args.size(); ++i) {
      const int index = static_cast<int>(i) + 1;
      if (args[i].is_text) {
        q.Bind(index, args[i].s);
      } else {
        q.Bind(index, args[i].i);
      }
    }
    while (true) {
      TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
      if (!row) break;
      ids.push_back(q.Int(0));
    }
  }
  RunPage out;
  if (ids.size() > static_cast<size_t>(size)) {
    ids.resize(size);
    out.next_page_token = internal::MakePageToken("runs", {ids.back(), static_cast<int64_t>(fp)});
  }
  for (int64_t id : ids) {
    TAPSIM_ASSIGN_OR_RETURN(RunRecord r, ReadRun(id));
    out.runs.push_back(std::move(r));
  }
  return out;
}

absl::Status SqliteStore::CancelRun(int64_t run_id, absl::Time now) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("SELECT state FROM runs WHERE id = ?"));
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Bind(1, run_id).Step());
    if (!row) return absl::NotFoundError(absl::StrCat("run ", run_id, " not found"));
    const RunState state = static_cast<RunState>(q.Int(0));
    if (IsFinished(state)) {
      return absl::FailedPreconditionError(absl::StrCat("run ", run_id, " has already finished (",
                                                        RunStateName(state),
                                                        "); there is nothing to cancel"));
    }
    return StopRun(run_id, RunState::kCancelled, now, "");
  });
}

absl::Status SqliteStore::RetryRun(int64_t run_id, absl::Time now) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    bool started;
    {
      TAPSIM_ASSIGN_OR_RETURN(Stmt q,
                              db_->Prepare("SELECT state, started_us FROM runs WHERE id = ?"));
      TAPSIM_ASSIGN_OR_RETURN(bool row, q.Bind(1, run_id).Step());
      if (!row) return absl::NotFoundError(absl::StrCat("run ", run_id, " not found"));
      const RunState state = static_cast<RunState>(q.Int(0));
      if (state != RunState::kFailed && state != RunState::kCancelled) {
        return absl::FailedPreconditionError(
            absl::StrCat("run ", run_id, " is ", RunStateName(state),
                         "; only a FAILED or CANCELLED run can be retried"));
      }
      started = !q.IsNull(1);
    }
    {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q, db_->Prepare("UPDATE tasks SET state = ?, failures = 0, lease_losses = 0, "
                               "error = '', "
                               "cancel_requested = 0, taps_done = checkpoint_taps_done "
                               "WHERE run_id = ? AND state IN (?, ?)"));
      TAPSIM_RETURN_IF_ERROR(
          q.BindAll(TaskState::kQueued, run_id, TaskState::kFailed, TaskState::kCancelled).Run());
    }
    {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q,
          db_->Prepare("UPDATE tasks SET cancel_requested = 0 WHERE run_id = ? AND state = ?"));
      TAPSIM_RETURN_IF_ERROR(q.BindAll(run_id, TaskState::kLeased).Run());
    }
    return SetRunState(run_id, started ? RunState::kRunning : RunState::kQueued, now, "");
  });
}

absl::StatusOr<std::vector<TaskRecord>> SqliteStore::ListTasks(int64_t run_id) {
  absl::MutexLock lock(&mu_);
  TAPSIM_RETURN_IF_ERROR(CheckRunExists(run_id));
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(TaskSelect()));
  q.Bind(1, run_id);
  std::vector<TaskRecord> out;
  TAPSIM_RETURN_IF_ERROR(internal::ReadRows(q, internal::TaskColumns{}, out));
  return out;
}

absl::Status SqliteStore::CheckWritable() {
  absl::MutexLock lock(&mu_);
  // Waiting the whole busy timeout here would hold every other call back
  // that long; a lock held by another process shows within a moment.
  sqlite3_busy_timeout(db_->raw(), 200);
  absl::Status st;
  {
    internal::Transaction txn(db_.get());
    st = txn.Begin();
    // The lock was free: after a failed write (full, read-only, I/O), see
    // whether one would succeed now.
    if (st.ok() && !write_error_.ok()) st = ProbeRoom();
  }  // rolled back
  if (st.ok() && !write_error_.ok()) st = ProbeCommit();
  sqlite3_busy_timeout(db_->raw(),
                       static_cast<int>(absl::ToInt64Milliseconds(options_.busy_timeout)));
  if (st.ok()) {
    write_error_ = absl::OkStatus();
  } else if (internal::IsStorageError(st)) {
    write_error_ = st;
  } else if (!write_error_.ok()) {
    st = write_error_;  // the probe's own trouble says less than the write's error
  }
  return st;
}

absl::Status SqliteStore::ProbeRoom() {
  TAPSIM_RETURN_IF_ERROR(db_->Exec("CREATE TABLE health_probe(data BLOB)"));
  return db_->Exec("INSERT INTO health_probe VALUES (zeroblob(65536))");
}

absl::Status SqliteStore::ProbeCommit() {
  int64_t version = 0;
  {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("PRAGMA user_version"));
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (row) version = q.Int(0);
  }
  // The header page rewritten as it is: nothing changes, but the commit
  // reaches the file (the WAL), where a read-only or failing file system
  // (or a full disk) shows. user_version is not used otherwise.
  internal::Transaction txn(db_.get());
  TAPSIM_RETURN_IF_ERROR(txn.Begin());
  TAPSIM_RETURN_IF_ERROR(db_->Exec(absl::StrCat("PRAGMA user_version = ", version)));
  return txn.Commit();
}

absl::Status SqliteStore::WriteError() {
  absl::MutexLock lock(&mu_);
  return write_error_;
}

absl::StatusOr<int> SqliteStore::CountLeased() {
  absl::MutexLock lock(&mu_);
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("SELECT COUNT(*) FROM tasks WHERE state = ?"));
  TAPSIM_ASSIGN_OR_RETURN(bool row, q.Bind(1, TaskState::kLeased).Step());
  return row ? static_cast<int>(q.Int(0)) : 0;
}

absl::StatusOr<QueueStats> SqliteStore::GetQueueStats() {
  absl::MutexLock lock(&mu_);
  QueueStats stats;
  TAPSIM_ASSIGN_OR_RETURN(Stmt by_state,
                          db_->Prepare("SELECT state, COUNT(*) FROM tasks GROUP BY state"));
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, by_state.Step());
    if (!row) break;
    stats.tasks[static_cast<TaskState>(by_state.Int(0))] = by_state.Int(1);
  }
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt workers,
      db_->Prepare("SELECT COUNT(DISTINCT lease_owner) FROM tasks WHERE state = ?"));
  TAPSIM_ASSIGN_OR_RETURN(bool counted, workers.Bind(1, TaskState::kLeased).Step());
  if (counted) stats.workers = workers.Int(0);
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt identities, db_->Prepare("SELECT lease_identity, MAX(COALESCE(last_heartbeat_us, "
                                    "lease_expires_us - lease_ttl_us, 0)) FROM tasks "
                                    "WHERE state = ? GROUP BY lease_identity "
                                    "ORDER BY lease_identity"));
  identities.Bind(1, TaskState::kLeased);
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, identities.Step());
    if (!row) break;
    stats.identities.emplace_back(identities.Text(0), absl::FromUnixMicros(identities.Int(1)));
  }
  TAPSIM_ASSIGN_OR_RETURN(Stmt leased,
                          db_->Prepare("SELECT run_id, task_index FROM tasks WHERE state = ?"));
  leased.Bind(1, TaskState::kLeased);
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, leased.Step());
    if (!row) break;
    stats.leased.emplace_back(leased.Int(0), static_cast<int>(leased.Int(1)));
  }
  return stats;
}

}  // namespace tapsim::store
