#include "server/host/backup_schedule.h"

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "server/store/backup.h"

namespace tapsim::server {
namespace {

// "lab" for "/var/lib/tapsim/lab.db".
std::string Stem(const std::string& db_path) {
  std::string name = db_path.substr(db_path.find_last_of('/') + 1);
  if (absl::EndsWith(name, ".db")) name.resize(name.size() - 3);
  return name;
}

}  // namespace

absl::Status BackupSchedule::Validate(const BackupScheduleOptions& o) {
  if (o.dir.empty()) return absl::OkStatus();
  if (access(o.dir.c_str(), W_OK | X_OK) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--backup-dir: ", o.dir, " is not a directory this server can write"));
  }
  if (o.every < absl::Seconds(1)) {
    return absl::InvalidArgumentError("--backup-every: must be at least 1s");
  }
  if (o.keep < 1) return absl::InvalidArgumentError("--backup-keep: must be at least 1");
  return absl::OkStatus();
}

void BackupSchedule::Start() {
  if (options_.dir.empty() || thread_.joinable()) return;
  thread_ = std::thread([this] { Loop(); });
}

void BackupSchedule::Stop() {
  if (!stop_.HasBeenNotified()) stop_.Notify();
  if (thread_.joinable()) thread_.join();
}

void BackupSchedule::Loop() {
  while (!stop_.WaitForNotificationWithTimeout(options_.every)) {
    absl::StatusOr<std::string> path = BackupOnce();
    if (!path.ok()) Log(absl::StrCat("backup failed: ", path.status().ToString()));
  }
}

std::vector<std::string> BackupSchedule::Existing() const {
  std::vector<std::string> names;
  const std::string prefix = Stem(options_.db_path) + "-";
  if (DIR* d = opendir(options_.dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (absl::StartsWith(name, prefix) && absl::EndsWith(name, "Z.db")) names.push_back(name);
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());  // the UTC time in the name sorts by age
  for (std::string& n : names) n = absl::StrCat(options_.dir, "/", n);
  return names;
}

absl::StatusOr<std::string> BackupSchedule::BackupOnce() {
  const absl::Time start = absl::Now();
  const std::string path =
      absl::StrCat(options_.dir, "/", Stem(options_.db_path), "-",
                   absl::FormatTime("%Y%m%dT%H%M%E3SZ", start, absl::UTCTimeZone()), ".db");
  if (absl::Status s = store::BackupDatabase(options_.db_path, path); !s.ok()) return s;
  std::vector<std::string> all = Existing();
  int removed = 0;
  for (size_t i = 0; i + options_.keep < all.size(); ++i) {
    if (std::remove(all[i].c_str()) == 0) ++removed;
  }
  Log(absl::StrCat("backup ", path, " written in ", absl::FormatDuration(absl::Now() - start),
                   removed > 0 ? absl::StrCat("; removed ", removed, " older") : ""));
  return path;
}

}  // namespace tapsim::server
