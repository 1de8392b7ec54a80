// BackupDatabase: a consistent copy of a live WAL database, while another
// connection holds committed pages in the WAL and a write open.
#include "server/store/backup.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdio>
#include <string>

#include "server/store/testing/store_test_util.h"

namespace tapsim::store {
namespace {

using ::tapsim::store::testing::TempDbPath;

std::string One(sqlite3* db, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr), SQLITE_OK) << sql;
  std::string out;
  if (sqlite3_step(stmt) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(stmt, 0);
    out = t == nullptr ? "" : reinterpret_cast<const char*>(t);
  }
  sqlite3_finalize(stmt);
  return out;
}

std::string OneFrom(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  std::string out = One(db, sql);
  sqlite3_close_v2(db);
  return out;
}

void Exec(sqlite3* db, const char* sql) {
  ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql;
}

TEST(BackupDatabaseTest, CopiesWhatIsCommittedWhileAWriterIsOpen) {
  TempDbPath live;
  sqlite3* writer = nullptr;
  ASSERT_EQ(sqlite3_open(live.path().c_str(), &writer), SQLITE_OK);
  Exec(writer, "PRAGMA journal_mode = WAL; PRAGMA wal_autocheckpoint = 0;");
  Exec(writer, "CREATE TABLE t (k INTEGER PRIMARY KEY, v BLOB)");
  Exec(writer, "INSERT INTO t(v) SELECT randomblob(1000) FROM "
               "(WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 500) "
               "SELECT x FROM c)");  // committed, still only in the -wal file
  const std::string sum = One(writer, "SELECT SUM(length(v)) || ':' || hex(MAX(v)) FROM t");
  Exec(writer, "BEGIN IMMEDIATE; INSERT INTO t(v) VALUES (x'00');");  // not committed

  const std::string copy = live.path() + ".bak";
  ASSERT_TRUE(BackupDatabase(live.path(), copy).ok());
  Exec(writer, "COMMIT");
  sqlite3_close_v2(writer);

  EXPECT_EQ(OneFrom(copy, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(OneFrom(copy, "SELECT COUNT(*) FROM t"), "500");  // not the open write
  EXPECT_EQ(OneFrom(live.path(), "SELECT COUNT(*) FROM t"), "501");
  EXPECT_EQ(OneFrom(copy, "PRAGMA journal_mode"), "delete");  // one self-contained file
  FILE* wal = std::fopen((copy + "-wal").c_str(), "r");
  EXPECT_EQ(wal, nullptr);
  if (wal != nullptr) std::fclose(wal);
  FILE* partial = std::fopen((copy + ".partial").c_str(), "r");
  EXPECT_EQ(partial, nullptr);
  if (partial != nullptr) std::fclose(partial);
  EXPECT_EQ(OneFrom(copy, "SELECT SUM(length(v)) || ':' || hex(MAX(v)) FROM t"), sum);
  std::remove(copy.c_str());
}

TEST(BackupDatabaseTest, NeverOverwritesAndSaysWhatIsMissing) {
  TempDbPath live;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(live.path().c_str(), &db), SQLITE_OK);
  Exec(db, "CREATE TABLE t (k INTEGER)");
  sqlite3_close_v2(db);
  EXPECT_EQ(BackupDatabase(live.path(), live.path()).code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(BackupDatabase(live.path() + ".none", live.path() + ".bak").code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(OneFrom(live.path(), "SELECT COUNT(*) FROM sqlite_master"), "1");  // untouched
}

}  // namespace
}  // namespace tapsim::store
