// SqliteStore: the lease queue. Every write under a lease first checks the
// fencing token (CheckLease: the attempt, the SHA-256 of the lease's secret,
// the holder's identity) inside the same transaction as the write, so a
// stale holder can never slip a write in between a re-lease and its check.
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/store/record_columns.h"
#include "server/store/sqlite_store.h"
#include "util/constant_time.h"
#include "util/sha256.h"

namespace tapsim::store {
namespace {

using internal::FromMicros;
using internal::Stmt;
using internal::ToMicros;

// The columns of a SqliteStore::TaskRow (its ref comes from the query's key).
struct TaskRowColumns {
  template <typename V, typename T>
  void operator()(V& v, T& t) const {
    v("state", t.state);
    v("attempt", t.attempt);
    v("failures", t.failures);
    v("cancel_requested", t.cancel_requested);
    v("lease_ttl_us", t.lease_ttl_us);
    v("COALESCE(lease_expires_us, 0)", t.lease_expires_us);
    v("taps_done", t.taps_done);
    v("taps_total", t.taps_total);
    v("lease_owner", t.lease_owner);
    v("lease_losses", t.lease_losses);
    v("lease_secret_hash", t.lease_secret_hash);
    v("lease_identity", t.lease_identity);
  }
};

}  // namespace

absl::StatusOr<std::optional<SqliteStore::TaskRow>> SqliteStore::LoadTask(const TaskRef& ref) {
  static const std::string* const kSql =
      new std::string(absl::StrCat("SELECT ", internal::ColumnList<TaskRow>(TaskRowColumns{}),
                                   " FROM tasks WHERE run_id = ? AND task_index = ?"));
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(*kSql));
  TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(ref.run_id, ref.task_index).Step());
  if (!row) return std::nullopt;
  TaskRow t;
  t.ref = ref;
  TAPSIM_RETURN_IF_ERROR(internal::ReadColumns(q, 0, TaskRowColumns{}, t));
  return t;
}

absl::StatusOr<SqliteStore::TaskRow> SqliteStore::CheckLease(const LeaseToken& token) {
  TAPSIM_ASSIGN_OR_RETURN(std::optional<TaskRow> t,
                          LoadTask(TaskRef{token.run_id, token.task_index}));
  if (!t) {
    return absl::NotFoundError(
        absl::StrCat("run ", token.run_id, " has no task ", token.task_index));
  }
  if (t->state != TaskState::kLeased || t->attempt != token.attempt) {
    return absl::AbortedError(
        absl::StrCat("stale lease: run ", token.run_id, " task ", token.task_index, " attempt ",
                     token.attempt, " no longer holds it (the task is ", TaskStateName(t->state),
                     " at attempt ", t->attempt, "); drop the task"));
  }
  // Granted before migration 7, by a server that made no secrets: nothing
  // can prove it is held, so it only expires.
  if (t->lease_secret_hash.empty()) {
    return absl::AbortedError(
        absl::StrCat("stale lease: run ", token.run_id, " task ", token.task_index, " attempt ",
                     token.attempt, " was granted before lease secrets; drop the task"));
  }
  // The live lease, named by another identity than the one that took it:
  // refused whatever secret it carries.
  if (token.identity != t->lease_identity) {
    return absl::PermissionDeniedError(
        absl::StrCat("run ", token.run_id, " task ", token.task_index,
                     " is leased to another identity than '", token.identity, "'"));
  }
  // The secret's hash is compared in constant time; neither the secret nor
  // its hash ever appears in a message.
  if (!ConstantTimeEquals(Sha256Hex(token.secret), t->lease_secret_hash)) {
    return absl::AbortedError(
        absl::StrCat("stale lease: run ", token.run_id, " task ", token.task_index, " attempt ",
                     token.attempt, " is not held with this lease secret; drop the task"));
  }
  return *t;
}

