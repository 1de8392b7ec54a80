#include "client/output/progress.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace tapsim::client {
namespace {
constexpr int kBarWidth = 30;
constexpr auto kTtyInterval = std::chrono::milliseconds(200);
constexpr auto kPlainInterval = std::chrono::seconds(10);
}  // namespace

Progress::Progress(int64_t total, std::string unit, FILE* out, bool tty, bool enabled)
    : total_(std::max<int64_t>(total, 1)),
      unit_(std::move(unit)),
      out_(out),
      tty_(tty),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()),
      last_render_(start_) {}

std::string Progress::FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const int64_t t = static_cast<int64_t>(std::llround(s));
  if (t >= 3600) return absl::StrFormat("%dh%02dm", t / 3600, (t % 3600) / 60);
  if (t >= 60) return absl::StrFormat("%dm%02ds", t / 60, t % 60);
  return absl::StrFormat("%ds", t);
}

void Progress::Advance(int64_t n) {
  if (!enabled_) return;
  absl::MutexLock lock(&mu_);
  done_ = std::min(total_, done_ + n);
  Render(false);
}

void Progress::Finish() {
  if (!enabled_) return;
  absl::MutexLock lock(&mu_);
  if (tty_ || last_rendered_done_ != done_) Render(true);
  if (tty_) std::fputc('\n', out_);
  std::fflush(out_);
}

void Progress::Render(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double frac = static_cast<double>(done_) / total_;
  const int decile = static_cast<int>(frac * 10);
  const bool due = now - last_render_ >= (tty_ ? kTtyInterval : kPlainInterval);
  if (!force && !due && (tty_ || decile == last_decile_)) return;
  last_render_ = now;
  last_decile_ = decile;
  last_rendered_done_ = done_;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done_ / elapsed : 0;
  const std::string eta = rate > 0 ? FormatDuration((total_ - done_) / rate) : "?";
  if (tty_) {
    const int filled = static_cast<int>(frac * kBarWidth);
    absl::FPrintF(out_, "\r[%s%s] %3d%%  %d/%d %s  %.3g %s/s  ETA %s   ", std::string(filled, '#'),
                  std::string(kBarWidth - filled, '.'), static_cast<int>(frac * 100), done_, total_,
                  unit_, rate, unit_, eta);
  } else {
    absl::FPrintF(out_, "progress: %d/%d %s (%.1f%%), %.3g %s/s, elapsed %s, ETA %s\n", done_,
                  total_, unit_, 100 * frac, rate, unit_, FormatDuration(elapsed), eta);
  }
  std::fflush(out_);
}

}  // namespace tapsim::client
