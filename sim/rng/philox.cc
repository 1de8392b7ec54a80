#include "sim/rng/philox.h"

namespace tapsim::sim {
namespace {

constexpr uint32_t kMul0 = 0xD2511F53u, kMul1 = 0xCD9E8D57u;
constexpr uint32_t kWeyl0 = 0x9E3779B9u, kWeyl1 = 0xBB67AE85u;

inline void Round(PhiloxCounter& c, PhiloxKey k) {
  const uint64_t p0 = uint64_t{kMul0} * c[0];
  const uint64_t p1 = uint64_t{kMul1} * c[2];
  c = {static_cast<uint32_t>(p1 >> 32) ^ c[1] ^ k[0], static_cast<uint32_t>(p1),
       static_cast<uint32_t>(p0 >> 32) ^ c[3] ^ k[1], static_cast<uint32_t>(p0)};
}

}  // namespace

PhiloxCounter Philox4x32(PhiloxCounter counter, PhiloxKey key) {
  for (int r = 0; r < 10; ++r) {
    if (r > 0) {
      key[0] += kWeyl0;
      key[1] += kWeyl1;
    }
    Round(counter, key);
  }
  return counter;
}

RandomStream::RandomStream(uint64_t seed, StreamId stream, uint32_t task, uint32_t tap)
    : origin_{seed, static_cast<uint32_t>(stream), task & 0xFFFFFFu, tap, 0} {}

RandomStream::RandomStream(const State& state) : origin_(state) {
  origin_.position = 0;
  next_block_ = state.position / 4;
  Refill();
  index_ = static_cast<int>(state.position % 4);
}

RandomStream::State RandomStream::state() const {
  State s = origin_;
  // Words consumed = words produced by the blocks so far minus those left.
  s.position = next_block_ * 4 - static_cast<uint64_t>(kBuffer - index_);
  return s;
}

uint32_t RandomStream::BelowRejecting(uint32_t n, uint64_t m) {
  uint32_t low = static_cast<uint32_t>(m);
  const uint32_t threshold = (0u - n) % n;
  while (low < threshold) {
    m = uint64_t{NextU32()} * n;
    low = static_cast<uint32_t>(m);
  }
  return static_cast<uint32_t>(m >> 32);
}

void RandomStream::Refill() {
  const PhiloxKey key = {static_cast<uint32_t>(origin_.seed),
                         static_cast<uint32_t>(origin_.seed >> 32)};
  const uint32_t word3 = (origin_.stream << 24) | origin_.task;
  for (int b = 0; b < kBlocksPerRefill; ++b) {
    const uint64_t block = next_block_ + b;
    const PhiloxCounter out = Philox4x32(
        {static_cast<uint32_t>(block), static_cast<uint32_t>(block >> 32), origin_.tap, word3},
        key);
    for (int w = 0; w < 4; ++w) buffer_[4 * b + w] = out[w];
  }
  next_block_ += kBlocksPerRefill;
  index_ = 0;
}

}  // namespace tapsim::sim
