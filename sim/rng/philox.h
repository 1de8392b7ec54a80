// Counter-based random numbers: Philox4x32-10 (Salmon et al., "Parallel random
// numbers: as easy as 1, 2, 3", SC'11). A block is a pure function of a
// 128-bit counter and a 64-bit key, so a stream needs no stored state beyond
// its position, and any stream can be reopened anywhere.
//
// A RandomStream is keyed by (seed, stream id, task, tap): the key is the
// seed, the counter is (block index low, block index high, tap, stream<<24 |
// task). It is a value type; its whole state is RandomStream::State.
//
//   RandomStream rng(seed, StreamId::kMonteCarloDeposition, task, tap);
//   double u = rng.Uniform();          // [0, 1), 53 bits
//   uint32_t k = rng.Below(n);         // uniform in [0, n)
#ifndef TAPSIM_SIM_RNG_PHILOX_H_
#define TAPSIM_SIM_RNG_PHILOX_H_

#include <array>
#include <cstdint>

#include "sim/rng/stream_ids.h"

namespace tapsim::sim {

using PhiloxCounter = std::array<uint32_t, 4>;
using PhiloxKey = std::array<uint32_t, 2>;

// One Philox4x32-10 block.
PhiloxCounter Philox4x32(PhiloxCounter counter, PhiloxKey key);

class RandomStream {
 public:
  // The complete state: enough to continue the stream exactly.
  struct State {
    uint64_t seed = 0;
    uint32_t stream = 0;
    uint32_t task = 0;  // < 2^24
    uint32_t tap = 0;
    uint64_t position = 0;  // 32-bit words consumed since the start of the stream
    bool operator==(const State&) const = default;
  };

  RandomStream(uint64_t seed, StreamId stream, uint32_t task, uint32_t tap);
  explicit RandomStream(const State& state);

  State state() const;

  uint32_t NextU32() {
    if (index_ == kBuffer) Refill();
    return buffer_[index_++];
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() {
    const uint64_t hi = NextU32() >> 5, lo = NextU32() >> 6;
    return (hi * 67108864.0 + lo) * (1.0 / 9007199254740992.0);
  }
  // Uniform in [0, 1) with 32 random bits: enough for small displacements.
  double Uniform32() { return NextU32() * (1.0 / 4294967296.0); }
  // Uniform integer in [0, n), unbiased (Lemire's method). REQUIRES: n > 0.
  uint32_t Below(uint32_t n) {
    uint64_t m = uint64_t{NextU32()} * n;
    uint32_t low = static_cast<uint32_t>(m);
    if (low < n) [[unlikely]] return BelowRejecting(n, m);
    return static_cast<uint32_t>(m >> 32);
  }

  // The word NextU32() will return, if it is already generated (false
  // otherwise); consumes nothing. For prefetching what the next draw picks.
  bool PeekU32(uint32_t* word) const {
    if (index_ == kBuffer) return false;
    *word = buffer_[index_];
    return true;
  }

 private:
  static constexpr int kBlocksPerRefill = 8;
  static constexpr int kBuffer = 4 * kBlocksPerRefill;
  void Refill();
  // Below's rare path (Lemire's rejection): m is the first draw times n.
  uint32_t BelowRejecting(uint32_t n, uint64_t m);

  State origin_;  // position unused here
  uint64_t next_block_ = 0;
  int index_ = kBuffer;
  std::array<uint32_t, kBuffer> buffer_{};
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_RNG_PHILOX_H_
