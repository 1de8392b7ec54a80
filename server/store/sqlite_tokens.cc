// SqliteStore's TokenStore: the `tokens` table (schema migration 6).
#include "absl/strings/str_cat.h"
#include "server/store/sqlite_store.h"
#include "util/status_macros.h"

namespace tapsim::store {
namespace {

using internal::Stmt;

constexpr char kTokenColumns[] = "id, user, role, secret_hash, created_us, revoked_us";

TokenRecord ReadToken(Stmt& q) {
  TokenRecord t;
  t.id = q.Int(0);
  t.user = q.Text(1);
  t.role = static_cast<int>(q.Int(2));
  t.secret_hash = q.Text(3);
  t.created = absl::FromUnixMicros(q.Int(4));
  if (!q.IsNull(5)) t.revoked = absl::FromUnixMicros(q.Int(5));
  return t;
}

}  // namespace

absl::StatusOr<int64_t> SqliteStore::CreateToken(absl::string_view user, int role,
                                                 absl::string_view secret_hash, absl::Time now) {
  absl::MutexLock lock(&mu_);
  int64_t id = 0;
  const absl::Status st = InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt ins, db_->Prepare("INSERT INTO tokens(user, role, secret_hash, created_us) "
                               "VALUES (?, ?, ?, ?)"));
    TAPSIM_RETURN_IF_ERROR(
        ins.BindAll(user, static_cast<int64_t>(role), secret_hash, absl::ToUnixMicros(now)).Run());
    id = db_->LastInsertRowId();
    return absl::OkStatus();
  });
  if (!st.ok()) return st;
  return id;
}

absl::StatusOr<std::vector<TokenRecord>> SqliteStore::ListTokens() {
  absl::MutexLock lock(&mu_);
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt q, db_->Prepare(absl::StrCat("SELECT ", kTokenColumns, " FROM tokens ORDER BY id")));
  std::vector<TokenRecord> out;
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (!row) break;
    out.push_back(ReadToken(q));
  }
  return out;
}

absl::StatusOr<TokenRecord> SqliteStore::GetToken(int64_t id) {
  absl::MutexLock lock(&mu_);
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt q, db_->Prepare(absl::StrCat("SELECT ", kTokenColumns, " FROM tokens WHERE id = ?")));
  TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(id).Step());
  if (!row) return absl::NotFoundError(absl::StrCat("no token ", id));
  return ReadToken(q);
}

absl::Status SqliteStore::RevokeToken(int64_t id, absl::Time now) {
  absl::MutexLock lock(&mu_);
  return InTransaction([&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) -> absl::Status {
    TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("SELECT 1 FROM tokens WHERE id = ?"));
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(id).Step());
    if (!row) return absl::NotFoundError(absl::StrCat("no token ", id));
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt up, db_->Prepare("UPDATE tokens SET revoked_us = ? WHERE id = ? AND revoked_us IS NULL"));
    return up.BindAll(absl::ToUnixMicros(now), id).Run();
  });
}

}  // namespace tapsim::store
