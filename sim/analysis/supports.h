// Supports of the particles of a settled bed: the record every model with
// contacts fills (A, B, D) and the arch analysis reads, and the geometric rule
// that finds supports in a packing without history (an experiment's, another
// code's).
//
// MODELS.md, "Supports and arches", rule 1 (the paper, section IV: "a set of
// grains in contact with a given particle are able to provide support if the
// segment (in 2D) or the triangle (in 3D) defined by the contact points lies
// below the center of mass of the particle"): a stable particle has two
// supports in 2D and three in 3D, bodies in contact with it whose contact
// segment (triangle) the vertical through its centre crosses below the centre.
// The floor supports a particle by itself; a side wall can be one support.
//
//   TAPSIM_ASSIGN_OR_RETURN(Supports s, GeometricSupports(bed));
//   if (s.IsStable(i) && s.HasSupport(i, kLeftWall)) ...
//   ArchStats arches = FindArches(s);  // sim/analysis/arches.h
//
// Units: lengths in particle diameters d, as everywhere in sim/.
#ifndef TAPSIM_SIM_ANALYSIS_SUPPORTS_H_
#define TAPSIM_SIM_ANALYSIS_SUPPORTS_H_

#include <array>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/bed.h"

namespace tapsim::sim {

// ---- Tolerances of the support and arch analysis: the one place ----

// Two bodies are in contact when their surface gap is at most this, relative
// to the mean particle diameter of the bed. Overlaps (soft disks, model D)
// are always contacts.
inline constexpr double kContactTolerance = 1e-6;
// Slack of the stability test, relative to the mean particle diameter: the
// vertical through the centre may miss the support segment (triangle) by this
// much sideways and still meet it, but must cross it at least this much below
// the centre. So a marginal support (a segment through the centre, e.g. three
// collinear disks, or two contacts at the height of the centre) is never a
// support, whatever the roundoff.
inline constexpr double kSupportTolerance = 1e-9;

// ---- Support ids: a particle index >= 0, or one of these ----

inline constexpr int kNone = -1;       // an empty slot
inline constexpr int kFloor = -2;      // the floor, z = 0
inline constexpr int kLeftWall = -3;   // the 2D side wall at x = 0
inline constexpr int kRightWall = -4;  // the 2D side wall at x = width

inline constexpr int kMaxSupports = 3;  // slots per particle (3D needs three)

inline bool IsParticleId(int id) { return id >= 0; }

// The supports of every particle of a bed.
//
// Conventions:
// - Slot k of particle i is of[i][k], for k < dim (2 slots in 2D, 3 in 3D);
//   of[i][2] is always kNone in 2D. A slot is kNone when the particle lacks
//   that support (a model mid-deposition records one support of two).
// - A floor contact fills every slot of the particle with kFloor (and a
//   particle on the floor has no other support).
// - Slot order carries no meaning for the analysis. GeometricSupports writes
//   the left support first in 2D, and increasing ids in 3D.
// - A particle is stable when all of its dim slots are filled.
struct Supports {
  int dim = 2;
  std::vector<std::array<int, kMaxSupports>> of;

  // `particles` particles with no supports. REQUIRES: dim is 2 or 3.
  static Supports Unsupported(int particles, int dim);

  int size() const { return static_cast<int>(of.size()); }
  // The slots in use: dim, kept within the array whatever dim holds.
  int slots() const { return dim < 0 ? 0 : (dim > kMaxSupports ? kMaxSupports : dim); }
  bool IsStable(int i) const;
  // Whether body j (a particle index or kFloor/kLeftWall/kRightWall) is among
  // particle i's supports.
  bool HasSupport(int i, int j) const;
  bool OnFloor(int i) const { return of[i][0] == kFloor; }
  // Fills every slot of particle i with kFloor.
  void SetFloor(int i);
  // Empties every slot of particle i.
  void Clear(int i);
};

// OK when `s` keeps the conventions above for a bed of s.size() particles:
// dim 2 or 3, ids kNone, kFloor, a wall (2D only) or a particle index in
// range, never the particle itself, no body twice, kFloor only filling all
// slots, slots past dim empty. INVALID_ARGUMENT naming the first fault.
absl::Status ValidateSupports(const Supports& s);

// ---- The stability test (rule 1), shared by the models and the analysis ----
//
// Contact points are given relative to the particle's centre, in d. `slack`
// (in d) is kSupportTolerance times the mean diameter in GeometricSupports.

// 2D (x and z are used): whether the vertical through the centre meets the
// segment ab at least `slack` below the centre. A segment seen edge-on (both
// points on the vertical) counts at its higher end.
bool SegmentBelowCentre(const Vec3& a, const Vec3& b, double slack);

// 3D: whether the vertical through the centre meets the triangle abc at least
// `slack` below the centre. A triangle seen edge-on from above (its
// horizontal projection has no area) supports nothing.
bool TriangleBelowCentre(const Vec3& a, const Vec3& b, const Vec3& c, double slack);

// ---- The geometric rule, for packings without history ----

struct GeometricOptions {
  // Contact when the surface gap is at most this, relative to the mean diameter.
  double contact_tolerance = kContactTolerance;
};

// Supports of every particle of `bed` from its geometry alone.
//
// Contacts: particle pairs whose surface gap is within the tolerance (periodic
// axes at their minimum image), a 2D side wall within the tolerance of the
// particle (hard or soft walls), the floor within the tolerance of its bottom.
// The contact point with a particle j lies on the line of centres, splitting
// it in the ratio of the radii (on both surfaces for an exact contact); with
// a wall it is the foot of the perpendicular on the wall.
//
// Choice (MODELS.md rule 5's fallback, "lowest valid contact left and right of
// the centre"): a particle touching the floor rests on it alone. Otherwise,
// among all sets of two (2D) or three (3D) contacts that pass the stability
// test, the lowest: the one whose highest contact point is lowest, then its
// next highest, then its lowest, then the smallest ids. In 2D this is exactly
// the lowest contact on the left of the centre with the lowest on the right,
// whenever that pair is valid (and if it is not, no pair is). A particle with
// no valid set has no supports (it is unstable).
//
// INVALID_ARGUMENT for a negative or non-finite tolerance; a bed whose
// positions and radii differ in size; a non-positive or non-finite radius or
// a non-finite position; a 2D position with y != 0; a bad container; or a
// periodic period not above twice the contact range (the largest diameter
// plus the tolerance), where a pair could touch at two images.
absl::StatusOr<Supports> GeometricSupports(const Bed& bed, const GeometricOptions& opt = {});

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_ANALYSIS_SUPPORTS_H_
