// tapsim-server --backup-dir DIR --backup-every DURATION --backup-keep N: a
// thread that takes an online backup of the database (store::BackupDatabase)
// every DURATION into DIR as <db name>-<UTC time>.db, and keeps the newest N
// there (older ones of that pattern are deleted; other files are left
// alone). The first backup is taken one interval after Start.
//
//   BackupSchedule schedule({.db_path = "lab.db", .dir = "/backup", .every = absl::Hours(6)});
//   schedule.Start();
//   ...
//   schedule.Stop();   // waits for a backup in progress
#ifndef TAPSIM_SERVER_HOST_BACKUP_SCHEDULE_H_
#define TAPSIM_SERVER_HOST_BACKUP_SCHEDULE_H_

#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"

namespace tapsim::server {

struct BackupScheduleOptions {
  std::string db_path;
  std::string dir;  // empty: no backups
  absl::Duration every = absl::Hours(24);
  int keep = 7;  // at least 1
  std::function<void(absl::string_view)> log;  // may be empty
};

class BackupSchedule {
 public:
  explicit BackupSchedule(BackupScheduleOptions options) : options_(std::move(options)) {}
  ~BackupSchedule() { Stop(); }
  BackupSchedule(const BackupSchedule&) = delete;
  BackupSchedule& operator=(const BackupSchedule&) = delete;

  // INVALID_ARGUMENT for a missing or unwritable dir, a bad interval or keep.
  static absl::Status Validate(const BackupScheduleOptions& options);
  void Start();
  void Stop();
  // One backup now, then the pruning; the path written.
  absl::StatusOr<std::string> BackupOnce();
  // The backups of this database in dir, oldest first.
  std::vector<std::string> Existing() const;

 private:
  void Loop();
  void Log(absl::string_view line) const {
    if (options_.log) options_.log(line);
  }

  const BackupScheduleOptions options_;
  std::thread thread_;
  absl::Notification stop_;
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_HOST_BACKUP_SCHEDULE_H_
