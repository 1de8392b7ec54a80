// Model A's Monte Carlo compaction (MODELS.md, "Model A", phase 1; paper
// section II.A, after Barker and Mehta): Metropolis sweeps of hard spheres in
// the field U = sum m g z_i. Each sweep tries every sphere once, in a random
// order: a displacement uniform in the cube of half-side `step`, rejected if
// it overlaps another sphere (minimum image in x and y) or the floor, and
// accepted with probability min(1, exp(-dz / temperature)) (m = g = 1).
#ifndef TAPSIM_SIM_MODELS_DROP_AND_ROLL_MC_COMPACTION_H_
#define TAPSIM_SIM_MODELS_DROP_AND_ROLL_MC_COMPACTION_H_

#include <cstdint>

#include "sim/bed.h"
#include "sim/rng/philox.h"

namespace tapsim::sim::drop_and_roll {

struct CompactionParams {
  double step = 0.1;          // Delta, half-side of the trial cube, in d
  double temperature = 0.05;  // T, in m g d
  int sweeps = 200;
};

struct CompactionStats {
  int64_t trials = 0;
  int64_t accepted = 0;
};

// REQUIRES: a 3D bed with no overlap. Keeps it so (hard spheres).
CompactionStats McCompact(Bed& bed, const CompactionParams& params, RandomStream& rng);

}  // namespace tapsim::sim::drop_and_roll

#endif  // TAPSIM_SIM_MODELS_DROP_AND_ROLL_MC_COMPACTION_H_
