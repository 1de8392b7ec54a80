// The registry of random streams (after HOOMD's RNGIdentifiers.h). Every
// random number in tapsim comes from a RandomStream keyed by
// (run seed, stream id, task index, tap index); a new consumer takes a new id
// here, so that no two consumers ever share numbers. Never renumber: the ids
// are part of what makes a stored run reproducible.
#ifndef TAPSIM_SIM_RNG_STREAM_IDS_H_
#define TAPSIM_SIM_RNG_STREAM_IDS_H_

#include <cstdint>

namespace tapsim::sim {

enum class StreamId : uint32_t {
  kInitialPlacement = 1,      // the dilute column every bed starts from
  kMonteCarloDeposition = 2,  // model C: sweep order and trial displacements
  kPseudodynamics = 3,        // model B
  kRandomDisplacement = 4,    // model B: the n_rd sweeps after the expansion
  kHybridMonteCarlo = 5,      // model A: Metropolis compaction
  kBallistic = 6,             // model A: drop-and-roll
  kGranularDynamics = 7,      // model D
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_RNG_STREAM_IDS_H_
