// Model C speed: trial moves per second (the kernel's throughput) and
// seconds per tap (what a sweep costs), at the paper's sizes, for a nearly
// settled bed and a freshly expanded one (mostly free fall).
//
//   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DTAPSIM_BUILD_BENCH=ON
//   ninja -C build-bench tapsim_bench_model_c
//   build-bench/bench/tapsim_bench_model_c --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one line)
//
// Targets on one core of the project's machine: 4e7 trial moves/s for disks,
// 1.5e7 for spheres.
#include <map>
#include <memory>
#include <string>

#include "benchmark/benchmark.h"
#include "sim/models/monte_carlo/mc_deposition.h"
#include "sim/models/monte_carlo/monte_carlo_model.h"
#include "sim/rng/philox.h"
#include "sim/sweep/presets.h"

namespace tapsim::sim {
namespace {

// A bed of the preset after its first deposit and two taps at epsilon 0.5:
// settled, as a bed is between the taps of a sweep. Built once per preset.
const Bed& SettledBed(const std::string& preset) {
  static auto* cache = new std::map<std::string, Bed>();
  auto it = cache->find(preset);
  if (it != cache->end()) return it->second;
  SweepSpec spec = *Preset(preset);
  MonteCarloModel model(spec, 0);
  if (!model.Prepare().ok()) std::abort();
  for (uint32_t tap = 1; tap <= 2; ++tap) {
    if (!model.Tap(1.25, tap).ok()) std::abort();
  }
  return cache->emplace(preset, model.bed()).first->second;
}

// Trial moves per second over state.range(0) sweeps (the stopping window is
// set longer, so exactly that many run). expansion 1: the settled bed itself.
void BM_TrialMoves(benchmark::State& state, const std::string& preset, double expansion) {
  const Bed& settled = SettledBed(preset);
  McParams params;
  params.max_sweeps = state.range(0);
  params.window = static_cast<int>(state.range(0)) + 1;
  int64_t trials = 0, accepted = 0;
  uint32_t round = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Bed bed = settled;
    ExpandHomogeneously(bed, expansion);
    RandomStream rng(1, StreamId::kMonteCarloDeposition, 0, ++round);
    state.ResumeTiming();
    const McStats stats = McDeposit(bed, params, rng);
    trials += stats.trials;
    accepted += stats.accepted;
  }
  state.counters["moves_per_s"] =
      benchmark::Counter(static_cast<double>(trials), benchmark::Counter::kIsRate);
  state.counters["acceptance"] = static_cast<double>(accepted) / trials;
}

// One whole tap: expansion by A = 1 + eps^2, then deposition to the end.
void BM_SecondsPerTap(benchmark::State& state, const std::string& preset, double epsilon) {
  const Bed& settled = SettledBed(preset);
  McParams params;
  int64_t sweeps = 0, trials = 0;
  uint32_t round = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Bed bed = settled;
    ExpandHomogeneously(bed, 1 + epsilon * epsilon);
    RandomStream rng(2, StreamId::kMonteCarloDeposition, 0, ++round);
    state.ResumeTiming();
    const McStats stats = McDeposit(bed, params, rng);
    sweeps += stats.sweeps;
    trials += stats.trials;
  }
  state.counters["sweeps_per_tap"] = static_cast<double>(sweeps) / state.iterations();
  state.counters["moves_per_s"] =
      benchmark::Counter(static_cast<double>(trials), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_TrialMoves, disks_settled, std::string("paper-C2"), 1.0)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrialMoves, disks_expanded_eps2, std::string("paper-C2"), 5.0)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrialMoves, spheres_settled, std::string("paper-C3"), 1.0)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrialMoves, spheres_expanded_eps2, std::string("paper-C3"), 5.0)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_SecondsPerTap, paper_C2_eps0_5, std::string("paper-C2"), 0.5)
    ->Unit(benchmark::kSecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_SecondsPerTap, paper_C2_eps2, std::string("paper-C2"), 2.0)
    ->Unit(benchmark::kSecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_SecondsPerTap, paper_C3_eps0_5, std::string("paper-C3"), 0.5)
    ->Unit(benchmark::kSecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_SecondsPerTap, paper_C3_eps2, std::string("paper-C3"), 2.0)
    ->Unit(benchmark::kSecond)
    ->Iterations(2);

}  // namespace
}  // namespace tapsim::sim
