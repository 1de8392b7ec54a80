// Online backups of the server's database: a consistent copy of a live WAL
// database, taken with SQLite's backup API (sqlite3_backup_*) while the
// server keeps writing. Copying the .db file by hand (let alone its -wal and
// -shm files) is not a backup: the file alone may lack committed
// transactions still in the WAL, and a copy made mid-checkpoint is torn.
//
//   TAPSIM_RETURN_IF_ERROR(BackupDatabase("/var/lib/tapsim/lab.db", "/backup/lab-1.db"));
//
// A restore is starting a server on the copy (deploy/README.md).
#ifndef TAPSIM_SERVER_STORE_BACKUP_H_
#define TAPSIM_SERVER_STORE_BACKUP_H_

#include <string>

#include "absl/status/status.h"

namespace tapsim::store {

// Copies the database at `from` (opened read-only, in one read transaction:
// one snapshot, whatever the server commits meanwhile) to `to`, which must
// not exist yet. The copy is written to "<to>.partial", checked with
// PRAGMA quick_check, synced, and renamed to `to`: `to` never holds half a
// backup. The copy is a single file in rollback-journal mode (no -wal/-shm
// to keep beside it); a server opened on it puts it back in WAL mode.
// NOT_FOUND if `from` is missing; ALREADY_EXISTS if `to` exists; the
// database's error otherwise (UNAVAILABLE if it stayed locked).
absl::Status BackupDatabase(const std::string& from, const std::string& to);

}  // namespace tapsim::store

#endif  // TAPSIM_SERVER_STORE_BACKUP_H_
