// The interface every tapping model implements (A, B, C, D), and the factory.
//
// A model owns one bed. Prepare() makes the initial deposit; each Tap()
// applies one tap at an intensity and lets the bed settle again; Observe()
// measures the settled bed. All randomness comes from streams keyed by
// (seed, stream id, task, tap index), so a model is a deterministic function
// of its spec, seed, task and the sequence of taps; its whole state between
// taps is what SaveState() returns.
#ifndef TAPSIM_SIM_MODELS_TAPPING_MODEL_H_
#define TAPSIM_SIM_MODELS_TAPPING_MODEL_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/analysis/packing_fraction.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {

// What a model reports about its settled bed after a tap.
struct Observation {
  double phi = 0;         // main window
  double phi_half = 0;    // half-width window
  double bed_height = 0;  // h used for the windows, in d
  double cm_height = 0;   // centre-of-mass height, in d
  double expansion = 0;   // A of the last tap: applied (A-C) or measured (D)
  bool has_arches = false;
  // Only if has_arches; in_arches is the fraction of particles in arches.
  double arches = 0, mean_arch_size = 0, in_arches = 0;
  // Only if has_arches: this tap's arch size distribution, size s (>= 2
  // particles) -> arches of that size. The sweep sums it over a point.
  std::map<int, int64_t> arch_sizes;
  int64_t deposition_sweeps = 0;                         // model C: sweeps of the last deposition
  bool capped = false;                                   // the last deposition hit its sweep cap
};

class TappingModel {
 public:
  virtual ~TappingModel() = default;

  // Builds the initial bed: a dilute random column, then a deposit. Uses tap
  // index 0 of the task's streams.
  virtual absl::Status Prepare() = 0;
  // One tap. `intensity` is A (models A-C) or Gamma (model D); `tap_index`
  // (>= 1, unique within the task) keys the random streams of this tap.
  virtual absl::Status Tap(double intensity, uint32_t tap_index) = 0;
  // REQUIRES: Prepare() or RestoreState() succeeded.
  virtual Observation Observe() const = 0;
  virtual const Bed& bed() const = 0;
  // The supports recorded by the last deposition (models A, B and D), or
  // nullptr for a model without contacts (C). Indexed like bed().
  virtual const Supports* supports() const { return nullptr; }

  // The full state between taps, as bytes; RestoreState(SaveState()) continues
  // bit-identically.
  virtual std::string SaveState() const = 0;
  virtual absl::Status RestoreState(absl::string_view bytes) = 0;
};

// The observables every model measures the same way: phi in both windows
// with bed height `rule`, the centre-of-mass height, and the expansion of
// the last tap. The model adds its own (arches, deposition statistics).
Observation MeasureBed(const Bed& bed, HeightRule rule, double expansion);
// Fills the arch fields of `o` from `supports` (FindArches): has_arches,
// arches, mean size, fraction in arches, n(s).
void AddArches(const Supports& supports, Observation& o);

// The model a spec names, for task `task` of the spec.
// REQUIRES: Validate(spec).ok(). UNIMPLEMENTED for a model not in this build.
absl::StatusOr<std::unique_ptr<TappingModel>> MakeModel(const SweepSpec& spec, int task);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_TAPPING_MODEL_H_
