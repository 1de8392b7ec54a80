// Progress of long work on stderr: on a terminal a bar redrawn in place with
// rate and ETA; otherwise plain lines, at most one every few seconds (and at
// every 10%), so logs stay readable. Thread-safe.
#ifndef TAPSIM_CLIENT_OUTPUT_PROGRESS_H_
#define TAPSIM_CLIENT_OUTPUT_PROGRESS_H_

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "absl/synchronization/mutex.h"

namespace tapsim::client {

class Progress {
 public:
  // `total` units of work (taps); `unit` names them. `out` is usually stderr;
  // `tty` chooses the bar, `enabled` false silences everything.
  Progress(int64_t total, std::string unit, FILE* out, bool tty, bool enabled = true);

  void Advance(int64_t n = 1);
  // Final line (the bar completed, or a last plain line).
  void Finish();

  // "1h02m", "3m05s", "12s".
  static std::string FormatDuration(double seconds);

 private:
  void Render(bool force) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const int64_t total_;
  const std::string unit_;
  FILE* const out_;
  const bool tty_, enabled_;
  const std::chrono::steady_clock::time_point start_;
  absl::Mutex mu_;
  int64_t done_ ABSL_GUARDED_BY(mu_) = 0;
  std::chrono::steady_clock::time_point last_render_ ABSL_GUARDED_BY(mu_);
  int last_decile_ ABSL_GUARDED_BY(mu_) = -1;
  int64_t last_rendered_done_ ABSL_GUARDED_BY(mu_) = -1;
};

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_OUTPUT_PROGRESS_H_