absl::Status SqliteStore::SetTaskState(const TaskRow& task, TaskState state, int failures,
                                       int lease_losses, absl::string_view error) {
  {
    // SUCCEEDED: all taps done; QUEUED: work after the checkpoint is lost.
    // The error of an earlier attempt stays (it is the task's last error)
    // until another replaces it or the task succeeds. ?7 and ?8 are the
    // states SUCCEEDED and QUEUED.
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt q, db_->Prepare("UPDATE tasks SET state = ?1, failures = ?2, "
                             "error = CASE WHEN ?1 = ?7 THEN '' WHEN ?3 = '' THEN error "
                             "ELSE ?3 END, "
                             "lease_owner = '', lease_secret_hash = '', lease_identity = '', "
                             "lease_expires_us = NULL, cancel_requested = 0, "
                             "taps_done = CASE ?1 WHEN ?7 THEN taps_total "
                             "WHEN ?8 THEN checkpoint_taps_done ELSE taps_done END, "
                             "lease_losses = ?6 "
                             "WHERE run_id = ?4 AND task_index = ?5"));
    TAPSIM_RETURN_IF_ERROR(q.BindAll(state, failures, error, task.ref.run_id, task.ref.task_index,
                                     lease_losses, TaskState::kSucceeded, TaskState::kQueued)
                               .Run());
  }
  std::string payload = absl::StrCat("state=", TaskStateName(state), " attempt=", task.attempt);
  if (!error.empty()) absl::StrAppend(&payload, " error=", error);
  return AddEvent(task.ref.run_id, task.ref.task_index, EventKind::kTaskState, payload);
}

absl::Status SqliteStore::EndAttempt(const TaskRow& task, AttemptEnd how, absl::string_view error,
                                     absl::Time now) {
  if (task.cancel_requested) {
    // Its run was cancelled or failed while it ran: whatever the worker says.
    return SetTaskState(task, TaskState::kCancelled, task.failures, task.lease_losses, "");
  }
  switch (how) {
    case AttemptEnd::kSucceeded: {
      TAPSIM_RETURN_IF_ERROR(
          SetTaskState(task, TaskState::kSucceeded, task.failures, task.lease_losses, ""));
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q, db_->Prepare("SELECT COUNT(*) FROM tasks WHERE run_id = ? AND state <> ?"));
      TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(task.ref.run_id, TaskState::kSucceeded).Step());
      if (row && q.Int(0) == 0) {
        return SetRunState(task.ref.run_id, RunState::kSucceeded, now, "");
      }
      return absl::OkStatus();
    }
    case AttemptEnd::kReleased:
      return SetTaskState(task, TaskState::kQueued, task.failures, task.lease_losses, "");
    case AttemptEnd::kExpired: {
      const int losses = task.lease_losses + 1;
      if (losses < options_.max_lease_losses) {
        return SetTaskState(task, TaskState::kQueued, task.failures, losses, error);
      }
      TAPSIM_RETURN_IF_ERROR(SetTaskState(task, TaskState::kFailed, task.failures, losses, error));
      return StopRun(task.ref.run_id, RunState::kFailed, now,
                     absl::StrCat("task ", task.ref.task_index, " lost its lease ", losses,
                                  " times in a row without progress (--max-lease-losses); last: ",
                                  error));
    }
    case AttemptEnd::kFailed:
    case AttemptEnd::kFailedForGood:
      break;
  }
  const int failures = task.failures + 1;
  if (how != AttemptEnd::kFailedForGood && failures < options_.max_attempts) {
    return SetTaskState(task, TaskState::kQueued, failures, task.lease_losses, error);
  }
  TAPSIM_RETURN_IF_ERROR(
      SetTaskState(task, TaskState::kFailed, failures, task.lease_losses, error));
  if (how == AttemptEnd::kFailedForGood) {
    return StopRun(task.ref.run_id, RunState::kFailed, now,
                   absl::StrCat("task ", task.ref.task_index, " failed: ", error));
  }
  return StopRun(task.ref.run_id, RunState::kFailed, now,
                 absl::StrCat("task ", task.ref.task_index, " failed ", failures,
                              " times (--max-attempts); last error: ", error));
}

