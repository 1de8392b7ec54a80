#include "server/watch_slots.h"

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace tapsim::server {

WatchSlots::Slot& WatchSlots::Slot::operator=(Slot&& other) noexcept {
  if (this != &other) {
    Release();
    owner_ = other.owner_;
    other.owner_ = nullptr;
  }
  return *this;
}

void WatchSlots::Slot::Release() {
  if (owner_ != nullptr) owner_->open_.fetch_sub(1);
  owner_ = nullptr;
}

absl::StatusOr<WatchSlots::Slot> WatchSlots::Acquire(absl::string_view option) {
  int now = open_.load();
  do {
    if (max_ > 0 && now >= max_) {
      return absl::ResourceExhaustedError(
          absl::StrCat(now, " watch streams are open, the most this server keeps (", option, " ",
                       max_, "); watch again in a few seconds, or poll the run"));
    }
  } while (!open_.compare_exchange_weak(now, now + 1));
  return Slot(this);
}

}  // namespace tapsim::server
