// The state every model starts from (MODELS.md, "Initial state"): particles
// placed at random without overlap in a tall dilute column.
#ifndef TAPSIM_SIM_MODELS_INITIAL_COLUMN_H_
#define TAPSIM_SIM_MODELS_INITIAL_COLUMN_H_

#include "absl/status/statusor.h"
#include "sim/bed.h"
#include "sim/rng/philox.h"

namespace tapsim::sim {

// n particles of radius `radius` placed one by one, uniformly over a column
// whose height makes its packing fraction `column_phi`, each rejected and
// redrawn while it overlaps another or a wall. No particle touches the floor.
// REQUIRES: 0 < column_phi <= 0.5. RESOURCE_EXHAUSTED if placement stalls.
absl::StatusOr<Bed> PlaceDiluteColumn(const Container& container, int n, double radius,
                                      double column_phi, RandomStream& rng);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_INITIAL_COLUMN_H_
