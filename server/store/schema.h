// The database schema as numbered migrations. A database records in
// `schema_migrations` every version applied to it; ApplyMigrations brings it
// up to the newest one in order, each migration in its own transaction.
//
// To change the schema, append a migration (version = last + 1) to
// kMigrations in schema.cc; never edit one that has shipped.
#ifndef TAPSIM_SERVER_STORE_SCHEMA_H_
#define TAPSIM_SERVER_STORE_SCHEMA_H_

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "server/store/sqlite_db.h"

namespace tapsim::store::internal {

struct Migration {
  int version;              // 1, 2, 3, ... with no gaps
  const char* description;  // recorded beside the version
  const char* sql;          // one or more statements
};

// The migrations this build knows, oldest first.
absl::Span<const Migration> Migrations();

// Applies those of `migrations` newer than the database's version and returns
// the resulting version. FAILED_PRECONDITION, touching nothing, if the
// database has a version newer than the newest of `migrations` (it was
// written by a newer tapsim), or if the list is not numbered 1, 2, 3, ...
absl::StatusOr<int> ApplyMigrations(Db* db, absl::Span<const Migration> migrations);

}  // namespace tapsim::store::internal

#endif  // TAPSIM_SERVER_STORE_SCHEMA_H_
