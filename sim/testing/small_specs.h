// The small sweeps of the tests: a few dozen particles and a few taps, so
// that a whole task runs in milliseconds. Each test keeps its own numbers
// (some are pinned, as the spec hash's golden value); SmallSweep() spells
// them in one order, and PinnedSmallSpec() is the one spec two tests share.
// Header-only; tests include it.
//
//   const SweepSpec spec = SmallSweep(ModelKind::kB, {2, 6, 0, Boundary::kWalls}, 60, {0.5, 2},
//                                     {.equilibrate = 1, .average = 2, .every = 1}, 11);
#ifndef TAPSIM_SIM_TESTING_SMALL_SPECS_H_
#define TAPSIM_SIM_TESTING_SMALL_SPECS_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "sim/geometry/container.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {

// The taps at each point: `equilibrate` to settle, then `average` with a
// sample every `every`. The defaults are SweepSpec's.
struct SmallTaps {
  int equilibrate = 0, average = 1, every = 1;
};

// `particles` of model `model` in `container`, tapped at `intensities`
// (epsilon, or Gamma for a caller that sets intensity_kind), `taps` at each,
// with run seed `seed`; every other field SweepSpec's default.
inline SweepSpec SmallSweep(ModelKind model, const Container& container, int particles,
                            std::vector<double> intensities, SmallTaps taps = {},
                            uint64_t seed = 1) {
  SweepSpec s;
  s.model = model;
  s.container = container;
  s.particles = particles;
  s.intensities = std::move(intensities);
  s.equilibrate = taps.equilibrate;
  s.average = taps.average;
  s.every = taps.every;
  s.seed = seed;
  return s;
}

// Model C, 30 disks, three points and a parameter set: the spec whose
// canonical text and hash sim/sweep/spec_hash_test.cc pins, and which
// wire/convert_test.cc converts both ways. Changing it changes those pins.
inline SweepSpec PinnedSmallSpec() {
  SweepSpec s = SmallSweep(ModelKind::kC, {2, 6.5, 0, Boundary::kWalls}, 30, {0.1, 0.5, 2},
                           {.equilibrate = 2, .average = 4, .every = 2}, 42);
  s.params = {{"step_xy", 0.02}};
  return s;
}

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_TESTING_SMALL_SPECS_H_
