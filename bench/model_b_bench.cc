// Model B speed: pseudodynamic moves per second (the kernel's throughput) and
// seconds per tap (what a sweep costs) at the paper-B set-up (2000 disks,
// W = 13.4, hard walls), for epsilon 0.5 and 2.
//
//   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DTAPSIM_BUILD_BENCH=ON
//   ninja -C build-bench tapsim_bench_model_b
//   build-bench/bench/tapsim_bench_model_b --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
//
// Target on one core of the project's machine: 1e7 moves/s.
#include <cstdlib>
#include <string>

#include "benchmark/benchmark.h"
#include "sim/models/pseudodynamics/pd_deposition.h"
#include "sim/models/pseudodynamics/pseudodynamics_model.h"
#include "sim/rng/philox.h"
#include "sim/rng/stream_ids.h"
#include "sim/sweep/presets.h"

namespace tapsim::sim {
namespace {

using pseudodynamics::ExpansionLaw;

// The paper-B bed after its first deposit and three taps at epsilon 1:
// settled, as a bed is between the taps of a sweep. Built once.
const PseudodynamicsModel& SettledModel() {
  static PseudodynamicsModel* model = [] {
    auto* m = new PseudodynamicsModel(*Preset("paper-B"), 0);
    if (!m->Prepare().ok()) std::abort();
    for (uint32_t tap = 1; tap <= 3; ++tap) {
      if (!m->Tap(2.0, tap).ok()) std::abort();
    }
    return m;
  }();
  return *model;
}

// Moves per second of one deposition after the expansion by A = 1 + eps^2
// and the 10 random-displacement sweeps (those are not timed).
void BM_PseudodynamicMoves(benchmark::State& state, double epsilon) {
  const PseudodynamicsModel& settled = SettledModel();
  int64_t moves = 0, rolls = 0;
  uint32_t round = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Bed bed = settled.bed();
    Supports sup = Supports::Unsupported(bed.size(), 2);
    pseudodynamics::Expand(bed, 1 + epsilon * epsilon, ExpansionLaw::kHomogeneous);
    RandomStream rd(1, StreamId::kRandomDisplacement, 0, ++round);
    pseudodynamics::RandomDisplacements(bed, 10, 0.1, rd);
    RandomStream rng(1, StreamId::kPseudodynamics, 0, round);
    state.ResumeTiming();
    const pseudodynamics::PdStats st = pseudodynamics::PdDeposit(bed, sup, {}, rng);
    moves += st.moves;
    rolls += st.rolls;
  }
  state.counters["moves_per_s"] =
      benchmark::Counter(static_cast<double>(moves), benchmark::Counter::kIsRate);
  state.counters["moves_per_tap"] = static_cast<double>(moves) / state.iterations();
  state.counters["roll_fraction"] = static_cast<double>(rolls) / moves;
}

// One whole tap as a sweep runs it: expansion, random displacements,
// deposition (PseudodynamicsModel::Tap).
void BM_SecondsPerTap(benchmark::State& state, double epsilon) {
  uint32_t round = 100;
  for (auto _ : state) {
    state.PauseTiming();
    PseudodynamicsModel model = SettledModel();
    state.ResumeTiming();
    if (!model.Tap(1 + epsilon * epsilon, ++round).ok()) std::abort();
    benchmark::DoNotOptimize(model.bed().pos.data());
  }
}

BENCHMARK_CAPTURE(BM_PseudodynamicMoves, paper_B_eps0_5, 0.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PseudodynamicMoves, paper_B_eps2, 2.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SecondsPerTap, paper_B_eps0_5, 0.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SecondsPerTap, paper_B_eps2, 2.0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tapsim::sim