namespace {

// Upserts of a point's summary and packing that change a row only when a
// value differs, so that a resent summary (PointFinished, then CompleteTask;
// a resumed task's replay) is neither a duplicate nor a new event.
const std::string& SummaryUpsert() {
  static const std::string* const kSql = [] {
    std::vector<std::string> columns = {"task_index"};
    for (std::string& c : internal::ColumnNamesOf<sim::PointSummary>(internal::SummaryColumns{})) {
      columns.push_back(std::move(c));
    }
    std::string cols = "run_id, point", values = "?, ?", set, changed;
    for (const std::string& c : columns) {
      absl::StrAppend(&cols, ", ", c);
      absl::StrAppend(&values, ", ?");
      absl::StrAppend(&set, set.empty() ? "" : ", ", c, " = excluded.", c);
      absl::StrAppend(&changed, changed.empty() ? "" : " OR ", "summaries.", c,
                      " IS NOT excluded.", c);
    }
    return new std::string(absl::StrCat("INSERT INTO summaries(", cols, ") VALUES (", values,
                                        ") ON CONFLICT (run_id, point) DO UPDATE SET ", set,
                                        " WHERE ", changed));
  }();
  return *kSql;
}

const std::string& SampleInsert() {
  static const std::string* const kSql = new std::string(
      absl::StrCat("INSERT INTO samples(run_id, task_index, ",
                   internal::ColumnList<sim::Sample>(internal::SampleColumns{}), ") VALUES (?, ?, ",
                   internal::ColumnParameters<sim::Sample>(internal::SampleColumns{}),
                   ") ON CONFLICT (run_id, point, tap) DO NOTHING"));
  return *kSql;
}

constexpr char kPackingUpsert[] =
    "INSERT INTO packings(run_id, point, task_index, format, data) VALUES (?, ?, ?, ?, ?) "
    "ON CONFLICT (run_id, point) DO UPDATE SET task_index = excluded.task_index, "
    "format = excluded.format, data = excluded.data WHERE packings.task_index IS NOT "
    "excluded.task_index OR packings.format IS NOT excluded.format OR packings.data IS NOT "
    "excluded.data";

}  // namespace

absl::Status SqliteStore::WriteSummary(const TaskRow& task, const sim::PointSummary& s) {
  bool changed = false;
  {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(SummaryUpsert()));
    q.BindAll(task.ref.run_id, s.point, task.ref.task_index);
    internal::BindColumns(q, 4, internal::SummaryColumns{}, s);
    TAPSIM_RETURN_IF_ERROR(q.Run());
    changed = db_->Changes() > 0;
  }
  if (!s.final_packing.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(kPackingUpsert));
    TAPSIM_RETURN_IF_ERROR(q.BindAll(task.ref.run_id, s.point, task.ref.task_index,
                                     kPackingFormatXyz, s.final_packing)
                               .Run());
    changed = changed || db_->Changes() > 0;
  }
  if (!changed) return absl::OkStatus();
  return AddEvent(task.ref.run_id, task.ref.task_index, EventKind::kSummary, "", s.point);
}

// --- The RunStore queue methods ------------------------------------------------------

absl::StatusOr<std::optional<Lease>> SqliteStore::LeaseTask(const LeaseRequest& request,
                                                            absl::Duration ttl, absl::Time now) {
  if (request.worker.empty()) return absl::InvalidArgumentError("worker: must not be empty");
  if (request.secret.empty()) return absl::InvalidArgumentError("secret: must not be empty");
  if (ttl <= absl::ZeroDuration()) return absl::InvalidArgumentError("ttl: must be positive");
  absl::MutexLock lock(&mu_);
  std::optional<Lease> lease;
  const absl::Status st = InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    if (request.max_leases > 0) {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q,
          db_->Prepare("SELECT COUNT(*) FROM tasks WHERE lease_identity = ? AND state = ?"));
      TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(request.identity, TaskState::kLeased).Step());
      if (row && q.Int(0) >= request.max_leases) {
        return absl::ResourceExhaustedError(absl::StrCat(
            "'", request.identity, "' holds ", q.Int(0), " leased tasks, the most one identity may",
            " hold at once (", request.max_leases, "); complete, fail or release one first"));
      }
    }
    RunState run_state;
    Lease l;
    {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q, db_->Prepare("SELECT t.run_id, t.task_index, t.attempt, t.taps_total, "
                               "t.checkpoint_taps_done, r.spec, r.state FROM tasks t "
                               "JOIN runs r ON r.id = t.run_id WHERE t.state = ? "
                               "ORDER BY t.run_id, t.task_index LIMIT 1"));
      TAPSIM_ASSIGN_OR_RETURN(bool row, q.Bind(1, TaskState::kQueued).Step());
      if (!row) return absl::OkStatus();
      l.token = LeaseToken{q.Int(0), static_cast<int>(q.Int(1)), q.Int(2) + 1, request.secret,
                           request.identity};
      l.taps_total = q.Int(3);
      l.checkpoint_taps_done = q.Int(4);
      l.spec = q.Text(5);
      run_state = static_cast<RunState>(q.Int(6));
    }
    l.worker = request.worker;
    l.expires = now + ttl;
    {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q, db_->Prepare("UPDATE tasks SET state = ?, attempt = ?, lease_owner = ?, "
                               "lease_ttl_us = ?, lease_expires_us = ?, last_heartbeat_us = ?, "
                               "cancel_requested = 0, taps_done = checkpoint_taps_done, "
                               "lease_secret_hash = ?, lease_identity = ? "
                               "WHERE run_id = ? AND task_index = ?"));
      TAPSIM_RETURN_IF_ERROR(q.BindAll(TaskState::kLeased, l.token.attempt, l.worker,
                                       absl::ToInt64Microseconds(ttl), ToMicros(l.expires),
                                       ToMicros(now), Sha256Hex(request.secret), request.identity,
                                       l.token.run_id, l.token.task_index)
                                 .Run());
    }
    {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q, db_->Prepare("SELECT blob FROM checkpoints WHERE run_id = ? AND task_index = ?"));
      TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(l.token.run_id, l.token.task_index).Step());
      if (row) l.checkpoint = q.Text(0);
    }
    TAPSIM_RETURN_IF_ERROR(
        AddEvent(l.token.run_id, l.token.task_index, EventKind::kTaskState,
                 absl::StrCat("state=LEASED attempt=", l.token.attempt, " worker=", l.worker)));
    if (run_state == RunState::kQueued) {
      TAPSIM_RETURN_IF_ERROR(SetRunState(l.token.run_id, RunState::kRunning, now, ""));
    }
    lease = std::move(l);
    return absl::OkStatus();
  });
  if (!st.ok()) return st;
  return lease;
}

