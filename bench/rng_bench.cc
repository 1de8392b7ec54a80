// Random-number throughput: the 32-bit words model kernels draw per trial move.
#include "benchmark/benchmark.h"
#include "sim/rng/philox.h"

namespace tapsim::sim {
namespace {

void BM_NextU32(benchmark::State& state) {
  RandomStream rng(1, StreamId::kMonteCarloDeposition, 0, 0);
  uint32_t acc = 0;
  for (auto _ : state) {
    for (int i = 0; i < 1024; ++i) acc += rng.NextU32();
  }
  benchmark::DoNotOptimize(acc);
  state.counters["words_per_s"] =
      benchmark::Counter(1024.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NextU32);

void BM_Below(benchmark::State& state) {
  RandomStream rng(1, StreamId::kMonteCarloDeposition, 0, 0);
  uint32_t acc = 0;
  for (auto _ : state) {
    for (uint32_t i = 1; i <= 1024; ++i) acc += rng.Below(i);
  }
  benchmark::DoNotOptimize(acc);
  state.counters["draws_per_s"] =
      benchmark::Counter(1024.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Below);

}  // namespace
}  // namespace tapsim::sim
