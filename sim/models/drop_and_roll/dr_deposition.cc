#include "sim/models/drop_and_roll/dr_deposition.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <utility>
#include <vector>

#include "sim/models/drop_and_roll/sphere_geometry.h"
#include "sim/models/unstable_set.h"
#include "sim/spatial/cell_list.h"

namespace tapsim::sim::drop_and_roll {
namespace {

class Deposition {
 public:
  Deposition(Bed& bed, Supports& sup, const DrParams& p)
      : bed_(bed),
        sup_(sup),
        p_(p),
        cells_(bed.container, CellSize(bed, p.delta)),
        unstable_(bed.size()),
        dependents_(bed.size()),
        clear_(bed.size(), kUnknown) {
    cells_.Rebuild(bed_.pos);
    for (auto& d : dependents_) d.reserve(4);
    for (int i = 0; i < bed_.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        if (IsParticleId(sup_.of[i][k])) dependents_[sup_.of[i][k]].push_back(i);
      }
      if (!sup_.IsStable(i)) unstable_.Insert(i);
    }
    scratch_.reserve(64);
  }

  DrStats Run(RandomStream& rng, const DrMoveHook& hook) {
    if (p_.order == DrOrder::kRandomSteps) {
      while (!unstable_.empty() && !Capped()) {
        Step(unstable_.at(static_cast<int>(rng.Below(static_cast<uint32_t>(unstable_.size())))),
             rng, hook);
      }
      return st_;
    }
    if (p_.order == DrOrder::kRandomToRest) {
      while (!unstable_.empty()) {
        const int i =
            unstable_.at(static_cast<int>(rng.Below(static_cast<uint32_t>(unstable_.size()))));
        // A sphere held where it is (kIdleTurn steps of zero length in a
        // row: on two supports the three-point rule cannot keep, one of
        // them unstable) waits for its supports: the next draw comes and it
        // stays in the draw.
        for (int idle = 0; unstable_.contains(i) && idle < kIdleTurn;) {
          if (Capped()) return st_;
          idle = Step(i, rng, hook) ? 0 : idle + 1;
        }
      }
      return st_;
    }
    for (int i = 0; i < bed_.size(); ++i) {
      if (unstable_.contains(i)) queue_.push({bed_.pos[i].z(), i});
    }
    while (!queue_.empty()) {
      const int i = queue_.top().second;
      queue_.pop();
      // An entry is stale once its sphere is stable (nothing to do); a
      // sphere queued twice is moved at its first (lowest) entry.
      while (unstable_.contains(i)) {
        if (Capped()) return st_;
        Step(i, rng, hook);
      }
    }
    return st_;
  }

 private:
  // Whether the move cap is reached; records it in the stats when it is.
  bool Capped() {
    if (st_.moves < p_.max_moves) return false;
    st_.capped = true;
    return true;
  }
  // One step of sphere i; false when it left i where it was.
  bool Step(int i, RandomStream& rng, const DrMoveHook& hook) {
    const Vec3 from = bed_.pos[i];
    switch (Count(i)) {
      case 0:
        Fall(i);
        break;
      case 1:
        RollOne(i, rng);
        break;
      default:
        RollTwo(i, rng);
        break;
    }
    ++st_.moves;
    const bool moved = bed_.pos[i] != from;
    if (!moved) ++st_.zero_moves;
    if (hook) hook(i, from, bed_.pos[i]);
    return moved;
  }
  void MakeUnstable(int j) {
    if (unstable_.contains(j)) return;
    unstable_.Insert(j);
    if (p_.order == DrOrder::kSequential) queue_.push({bed_.pos[j].z(), j});
  }
  static double CellSize(const Bed& bed, double delta) {
    const double rmax = *std::max_element(bed.radius.begin(), bed.radius.end());
    return 2 * rmax + delta;
  }

  int Count(int i) const {
    int k = 0;
    while (k < 3 && sup_.of[i][k] != kNone) ++k;
    return k;
  }
  Ball BallOf(int j) const { return {bed_.pos[j], bed_.radius[j], j}; }