absl::Status SqliteStore::VerifyLease(const LeaseToken& token) {
  absl::MutexLock lock(&mu_);
  return CheckLease(token).status();
}

absl::StatusOr<HeartbeatResult> SqliteStore::Heartbeat(const LeaseToken& token, absl::Time now,
                                                       std::optional<int64_t> taps_done) {
  absl::MutexLock lock(&mu_);
  HeartbeatResult result;
  const absl::Status st = InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(TaskRow t, CheckLease(token));
    if (taps_done && (*taps_done < 0 || *taps_done > t.taps_total)) {
      return absl::InvalidArgumentError(
          absl::StrCat("taps_done: must be in [0, ", t.taps_total, "], got ", *taps_done));
    }
    result.expires = now + absl::Microseconds(t.lease_ttl_us);
    result.cancel_requested = t.cancel_requested;
    {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q, db_->Prepare("UPDATE tasks SET lease_expires_us = ?, last_heartbeat_us = ?, "
                               "taps_done = COALESCE(?, taps_done) "
                               "WHERE run_id = ? AND task_index = ?"));
      TAPSIM_RETURN_IF_ERROR(q.BindAll(ToMicros(result.expires), ToMicros(now), taps_done,
                                       t.ref.run_id, t.ref.task_index)
                                 .Run());
    }
    if (taps_done && *taps_done != t.taps_done) {
      return AddEvent(t.ref.run_id, t.ref.task_index, EventKind::kProgress,
                      absl::StrCat("taps_done=", *taps_done));
    }
    return absl::OkStatus();
  });
  if (!st.ok()) return st;
  return result;
}

absl::StatusOr<AppendResult> SqliteStore::AppendSamples(const LeaseToken& token,
                                                        absl::Span<const sim::Sample> samples) {
  absl::MutexLock lock(&mu_);
  AppendResult result;
  const absl::Status st = InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(TaskRow t, CheckLease(token));
    {
      TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(SampleInsert()));
      for (const sim::Sample& s : samples) {
        q.BindAll(t.ref.run_id, t.ref.task_index);
        internal::BindColumns(q, 3, internal::SampleColumns{}, s);
        TAPSIM_RETURN_IF_ERROR(q.Run());
        if (db_->Changes() > 0) {
          ++result.inserted;
        } else {
          ++result.duplicates;
        }
      }
    }
    // A batch that stores nothing new (empty, or resent) changes nothing a
    // watcher could see: no event.
    if (result.inserted == 0) return absl::OkStatus();
    return AddEvent(t.ref.run_id, t.ref.task_index, EventKind::kSamples,
                    absl::StrCat("inserted=", result.inserted, " duplicates=", result.duplicates));
  });
  if (!st.ok()) return st;
  return result;
}

