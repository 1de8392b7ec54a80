// Model A's drop-and-roll (MODELS.md, "Model A", phase 2; paper section
// II.A): hard spheres fall or roll by short steps, one at a time, against
// the current (possibly unstable) positions of the others, until every
// sphere rests on three supports or on the floor. Which sphere moves next is
// DrParams::order (DrOrder): a uniform draw among the unstable ones for
// every step; the lowest unstable sphere, step after step, until it is
// stable; or a sphere drawn at random, step after step, until it is stable.
//
// One move (step) of an unstable sphere i:
// - no support: it falls by up to delta (Fall). A sphere it stops on becomes
//   its first support; the floor makes it stable.
// - one support q: it rolls on q by an arc of up to delta in the vertical
//   plane through both centres, downhill (RollOnOne; a random azimuth when q
//   is exactly below). A sphere it meets becomes its second support; the
//   floor makes it stable; level with q's centre it loses q and falls next.
// - two supports: steepest descent with both contacts as one-sided
//   constraints (ChooseGrooveMotion): if one of them would carry a negative
//   load it is released and the sphere rolls on the other (as above, in the
//   same move); otherwise it rolls in their groove (RollInGroove). A support
//   whose load reaches zero on the way is released. A third sphere it meets
//   is tested with the two (IsStableOnThree): stable, it becomes the third
//   support; otherwise the support opposite the edge the sphere leans over
//   is dropped (SupportToDrop) and the sphere keeps rolling on the other two.
// - A sphere that moves takes itself away from the supports of the spheres
//   resting on it: each drops it and becomes unstable again.
//
// The state is the bed and its Supports record (dim 3; the filled slots
// first, in the order they were gained; the floor fills all three).
//
// Speed: a sparse cell list (cells 2 r_max + delta) gives each move's
// obstacles; a reverse index (who rests on whom) makes the invalidation
// O(dependents); a move allocates nothing.
#ifndef TAPSIM_SIM_MODELS_DROP_AND_ROLL_DR_DEPOSITION_H_
#define TAPSIM_SIM_MODELS_DROP_AND_ROLL_DR_DEPOSITION_H_

#include <cstdint>
#include <functional>

#include "sim/analysis/supports.h"
#include "sim/bed.h"
#include "sim/rng/philox.h"

namespace tapsim::sim::drop_and_roll {

// Which unstable sphere moves next, and how far.
enum class DrOrder : int8_t {
  // One step (at most delta) of a sphere drawn uniformly among the unstable
  // ones, then another draw: every sphere falls at once, as in model B.
  kRandomSteps = 0,
  // The paper's words for Barker and Mehta's scheme ("moved in sequence",
  // "one at a time until they reach their stable positions"): the lowest
  // unstable sphere moves, step after step, until it is stable; then the
  // next lowest. Spheres it takes a support from join the queue at their
  // height.
  kSequential = 1,
  // A sphere drawn uniformly among the unstable ones moves, step after step,
  // until it is stable (resting on spheres that may themselves be
  // unstable), then the next draw; spheres it takes a support from rejoin
  // the draw. The paper's "moved in sequence, able to roll in contact with
  // spheres in either stable or unstable positions": unlike kSequential,
  // the sphere moving often meets spheres that have not settled yet.
  kRandomToRest = 2,
};

struct DrParams {
  double delta = 0.01;  // step: fall length or roll arc length, in d
  // Cap on moves per deposition; a capped deposition is reported, not hidden.
  int64_t max_moves = 2'000'000'000;
  DrOrder order = DrOrder::kRandomSteps;
  // Test only: scan the neighbours of every fall, as the deposition did
  // before it certified free falls (issue 19). Both give the same bits.
  bool scan_every_fall = false;
};

struct DrStats {
  int64_t moves = 0;  // picks of an unstable sphere
  int64_t falls = 0;
  int64_t rolls = 0;    // on one support
  int64_t grooves = 0;  // in the groove of two
  // Moves that did not change the sphere's position (it stopped on a contact
  // it already touched, or only released a support).
  int64_t zero_moves = 0;
  bool capped = false;  // max_moves reached with spheres still unstable
};

// Called after every move with the sphere, its old and new centre. For
// tests; leave empty in production.
using DrMoveHook = std::function<void(int id, const Vec3& from, const Vec3& to)>;

// Deposits the 3D `bed` in place, updating `supports` (dim 3).
// REQUIRES: no overlap beyond kTouchTolerance; every recorded support
// touches its sphere; filled slots come first.
DrStats DrDeposit(Bed& bed, Supports& supports, const DrParams& params, RandomStream& rng,
                  const DrMoveHook& hook = nullptr);

}  // namespace tapsim::sim::drop_and_roll

#endif  // TAPSIM_SIM_MODELS_DROP_AND_ROLL_DR_DEPOSITION_H_