  void GatherObstacles(int i) {
    scratch_.clear();
    cells_.ForEachNeighborOf(i, [&](int j, double x, double y, double z) {
      if (j != i) scratch_.push_back({Vec3(x, y, z), bed_.radius[j], j});
      return true;
    });
  }
  // What a fall can meet: spheres in the rows at and below i's cell whose
  // centre is below i's and horizontally within contact distance.
  //
  // The same scan certifies how far i can fall without meeting anything,
  // clear_[i] (model B's technique, pd_deposition.cc): the highest centre
  // height at which i falling straight down would touch one of them, and no
  // lower than the rows scanned vouch for ((row - 1) * cell + 2 r_max); a
  // sphere just above i's centre and in its path (level to the tangent
  // tolerance, which Fall skips) voids it.
  void GatherFallObstacles(int i) {
    scratch_.clear();
    const Vec3& c = bed_.pos[i];
    const double ri = bed_.radius[i];
    double clear = (cells_.RowOf(i) - 1) * cells_.cell_size() + 2 * rmax_ + kClearanceMargin;
    // (x, y) is j's image nearest i's cell: within reach of i it is the
    // minimum image (a period holds more than two reaches; a farther image
    // fails the test either way), so no wrap is needed here.
    // All three rows: the row above holds no obstacle (the list is the
    // lower rows' scan, in its order) but may hold a level neighbour.
    cells_.ForEachNeighborOf(i, [&](int j, double x, double y, double z) {
      if (j == i) return true;
      const double reach = ri + bed_.radius[j];
      const double dx = x - c.x(), dy = y - c.y(), h2 = dx * dx + dy * dy, reach2 = reach * reach;
      // Beside i whatever the rounding of h2 (Fall takes j's image anew, and
      // j sees i from its own side).
      if (h2 >= reach2 * (1 + kReachSlack)) return true;
      // Grazing: i and j may each see the other beside them, to rounding,
      // so either may pass the other.
      const bool grazing = h2 >= reach2 * (1 - kReachSlack);
      if (z >= c.z()) {
        if (z - c.z() <= level_band_ || grazing) clear = kUnknown;
        return true;
      }
      if (h2 < reach2) scratch_.push_back({Vec3(x, y, z), bed_.radius[j], j});
      if (grazing || c.z() - z <= level_band_) {
        // i may pass j, in a fall that scans (i never passes j's level in a
        // free fall), which voids j's certificate.
        clear_[j] = kUnknown;
        clear = std::max(clear, z + level_band_);
      }
      clear = std::max(clear, z + std::sqrt(std::max(0.0, reach2 - h2)));
      return true;
    });
    clear_[i] = clear;
  }

  // A fall that cannot meet anything: drop_and_roll::Fall would move i down
  // by the whole delta, so do that without the scan (its arithmetic: the
  // floor's tests, then c.z - delta). True when it did.
  bool FreeFall(int i) {
    if (p_.scan_every_fall) return false;
    const Vec3& c = bed_.pos[i];
    const double floor_t = c.z() - bed_.radius[i];
    if (floor_t <= kTouchTolerance || floor_t <= p_.delta) return false;
    const double z = c.z() - p_.delta;
    if (!(z > clear_[i] + kClearanceMargin)) return false;
    Moved(i, Vec3(c.x(), c.y(), z));
    return true;
  }

  // Sphere j has rolled: it may now be in the path of any sphere within
  // reach horizontally, not below j's centre by more than the level band,
  // and at most two cells above it (a certificate spans at most cell + delta
  // of height and ends above j's top): rows j's - 1 to j's + 3.
  void Rolled(int j) {
    clear_[j] = kUnknown;
    const Vec3 p = bed_.pos[j];
    const double rj = bed_.radius[j];
    const auto void_near = [&](int k, double x, double y, double z) {
      if (clear_[k] == kUnknown || z < p.z() - level_band_ - kClearanceMargin) return true;
      const double dx = x - p.x(), dy = y - p.y();
      const double reach = rj + bed_.radius[k] + kClearanceMargin;
      if (dx * dx + dy * dy < reach * reach) clear_[k] = kUnknown;
      return true;
    };
    cells_.ForEachNeighborOf(j, void_near);
    cells_.ForEachNear(Vec3(p.x(), p.y(), p.z() + 2 * cells_.cell_size()), void_near);
  }

  // Sphere i has moved: the spheres resting on it drop it and are unstable.
  void Moved(int i, Vec3 to) {
    to.x() = Container::WrapNear(to.x(), bed_.container.width);
    to.y() = Container::WrapNear(to.y(), bed_.container.depth);
    bed_.pos[i] = to;
    cells_.Move(i, to);
    for (int j : dependents_[i]) {
      RemoveSlot(j, i);
      MakeUnstable(j);
    }
    dependents_[i].clear();
  }
  // Removes body b from i's slots, keeping the filled slots first.
  void RemoveSlot(int i, int b) {
    auto& s = sup_.of[i];
    int k = 0;
    for (int m = 0; m < 3; ++m) {
      if (s[m] != b) s[k++] = s[m];
    }
    for (; k < 3; ++k) s[k] = kNone;
  }
  void AddSupport(int i, int body) {
    sup_.of[i][Count(i)] = body;
    dependents_[body].push_back(i);
  }
  void DropSupport(int i, int slot) {
    const int body = sup_.of[i][slot];
    RemoveSlot(i, body);
    auto& d = dependents_[body];
    auto it = std::find(d.begin(), d.end(), i);
    if (it != d.end()) {
      *it = d.back();
      d.pop_back();
    }
  }
  void OnFloor(int i) {
    while (Count(i) > 0) DropSupport(i, 0);
    sup_.SetFloor(i);
    unstable_.Erase(i);
  }

