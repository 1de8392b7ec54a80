// Geometry checks of a bed that tapsim did not just make itself: a packing
// read from a file (`tapsim arches`) or a bed restored from a checkpoint.
// Both come from outside the model that will use them, and an impossible bed
// (particles on top of each other, coordinates at 1e300) makes the contact
// and arch analyses quadratic in time and memory, or worse.
//
//   absl::StatusOr<std::optional<Overlap>> deep = FindDeepOverlap(bed, 0.05);
//   if (deep.ok() && *deep) ... (*deep)->i, (*deep)->j, (*deep)->depth
//
// Time and memory are linear in the number of particles: the scan uses a cell
// list, stops at the first pair found, and gives up (RESOURCE_EXHAUSTED) once
// it has tested more than kPairTestsPerParticle pairs per particle, which a
// packing without deep overlaps reaches only with radii that differ by a
// factor of ten or more.
#ifndef TAPSIM_SIM_ANALYSIS_OVERLAPS_H_
#define TAPSIM_SIM_ANALYSIS_OVERLAPS_H_

#include <cstdint>
#include <optional>

#include "absl/status/statusor.h"
#include "sim/bed.h"

namespace tapsim::sim {

// Coordinates a checked bed may hold, in d, either sign. Far beyond any bed
// tapsim grows (a tenfold expansion of a paper-size bed stays under 1e4 d),
// small enough that cell indices stay exact.
inline constexpr double kMaxCoordinate = 1e7;
inline constexpr int64_t kPairTestsPerParticle = 4096;

// Two particles whose centres are closer than the sum of their radii.
struct Overlap {
  int i = 0, j = 0;   // i < j: i is the first particle (in index order) with such a pair
  double depth = 0;   // r_i + r_j - |r_ij|, in d (minimum image across periodic axes)
  double relative = 0;  // depth / min(2 r_i, 2 r_j)
};

// The first particle (0-based index) with a coordinate that is not finite or
// beyond kMaxCoordinate, or a radius that is not finite, positive and at most
// kMaxCoordinate; -1 if there is none.
int FirstBadCoordinate(const Bed& bed);
// INVALID_ARGUMENT naming that particle and value, if there is one.
absl::Status CheckCoordinates(const Bed& bed);

// After CheckCoordinates: the pair whose overlap is deeper than
// `max_relative` times the smaller diameter of the two, with the smallest
// first index, or nullopt if there is none. RESOURCE_EXHAUSTED when the
// pair-test budget runs out first. REQUIRES: max_relative >= 0.
absl::StatusOr<std::optional<Overlap>> FindDeepOverlap(const Bed& bed, double max_relative);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_ANALYSIS_OVERLAPS_H_
