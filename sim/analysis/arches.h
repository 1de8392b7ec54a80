// Arches of a settled bed, from the supports of its particles.
//
// MODELS.md, "Supports and arches", rules 2-4 (the paper, section IV): two
// particles are mutually stable when each is a support of the other; an arch
// is a connected set of particles joined by mutually stabilizing contacts, of
// size s >= 2; walls and the floor are never members. The mean arch size is
// the normalized second moment of the size distribution n(s) (the number of
// arches of s particles), sum s^2 n(s) / sum s n(s) over s >= 2.
//
//   TAPSIM_ASSIGN_OR_RETURN(Supports s, GeometricSupports(bed));
//   ArchStats a = FindArches(s);
//   for (const auto& [size, count] : a.size_counts) point_sizes[size] += count;
//   double pooled = MeanArchSize(point_sizes);  // per intensity point
#ifndef TAPSIM_SIM_ANALYSIS_ARCHES_H_
#define TAPSIM_SIM_ANALYSIS_ARCHES_H_

#include <cstdint>
#include <limits>
#include <map>
#include <vector>

#include "sim/analysis/supports.h"

namespace tapsim::sim {

struct ArchStats {
  int arches = 0;  // number of arches
  // sum s^2 n(s) / sum s n(s); NaN when there are no arches (see MeanArchSize).
  double mean_arch_size = std::numeric_limits<double>::quiet_NaN();
  // How many particles belong to an arch: a count. (The in_arches of a
  // Sample or PointSummary is the fraction, fraction_in_arches() below.)
  int particles_in_arches = 0;
  std::map<int, int64_t> size_counts;  // n(s), s >= 2; sizes with no arch absent
  // Per particle: the index of its arch in [0, arches), or -1. Arches are
  // numbered in increasing order of their smallest member.
  std::vector<int> arch_of;

  // particles_in_arches over the number of particles (0 for an empty bed):
  // the "fraction of particles in arches" of MODELS.md rule 4.
  double fraction_in_arches() const {
    return arch_of.empty() ? 0.0 : static_cast<double>(particles_in_arches) / arch_of.size();
  }
};

// The arches of a bed of supports.size() particles, with arch_of of that size.
// Only particle supports in range (0 <= id < size(), not the particle itself)
// can join particles; anything else in a slot (kNone, floor, walls, a stray
// id) joins nothing. ValidateSupports() tells a caller whether `supports`
// keeps the conventions. Time O(N alpha(N)).
ArchStats FindArches(const Supports& supports);

// The wedge diagnostic of model A (issue 18): `supports` with every mutual
// link left out whose contact point lies more than `max_height` (in the
// bed's length unit, d) above the centre of the lower particle of the pair.
// The lower particle's slot holding the upper one is emptied, so the pair is
// no longer mutually stable and FindArches does not join it; nothing else
// changes. The contact point of two touching particles i below j lies on the
// line of centres at r_i from c_i, so its height above c_i is
// r_i dz / |c_j - c_i| (minimum image on periodic axes); a level pair is at
// height 0 and kept at every max_height >= 0. (Any mutually stable pair of
// equal spheres has its lower member held by a contact above its centre:
// only a cut at some height, reported beside the full count, tells wedges
// from arches.) REQUIRES: bed.size() == supports.size().
Supports WithoutHighMutualLinks(const Bed& bed, const Supports& supports, double max_height);

// sum s^2 n(s) / sum s n(s) over the sizes s >= 2 of `n` (size -> count);
// sizes below 2 are ignored. REQUIRES: counts >= 0.
//
// With no arch at all the ratio is 0/0 and the result is NaN, not 0: a mean
// size of 0 is no size (an arch has at least 2 particles), and the per-point
// estimates average the samples with BlockAverage (sim/sweep/statistics.h),
// which skips NaN. A 0 would drag a point's mean arch size below 2 wherever
// some taps leave no arch (the paper's 2D means stay between 2 and 3), while
// NaN gives the mean over the taps that have arches. A tap's Sample still
// tells "no arch found" (arches = 0, mean size NaN) from "model without
// arches" (arches NaN too, sim/sweep/sample.h).
double MeanArchSize(const std::map<int, int64_t>& n);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_ANALYSIS_ARCHES_H_
