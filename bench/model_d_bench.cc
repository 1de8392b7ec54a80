// Model D speed: DEM particle-steps per second at the paper-D set-up (512
// soft disks, W = 12.39, walls), on a settled bed (the cost of the long
// settling after every tap) and during a tap at Gamma = 5 (pulse and
// flight), and seconds per whole tap.
//
//   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DTAPSIM_BUILD_BENCH=ON
//   ninja -C build-bench tapsim_bench_model_d
//   build-bench/bench/tapsim_bench_model_d --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
//
// The aim: at least 4x LAMMPS (pair_style granular, one core) on
// this run, about 6e7 particle-steps/s for a lean kernel here.
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "benchmark/benchmark.h"
#include "sim/models/granular_dynamics/granular_dynamics_model.h"
#include "sim/sweep/presets.h"

namespace tapsim::sim {
namespace {

using granular_dynamics::DemEngine;

// The paper-D bed after its first deposit and two taps at Gamma 5. Built once.
const GranularDynamicsModel& SettledModel() {
  static GranularDynamicsModel* model = [] {
    auto* m = new GranularDynamicsModel(*Preset("paper-D"), 0);
    if (!m->Prepare().ok()) std::abort();
    for (uint32_t tap = 1; tap <= 2; ++tap) {
      if (!m->Tap(5.0, tap).ok()) std::abort();
    }
    return m;
  }();
  return *model;
}

// The pair kernel of range(1) (granular_dynamics::DemKernel), or false
// after skipping the benchmark when this CPU lacks it.
bool UseKernel(benchmark::State& state, DemEngine& dem) {
  const auto k = static_cast<granular_dynamics::DemKernel>(state.range(1));
  state.SetLabel(granular_dynamics::KernelName(k));
  if (!granular_dynamics::KernelSupported(k)) {
    state.SkipWithError("kernel not supported by this CPU");
    return false;
  }
  dem.set_kernel(k);
  return true;
}

// Steps of the settled bed with the container at rest.
void BM_SettledParticleSteps(benchmark::State& state) {
  DemEngine dem = SettledModel().dem();
  if (!UseKernel(state, dem)) return;
  const int64_t steps = state.range(0);
  for (auto _ : state) dem.Run(steps);
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(steps) * dem.size() * state.iterations(), benchmark::Counter::kIsRate);
}

// The first state.range(0) steps of a tap at Gamma 5: the container's half
// sine and the flight that follows.
void BM_TapParticleSteps(benchmark::State& state) {
  const GranularDynamicsModel& settled = SettledModel();
  const double omega = settled.omega(), gamma = 5.0;
  const double z0 = gamma / (omega * omega);
  const int64_t steps = state.range(0);
  int64_t done = 0;
  for (auto _ : state) {
    state.PauseTiming();
    DemEngine dem = settled.dem();
    if (!UseKernel(state, dem)) return;
    const double dt = dem.params().dt;
    state.ResumeTiming();
    for (int64_t s = 1; s <= steps; ++s) {
      const double t = s * dt;
      const bool pulse = omega * t <= std::numbers::pi;
      dem.Step(pulse ? z0 * std::sin(omega * t) : 0.0, pulse ? z0 * omega * std::cos(omega * t) : 0.0);
    }
    done += steps * dem.size();
  }
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(done), benchmark::Counter::kIsRate);
}

// One whole tap as a sweep runs it (GranularDynamicsModel::Tap).
void BM_SecondsPerTap(benchmark::State& state) {
  uint32_t round = 100;
  int64_t steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    GranularDynamicsModel model = SettledModel();
    state.ResumeTiming();
    if (!model.Tap(static_cast<double>(state.range(0)), ++round).ok()) std::abort();
    steps += model.last_steps();
  }
  state.counters["steps_per_tap"] = static_cast<double>(steps) / state.iterations();
}

// Second argument: the pair kernel (0 scalar, 1 AVX2, 2 AVX-512F).
BENCHMARK(BM_SettledParticleSteps)
    ->Args({20000, 0})
    ->Args({20000, 1})
    ->Args({20000, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TapParticleSteps)
    ->Args({50000, 0})
    ->Args({50000, 1})
    ->Args({50000, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SecondsPerTap)->Arg(5)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tapsim::sim
