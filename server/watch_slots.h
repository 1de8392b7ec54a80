// WatchSlots: a cap on the watch streams a face keeps open at once (the REST
// face's server-sent events, gRPC WatchRun). Each open stream holds a Slot;
// past the cap a new one is refused with RESOURCE_EXHAUSTED (HTTP 429), so
// that watches, which hold a thread each for as long as they last, never
// take every thread from the short calls beside them.
//
//   TAPSIM_ASSIGN_OR_RETURN(WatchSlots::Slot slot, slots.Acquire("--max-sse-watches"));
//   ... stream; the slot is given back when `slot` is destroyed.
//
// Thread-safe.
#ifndef TAPSIM_SERVER_WATCH_SLOTS_H_
#define TAPSIM_SERVER_WATCH_SLOTS_H_

#include <atomic>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim::server {

class WatchSlots {
 public:
  // Held by one open stream; moving it moves the place.
  class Slot {
   public:
    Slot(Slot&& other) noexcept : owner_(other.owner_) { other.owner_ = nullptr; }
    Slot& operator=(Slot&& other) noexcept;
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    ~Slot() { Release(); }

   private:
    friend class WatchSlots;
    explicit Slot(WatchSlots* owner) : owner_(owner) {}
    void Release();
    WatchSlots* owner_;
  };

  // At most `max` slots at once; 0: no limit.
  explicit WatchSlots(int max) : max_(max) {}
  WatchSlots(const WatchSlots&) = delete;
  WatchSlots& operator=(const WatchSlots&) = delete;

  // A slot, or RESOURCE_EXHAUSTED naming the cap and `option` (the server
  // option that sets it) when `max` are taken. REQUIRES: this outlives the
  // slot.
  absl::StatusOr<Slot> Acquire(absl::string_view option);
  int open() const { return open_.load(); }
  int max() const { return max_; }

 private:
  const int max_;
  std::atomic<int> open_{0};
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_WATCH_SLOTS_H_
