// SqliteStore: how many runs an owner has not finished, and the per-owner
// limit on them (CreateOptions::max_active_per_owner) that CreateRun checks
// in its own transaction, so that concurrent submits cannot both slip past
// the last free place.
#include <cstdint>
#include <string>

#include "absl/strings/str_cat.h"
#include "server/store/sqlite_store.h"

namespace tapsim::store {

using internal::Stmt;

absl::StatusOr<int64_t> SqliteStore::CountActiveRunsLocked(absl::string_view owner) {
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt q, db_->Prepare("SELECT COUNT(*) FROM runs WHERE owner = ? AND state IN (?, ?)"));
  TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(owner, RunState::kQueued, RunState::kRunning).Step());
  return row ? q.Int(0) : 0;
}

absl::StatusOr<int64_t> SqliteStore::CountActiveRuns(absl::string_view owner) {
  absl::MutexLock lock(&mu_);
  return CountActiveRunsLocked(owner);
}

absl::Status SqliteStore::CheckActiveQuota(const NewRun& run, const CreateOptions& opt) {
  if (opt.max_active_per_owner <= 0) return absl::OkStatus();
  TAPSIM_ASSIGN_OR_RETURN(int64_t active, CountActiveRunsLocked(run.owner));
  if (active < opt.max_active_per_owner) return absl::OkStatus();
  return absl::ResourceExhaustedError(absl::StrCat(
      run.owner, " already has ", active,
      " runs queued or running, the most one user may have (--max-queued-runs ",
      opt.max_active_per_owner, "); submit again when some have finished, or cancel some"));
}

}  // namespace tapsim::store