  void Fall(int i) {
    ++st_.falls;
    if (FreeFall(i)) return;
    GatherFallObstacles(i);
    const MoveResult f = drop_and_roll::Fall(BallOf(i), p_.delta, scratch_, bed_.container);
    if (f.center != bed_.pos[i]) Moved(i, f.center);
    if (f.hit.kind == HitKind::kFloor) {
      OnFloor(i);
    } else if (f.hit.kind == HitKind::kSphere) {
      AddSupport(i, f.hit.id);
    }
  }

  void RollOne(int i, RandomStream& rng) {
    ++st_.rolls;
    const Ball s = BallOf(sup_.of[i][0]);
    const Vec3& c = bed_.pos[i];
    const Vec3 u = c - NearestImage(s.c, c, bed_.container);
    double azimuth = 0;
    if (std::hypot(u.x(), u.y()) <= kTouchTolerance) {
      azimuth = 2 * std::numbers::pi * rng.Uniform32();  // never a fixed side
    }
    GatherObstacles(i);
    const MoveResult r = RollOnOne(BallOf(i), s, azimuth, p_.delta, scratch_, bed_.container);
    if (r.center != c) {
      Moved(i, r.center);
      Rolled(i);
    }
    if (r.lost_support) {
      DropSupport(i, 0);
    } else if (r.hit.kind == HitKind::kFloor) {
      OnFloor(i);
    } else if (r.hit.kind == HitKind::kSphere) {
      AddSupport(i, r.hit.id);
    }
  }

  void RollTwo(int i, RandomStream& rng) {
    const Ball me = BallOf(i), s1 = BallOf(sup_.of[i][0]), s2 = BallOf(sup_.of[i][1]);
    const GrooveMotion how = ChooseGrooveMotion(me, s1, s2, bed_.container);
    if (how != GrooveMotion::kGroove) {
      DropSupport(i, how == GrooveMotion::kReleaseFirst ? 0 : 1);
      RollOne(i, rng);
      return;
    }
    ++st_.grooves;
    const bool flip = rng.Below(2) == 1;
    GatherObstacles(i);
    const MoveResult r = RollInGroove(me, s1, s2, flip, p_.delta, scratch_, bed_.container);
    if (r.center != me.c) {
      Moved(i, r.center);
      Rolled(i);
    }
    if (r.hit.kind == HitKind::kFloor) {
      OnFloor(i);
    } else if (r.hit.kind == HitKind::kSphere) {
      const Vec3& c = bed_.pos[i];
      const std::array<Ball, 3> three{s1, s2, BallOf(r.hit.id)};
      if (IsStableOnThree(c, me.r, three, bed_.container)) {
        AddSupport(i, r.hit.id);
        unstable_.Erase(i);
        return;
      }
      DropSupport(i, SupportToDrop(c, me.r, three, 2, bed_.container));
      AddSupport(i, r.hit.id);
    } else if (r.released >= 0) {
      DropSupport(i, r.released);
    }
  }

  // Steps of zero length in a row after which a sphere of order 2 yields
  // its turn. A release followed by a new contact is two; a stuck sphere
  // repeats them forever.
  static constexpr int kIdleTurn = 16;
  // A certificate no fall may rely on (unknown, or voided).
  static constexpr double kUnknown = HUGE_VAL;
  // Slack on both sides of a certificate, in d (pd_deposition.cc).
  static constexpr double kClearanceMargin = 1e-9;
  // Relative slack on a squared contact distance: a pair this close to
  // grazing is treated as touching by the certificates.
  static constexpr double kReachSlack = 1e-9;

  Bed& bed_;
  Supports& sup_;
  const DrParams& p_;
  const double rmax_ = *std::max_element(bed_.radius.begin(), bed_.radius.end());
  // A sphere above i's centre by at most this much, in its path, voids i's
  // certificate: Fall treats it as level (kTangentTolerance reach).
  const double level_band_ = 4 * kTangentTolerance * rmax_ + kClearanceMargin;
  CellList cells_;
  UnstableSet unstable_;
  std::vector<std::vector<int>> dependents_;  // dependents_[j]: spheres with j as a support
  std::vector<Ball> scratch_;
  // clear_[i]: sphere i, without support, meets nothing falling as long as
  // its centre stays above this height (kUnknown: not known). Valid while i
  // has only fallen since it was set: straight falls only leave room below
  // others, and a roll voids what it may spoil (Rolled).
  std::vector<double> clear_;
  // kSequential: unstable spheres by height when queued, lowest first (ties
  // by index), so the order is a function of the state alone.
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue_;
  DrStats st_;
};

}  // namespace

DrStats DrDeposit(Bed& bed, Supports& supports, const DrParams& params, RandomStream& rng,
                  const DrMoveHook& hook) {
  if (bed.size() == 0) return {};
  Deposition d(bed, supports, params);
  return d.Run(rng, hook);
}

}  // namespace tapsim::sim::drop_and_roll
