// The check every finished model-A deposit must pass (MODELS.md, "Checks
// every implementation must pass": "every particle of a finished deposit has
// valid supports and no overlap beyond 1e-9"), shared by unit tests, physics
// tests and tools.
#ifndef TAPSIM_SIM_MODELS_DROP_AND_ROLL_DEPOSIT_CHECK_3D_H_
#define TAPSIM_SIM_MODELS_DROP_AND_ROLL_DEPOSIT_CHECK_3D_H_

#include "absl/status/status.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"

namespace tapsim::sim::drop_and_roll {

// OK when every sphere of the 3D `bed` (periodic x and y):
// - has its centre inside [0, W) x [0, D) and lies nowhere below the floor
//   by more than `tolerance`;
// - is stable by `supports`: on the floor (touching it), or with three
//   sphere supports that touch it (gap within `tolerance`, minimum images)
//   and whose triangle of contact points the vertical through its centre
//   meets below the centre (IsStableOnThree);
// - overlaps no other sphere (at any image) by more than `tolerance`.
// Otherwise FAILED_PRECONDITION naming the first sphere at fault and why.
// O(N^2) in the overlap test: for tests and tools, not for the hot path.
absl::Status CheckDeposit3D(const Bed& bed, const Supports& supports, double tolerance = 1e-9);

}  // namespace tapsim::sim::drop_and_roll

#endif  // TAPSIM_SIM_MODELS_DROP_AND_ROLL_DEPOSIT_CHECK_3D_H_
