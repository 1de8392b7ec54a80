// Model C's deposition (MODELS.md, "Model C"; paper section II.C): sweeps of
// excluded-volume Monte Carlo moves of hard disks or spheres under a
// downward bias. In each sweep every particle gets one trial move, in a
// random order: dx (and dy in 3D) uniform in [-step_xy, step_xy], dz uniform
// in [-step_z, 0]; a move is accepted only if it overlaps no particle (with
// periodic images), wall or the floor. The deposition ends once every
// particle's own acceptance ratio over the last `window` sweeps is below
// `threshold`, or at `max_sweeps` (reported as capped).
//
// Speed: trial moves are tested against Verlet lists (exact, see the .cc),
// trying first the one or two particles that blocked this particle last (in
// a dense bed they usually block again).
#ifndef TAPSIM_SIM_MODELS_MONTE_CARLO_MC_DEPOSITION_H_
#define TAPSIM_SIM_MODELS_MONTE_CARLO_MC_DEPOSITION_H_

#include <cstdint>
#include <functional>

#include "sim/bed.h"
#include "sim/rng/philox.h"

namespace tapsim::sim {

struct McParams {
  double step_xy = 0.01;
  double step_z = 0.01;
  int window = 3000;        // the spec's defaults (sim/models/model_params.cc)
  double threshold = 0.003;
  int64_t max_sweeps = 1000000;
};

struct McStats {
  int64_t sweeps = 0;
  int64_t trials = 0;
  int64_t accepted = 0;
  bool capped = false;
  // Largest per-particle number of accepted moves over the last `window`
  // sweeps when the deposition ended (below threshold*window unless capped).
  int max_recent_accepted = 0;
};

// Called after every accepted move with the particle, its old and new centre
// (the new one wrapped into the box). For tests; leave empty in production.
using McMoveHook = std::function<void(int id, const Vec3& from, const Vec3& to)>;

// Deposits `bed` in place. REQUIRES: no overlaps in `bed`.
McStats McDeposit(Bed& bed, const McParams& params, RandomStream& rng,
                  const McMoveHook& hook = nullptr);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_MONTE_CARLO_MC_DEPOSITION_H_