absl::Status SqliteStore::PutSummary(const LeaseToken& token, const sim::PointSummary& summary) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(TaskRow t, CheckLease(token));
    return WriteSummary(t, summary);
  });
}

absl::Status SqliteStore::SaveCheckpoint(const LeaseToken& token, absl::string_view blob,
                                         int64_t taps_done) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(TaskRow t, CheckLease(token));
    if (taps_done < 0 || taps_done > t.taps_total) {
      return absl::InvalidArgumentError(
          absl::StrCat("taps_done: must be in [0, ", t.taps_total, "], got ", taps_done));
    }
    {
      TAPSIM_ASSIGN_OR_RETURN(Stmt q,
                              db_->Prepare("INSERT OR REPLACE INTO checkpoints(run_id, task_index, "
                                           "taps_done, blob) VALUES (?, ?, ?, ?)"));
      q.BindAll(t.ref.run_id, t.ref.task_index, taps_done).BindBlob(4, blob);
      TAPSIM_RETURN_IF_ERROR(q.Run());
    }
    {
      TAPSIM_ASSIGN_OR_RETURN(Stmt q,
                              db_->Prepare("UPDATE tasks SET checkpoint_taps_done = ?1, "
                                           "taps_done = MAX(taps_done, ?1), lease_losses = "
                                           "CASE WHEN ?1 > checkpoint_taps_done THEN 0 "
                                           "ELSE lease_losses END WHERE run_id = ?2 AND "
                                           "task_index = ?3"));
      TAPSIM_RETURN_IF_ERROR(q.BindAll(taps_done, t.ref.run_id, t.ref.task_index).Run());
    }
    return AddEvent(t.ref.run_id, t.ref.task_index, EventKind::kCheckpoint,
                    absl::StrCat("taps_done=", taps_done, " bytes=", blob.size()));
  });
}

absl::Status SqliteStore::CompleteTask(const LeaseToken& token,
                                       absl::Span<const sim::PointSummary> summaries,
                                       absl::Time now) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(TaskRow t, CheckLease(token));
    for (const sim::PointSummary& s : summaries) TAPSIM_RETURN_IF_ERROR(WriteSummary(t, s));
    return EndAttempt(t, AttemptEnd::kSucceeded, "", now);
  });
}

absl::Status SqliteStore::FailTask(const LeaseToken& token, absl::string_view error,
                                   FailKind kind, absl::Time now) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(TaskRow t, CheckLease(token));
    return EndAttempt(t,
                      kind == FailKind::kPermanent ? AttemptEnd::kFailedForGood
                                                   : AttemptEnd::kFailed,
                      error.empty() ? "unknown error" : error, now);
  });
}

absl::Status SqliteStore::ReleaseTask(const LeaseToken& token, absl::Time now) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(TaskRow t, CheckLease(token));
    return EndAttempt(t, AttemptEnd::kReleased, "", now);
  });
}

absl::StatusOr<std::vector<TaskRef>> SqliteStore::ExpireLeases(absl::Time now) {
  absl::MutexLock lock(&mu_);
  std::vector<TaskRef> expired;
  const absl::Status st = InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    expired.clear();
    {
      TAPSIM_ASSIGN_OR_RETURN(
          Stmt q, db_->Prepare("SELECT run_id, task_index FROM tasks WHERE state = ? AND "
                               "lease_expires_us <= ? ORDER BY run_id, task_index"));
      q.BindAll(TaskState::kLeased, ToMicros(now));
      while (true) {
        TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
        if (!row) break;
        expired.push_back(TaskRef{q.Int(0), static_cast<int>(q.Int(1))});
      }
    }
    for (const TaskRef& ref : expired) {
      // Reloaded one by one: failing an earlier task may have flagged this
      // one (same run) for cancellation.
      TAPSIM_ASSIGN_OR_RETURN(std::optional<TaskRow> t, LoadTask(ref));
      if (!t) continue;
      TAPSIM_RETURN_IF_ERROR(EndAttempt(
          *t, AttemptEnd::kExpired,
          absl::StrCat("lease of worker ", t->lease_owner, " expired at ",
                       absl::FormatTime(FromMicros(t->lease_expires_us), absl::UTCTimeZone())),
          now));
    }
    return absl::OkStatus();
  });
  if (!st.ok()) return st;
  return expired;
}

}  // namespace tapsim::store
