// Model B's deposition and tap (MODELS.md, "Model B: pseudodynamics"; paper
// section II.B, after Manna): hard disks fall or roll by short steps, one at
// a time, in an order drawn at random among the unstable ones, until every
// disk rests on two supports (or on the floor).
//
// One move of an unstable disk i, picked uniformly among the unstable:
// - no support: it falls by up to delta (FallContact). A disk it stops on
//   becomes its first support; the floor makes it stable.
// - one support q (always a disk): it rolls on q by an arc of up to delta in
//   the direction that lowers its centre, or, when q lies exactly below it,
//   in a direction drawn from the stream (RollContact). If it stops on a body
//   b and {q, b} is a stable pair (IsStableOn), b becomes its second support;
//   otherwise the lower of the two (by contact point) stays or becomes its
//   only support. The floor makes it stable. If its centre comes down level
//   with q's it loses q and falls next.
// - A disk that moves takes itself away from the supports of the disks that
//   rest on it: each of them drops it (keeping its other disk support, if
//   any, as its first) and becomes unstable again.
//
// The state is the bed and its Supports record (slot 0 the first support, a
// disk or the floor; slot 1 the second, a disk or a wall): the deposition
// starts from whatever record it is given, so a tap hands it an all-empty one
// and a test a hand-built one.
//
// Speed: a sparse cell list of cells 2 r_max + delta wide gives the
// obstacles of each move; a fall that cannot meet anything (most of them in
// an expanded bed) costs O(1): each scan of a falling disk's neighbours also
// records how far it can fall freely, kept until a roll nearby voids it. A
// reverse index (who rests on whom) makes the invalidation O(dependents);
// picking, falling and rolling allocate nothing after the start.
#ifndef TAPSIM_SIM_MODELS_PSEUDODYNAMICS_PD_DEPOSITION_H_
#define TAPSIM_SIM_MODELS_PSEUDODYNAMICS_PD_DEPOSITION_H_

#include <cstdint>
#include <functional>

#include "sim/analysis/supports.h"
#include "sim/bed.h"
#include "sim/rng/philox.h"

namespace tapsim::sim::pseudodynamics {

struct PdParams {
  double delta = 0.01;  // step: fall length or roll arc length, in d
  // Cap on moves per deposition; a capped deposition is reported, not hidden.
  int64_t max_moves = 2'000'000'000;
  // Test only: scan the neighbours of every fall, as the deposition did
  // before it certified free falls (issue 19). Both give the same bits.
  bool scan_every_fall = false;
};

struct PdStats {
  int64_t moves = 0;  // picks of an unstable disk (falls + rolls)
  int64_t falls = 0;
  int64_t rolls = 0;
  // Moves that did not change the disk's position (it stopped on a contact
  // it already touched).
  int64_t zero_moves = 0;
  bool capped = false;  // max_moves reached with disks still unstable
};

// Called after every move with the disk, its old and new centre. For tests;
// leave empty in production.
using PdMoveHook = std::function<void(int id, const Vec3& from, const Vec3& to)>;

// Deposits `bed` in place, updating `supports` (dim 2, one record per disk).
// REQUIRES: a 2D bed with no overlap beyond kTouchTolerance; `supports`
// keeps the conventions of sim/analysis/supports.h, every recorded support
// touches its disk, and a disk's slot 1 is filled only with slot 0 (a disk).
PdStats PdDeposit(Bed& bed, Supports& supports, const PdParams& params, RandomStream& rng,
                  const PdMoveHook& hook = nullptr);

// The random rearrangement of a tap (MODELS.md, Model B: "n_rd sweeps of
// random displacements, uniform in +-range d, rejected on overlap, no
// gravity"): `sweeps` sweeps, each moving every disk once in a random order
// by dx, dz uniform in [-range, range]; a move is rejected if it overlaps a
// disk, the floor or a wall. Returns the accepted moves.
// REQUIRES: a 2D bed with no overlap.
int64_t RandomDisplacements(Bed& bed, int sweeps, double range, RandomStream& rng);

// The vertical expansion of a tap: homogeneous, z -> A z; or quadratic,
// z -> z + (A - 1) z^2 / z_top with z_top the highest centre, so the top rises
// as far as in the homogeneous law and the bottom less. Both keep every
// vertical gap from shrinking, so neither creates an overlap.
enum class ExpansionLaw : int { kHomogeneous = 0, kQuadratic = 1 };
void Expand(Bed& bed, double expansion, ExpansionLaw law);

}  // namespace tapsim::sim::pseudodynamics

#endif  // TAPSIM_SIM_MODELS_PSEUDODYNAMICS_PD_DEPOSITION_H_
