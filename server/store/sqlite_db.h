// A thin RAII layer over the sqlite3 C API: a connection with a cache of
// prepared statements, a statement handle that binds and reads typed values,
// and a BEGIN IMMEDIATE transaction that rolls back unless committed.
// Not thread-safe: SqliteStore serialises all use under its mutex.
#ifndef TAPSIM_SERVER_STORE_SQLITE_DB_H_
#define TAPSIM_SERVER_STORE_SQLITE_DB_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

struct sqlite3;
struct sqlite3_stmt;

namespace tapsim::store::internal {

// Times are stored as integer microseconds since the Unix epoch.
inline int64_t ToMicros(absl::Time t) { return absl::ToUnixMicros(t); }
inline absl::Time FromMicros(int64_t us) { return absl::FromUnixMicros(us); }

// Maps a SQLite result code to a status: BUSY/LOCKED -> UNAVAILABLE (a retry
// can help), FULL -> RESOURCE_EXHAUSTED, READONLY/PERM/CANTOPEN ->
// FAILED_PRECONDITION, CONSTRAINT -> ALREADY_EXISTS, others -> INTERNAL.
// The message names the database file (when it has one) and, for errors of
// the file itself (locked, full, read-only, I/O), what can be done.
absl::Status SqliteError(int rc, absl::string_view what, sqlite3* db);
// Whether `status` came from SqliteError for a reason of the database file
// rather than of one statement: locked, full, read-only, I/O error, corrupt,
// out of memory. Such an error makes the server NOT_SERVING until a write
// succeeds again.
bool IsStorageError(const absl::Status& status);

// A prepared statement borrowed from the Db's cache. On destruction it is
// reset and its bindings cleared, ready for the next borrower. Bind indices
// are 1-based, column indices 0-based. A failed Bind is reported by Step.
class Stmt {
 public:
  Stmt(sqlite3_stmt* stmt, sqlite3* db, bool* in_use) : stmt_(stmt), db_(db), in_use_(in_use) {}
  Stmt(Stmt&& other) noexcept;
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt();

  Stmt& Bind(int i, int64_t v);
  Stmt& Bind(int i, int v) { return Bind(i, static_cast<int64_t>(v)); }
  Stmt& Bind(int i, bool v) { return Bind(i, static_cast<int64_t>(v)); }
  Stmt& Bind(int i, double v);  // NaN is stored as NULL (SQLite's own rule)
  Stmt& Bind(int i, absl::string_view v);
  Stmt& Bind(int i, const std::string& v) { return Bind(i, absl::string_view(v)); }
  Stmt& Bind(int i, const char* v) { return Bind(i, absl::string_view(v)); }
  Stmt& BindBlob(int i, absl::string_view v);
  Stmt& BindNull(int i);
  // An enum as its integer value: the states and kinds of records.h, so that
  // no statement spells a state as a bare number.
  template <typename E>
    requires std::is_enum_v<E>
  Stmt& Bind(int i, E v) {
    return Bind(i, static_cast<int64_t>(v));
  }
  template <typename T>
  Stmt& Bind(int i, const std::optional<T>& v) {
    return v.has_value() ? Bind(i, *v) : BindNull(i);
  }
  // Binds the arguments to parameters 1, 2, ...
  template <typename... Args>
  Stmt& BindAll(const Args&... args) {
    int i = 0;
    (Bind(++i, args), ...);
    return *this;
  }

  // true: a row is ready to read; false: done.
  absl::StatusOr<bool> Step();
  // Steps to the end, for statements that return no rows, then resets the
  // statement so that it can be bound and run again.
  absl::Status Run();

  bool IsNull(int col) const;
  int64_t Int(int col) const;
  double Double(int col) const;  // NULL reads as NaN
  std::string Text(int col) const;
  std::optional<int64_t> OptInt(int col) const;

 private:
  sqlite3_stmt* stmt_;
  sqlite3* db_;
  bool* in_use_;     // the cache entry's flag, cleared on destruction
  int bind_rc_ = 0;  // first failed bind, reported by Step
};

class Db {
 public:
  // Opens (creating if absent) the database at `path`; ":memory:" is a
  // private in-memory database.
  static absl::StatusOr<std::unique_ptr<Db>> Open(const std::string& path);
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  ~Db();

  // Runs one or more statements that return nothing (DDL, pragmas).
  absl::Status Exec(absl::string_view sql);
  // A cached prepared statement for `sql`. INTERNAL if a Stmt for the same
  // text is still alive (a nested use would reset it under its user).
  absl::StatusOr<Stmt> Prepare(absl::string_view sql);
  int64_t Changes() const;
  int64_t LastInsertRowId() const;
  sqlite3* raw() const { return db_; }

 private:
  explicit Db(sqlite3* db) : db_(db) {}
  sqlite3* db_;
  struct Cached {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  // Entries are boxed so that the in_use flag a Stmt points to stays put.
  absl::flat_hash_map<std::string, std::unique_ptr<Cached>> cache_;
};

// BEGIN IMMEDIATE on construction (Begin), ROLLBACK on destruction unless
// Commit succeeded: an early `return status;` undoes everything.
class Transaction {
 public:
  explicit Transaction(Db* db) : db_(db) {}
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  absl::Status Begin();
  absl::Status Commit();

 private:
  Db* db_;
  bool open_ = false;
};

}  // namespace tapsim::store::internal

#endif  // TAPSIM_SERVER_STORE_SQLITE_DB_H_
