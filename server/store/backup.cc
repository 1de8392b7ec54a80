#include "server/store/backup.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "server/store/sqlite_db.h"

namespace tapsim::store {
namespace {

// A connection closed on every path out.
struct Connection {
  sqlite3* db = nullptr;
  ~Connection() { sqlite3_close_v2(db); }
};

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

absl::Status Open(const std::string& path, int flags, Connection& c) {
  const int rc = sqlite3_open_v2(path.c_str(), &c.db, flags, nullptr);
  if (rc != SQLITE_OK) return internal::SqliteError(rc, absl::StrCat("open ", path), c.db);
  sqlite3_extended_result_codes(c.db, 1);
  sqlite3_busy_timeout(c.db, 10000);  // the server's writes are short
  return absl::OkStatus();
}

absl::Status Exec(Connection& c, const char* sql) {
  const int rc = sqlite3_exec(c.db, sql, nullptr, nullptr, nullptr);
  return rc == SQLITE_OK ? absl::OkStatus() : internal::SqliteError(rc, sql, c.db);
}

// Copies every page of `src` to `dst` in one step (one read transaction).
absl::Status CopyPages(Connection& src, Connection& dst) {
  sqlite3_backup* backup = sqlite3_backup_init(dst.db, "main", src.db, "main");
  if (backup == nullptr) {
    return internal::SqliteError(sqlite3_errcode(dst.db), "backup init", dst.db);
  }
  int rc = SQLITE_OK;
  for (int tries = 0; tries < 100; ++tries) {
    rc = sqlite3_backup_step(backup, -1);
    if (rc != SQLITE_BUSY && rc != SQLITE_LOCKED) break;
    sqlite3_sleep(100);
  }
  const int finish = sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) return internal::SqliteError(rc, "backup step", dst.db);
  if (finish != SQLITE_OK) return internal::SqliteError(finish, "backup finish", dst.db);
  return absl::OkStatus();
}

absl::Status QuickCheck(Connection& c, const std::string& path) {
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v2(c.db, "PRAGMA quick_check", -1, &stmt, nullptr);
  if (rc != SQLITE_OK) return internal::SqliteError(rc, "quick_check", c.db);
  rc = sqlite3_step(stmt);
  std::string result;
  if (rc == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(stmt, 0);
    result = text == nullptr ? "" : reinterpret_cast<const char*>(text);
  }
  sqlite3_finalize(stmt);
  if (result != "ok") {
    return absl::DataLossError(absl::StrCat("the backup ", path, " fails PRAGMA quick_check: ",
                                            result.substr(0, 200)));
  }
  return absl::OkStatus();
}

absl::Status Sync(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY);
  if (fd < 0 || fsync(fd) != 0) {
    if (fd >= 0) close(fd);
    return absl::InternalError(absl::StrCat("cannot sync ", path));
  }
  close(fd);
  return absl::OkStatus();
}

absl::Status Backup(const std::string& from, const std::string& partial) {
  Connection src, dst;
  if (absl::Status s = Open(from, SQLITE_OPEN_READONLY, src); !s.ok()) return s;
  if (absl::Status s = Open(partial, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, dst); !s.ok()) {
    return s;
  }
  if (absl::Status s = CopyPages(src, dst); !s.ok()) return s;
  // One self-contained file: no -wal beside it to lose on a copy.
  if (absl::Status s = Exec(dst, "PRAGMA journal_mode = DELETE"); !s.ok()) return s;
  return QuickCheck(dst, partial);
}

}  // namespace

absl::Status BackupDatabase(const std::string& from, const std::string& to) {
  if (!Exists(from)) return absl::NotFoundError(absl::StrCat("no database at ", from));
  if (Exists(to)) {
    return absl::AlreadyExistsError(
        absl::StrCat(to, " exists: a backup never overwrites a file (remove it, or pick "
                         "another name)"));
  }
  const std::string partial = to + ".partial";
  std::remove(partial.c_str());  // a leftover of an interrupted backup
  absl::Status status = Backup(from, partial);
  if (status.ok()) status = Sync(partial);
  if (status.ok() && std::rename(partial.c_str(), to.c_str()) != 0) {
    status = absl::InternalError(absl::StrCat("cannot rename ", partial, " to ", to));
  }
  if (!status.ok()) std::remove(partial.c_str());
  return status;
}

}  // namespace tapsim::store
