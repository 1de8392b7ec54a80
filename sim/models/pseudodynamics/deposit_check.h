// The check every finished model-B deposit must pass (MODELS.md, "Checks
// every implementation must pass": "every particle of a finished deposit has
// valid supports and no overlap beyond 1e-9"), as a function, so unit tests,
// physics tests and debugging tools share one definition.
#ifndef TAPSIM_SIM_MODELS_PSEUDODYNAMICS_DEPOSIT_CHECK_H_
#define TAPSIM_SIM_MODELS_PSEUDODYNAMICS_DEPOSIT_CHECK_H_

#include "absl/status/status.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"

namespace tapsim::sim::pseudodynamics {

// OK when every disk of the 2D `bed`:
// - is stable by `supports`: on the floor (and touching it), or with two
//   supports that touch it (gap within `tolerance`: a disk, or a wall) and
//   form a stable pair (IsStableOn);
// - overlaps no other disk by more than `tolerance`, lies nowhere below the
//   floor or through a side wall by more than `tolerance`, and (periodic x)
//   has its centre inside [0, W).
// Otherwise FAILED_PRECONDITION naming the first disk at fault and why.
// O(N^2) in the overlap test: for tests and tools, not for the hot path.
absl::Status CheckDeposit(const Bed& bed, const Supports& supports, double tolerance = 1e-9);

}  // namespace tapsim::sim::pseudodynamics

#endif  // TAPSIM_SIM_MODELS_PSEUDODYNAMICS_DEPOSIT_CHECK_H_
