// Model D's normal restitution coefficient, measured rather than assumed:
// two equal disks meet head on without gravity and the DEM engine (dem.h)
// runs them through one contact; e_n is the ratio of the normal speeds after
// and before it. MODELS.md, "Model D": the paper's parameters give
// e_n = 0.058 +- 0.006 (the analytic value of the unclipped damped spring is
// 0.0583). `tapsim reproduce` quotes it beside the paper's.
#ifndef TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_RESTITUTION_H_
#define TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_RESTITUTION_H_

#include "absl/status/statusor.h"
#include "sim/models/granular_dynamics/dem.h"

namespace tapsim::sim::granular_dynamics {

struct HeadOnCollision {
  double restitution = 0;  // -(v1 - v2)_after / (v1 - v2)_before
  int contact_steps = 0;   // steps during which the disks touched
};

// Disks of diameter 1 at x = 4.495 and 5.505 (z = 5, width 10), moving at
// +-approach_speed / 2, with `params` but g = 0. INVALID_ARGUMENT for
// parameters DemEngine refuses; FAILED_PRECONDITION if the contact never
// forms or does not end within 100000 steps.
absl::StatusOr<HeadOnCollision> CollideHeadOn(const DemParams& params, double approach_speed = 1.0);

}  // namespace tapsim::sim::granular_dynamics

#endif  // TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_RESTITUTION_H_
