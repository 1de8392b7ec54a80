// Supports of a settled DEM bed from its contact history (MODELS.md,
// "Supports and arches", rule 5): for each disk, among its current contacts,
// the valid support pair whose contacts formed earliest.
//
//   Supports s = HistorySupports(dem);    // after the bed came to rest
//   ArchStats a = FindArches(s);          // sim/analysis/arches.h
//
// "Earliest" is made precise by EarliestSupportPair below. Units: d.
#ifndef TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_HISTORY_SUPPORTS_H_
#define TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_HISTORY_SUPPORTS_H_

#include <array>
#include <cstdint>
#include <vector>

#include "sim/analysis/supports.h"
#include "sim/bed.h"
#include "sim/models/granular_dynamics/dem.h"

namespace tapsim::sim::granular_dynamics {

// One current contact of a disk, as the selection sees it.
struct SupportCandidate {
  int id;          // the partner: a disk index >= 0, or kFloor, kLeftWall, kRightWall
  Vec3 point;      // contact point relative to the disk's centre (x, 0, z), in d
  int64_t formed;  // DEM step at which the contact formed
};

// The support slots of one disk (2D: slots 0 and 1; slot 2 always kNone).
//
// A floor contact makes the disk stable on the floor alone: every slot
// kFloor. Otherwise, among the pairs {a, b} of contacts that pass the
// stability test (SegmentBelowCentre(a.point, b.point, slack)), the earliest:
// the pair whose LATER formation step is smallest (the pair that was complete
// first), then whose earlier formation step is smallest, then the smallest
// (min id, max id). Slot 0 holds the earlier-formed contact of the pair (ties
// by id). No valid pair: every slot kNone (an unstable disk, e.g. a rattler).
// Contacts are taken as given: their order does not matter.
std::array<int, kMaxSupports> EarliestSupportPair(const std::vector<SupportCandidate>& contacts,
                                                  double slack);

// The candidates of every disk from dem.Contacts(): the contact point of a
// disk pair splits the line of centres in the ratio of the radii; a wall's
// is the foot of the perpendicular (floor at dem.container_z()). Wall ids
// map kLeftWall/kRightWall/kFloor of the DEM to those of sim/analysis.
std::vector<std::vector<SupportCandidate>> SupportCandidates(const DemEngine& dem);

// EarliestSupportPair for every disk, slack kSupportTolerance times the
// mean diameter. The result passes ValidateSupports.
Supports HistorySupports(const DemEngine& dem);

}  // namespace tapsim::sim::granular_dynamics

#endif  // TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_HISTORY_SUPPORTS_H_
