#include "sim/models/pseudodynamics/pd_deposition.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "sim/models/pseudodynamics/contact_geometry.h"
#include "sim/models/unstable_set.h"
#include "sim/spatial/cell_list.h"

namespace tapsim::sim::pseudodynamics {
namespace {

class Deposition {
 public:
  Deposition(Bed& bed, Supports& sup, const PdParams& p)
      : bed_(bed),
        sup_(sup),
        p_(p),
        n_(bed.size()),
        cells_(bed.container, CellSize(bed, p.delta)),
        unstable_(bed.size()),
        dependents_(bed.size()),
        hot_(bed.size()) {
    cells_.Rebuild(bed_.pos);
    for (auto& d : dependents_) d.reserve(4);
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < 2; ++k) {
        if (IsParticleId(sup_.of[i][k])) dependents_[sup_.of[i][k]].push_back(i);
      }
      if (!sup_.IsStable(i)) unstable_.Insert(i);
    }
    for (int i = 0; i < n_; ++i) {
      hot_[i].z = bed_.pos[i].z();
      hot_[i].r = bed_.radius[i];
      hot_[i].row = cells_.RowOf(i);
      Sync(i);
    }
    scratch_.reserve(64);
  }

  PdStats Run(RandomStream& rng, const PdMoveHook& hook) {
    PdStats st;
    while (!unstable_.empty()) {
      if (st.moves >= p_.max_moves) {
        st.capped = true;
        break;
      }
      const int i = unstable_.at(static_cast<int>(rng.Below(static_cast<uint32_t>(unstable_.size()))));
      // The next pick is most often the one the next word gives in a set of
      // the same size: start loading its record now (a hint only).
      if (uint32_t w; rng.PeekU32(&w)) {
        const uint64_t k = (uint64_t{w} * static_cast<uint32_t>(unstable_.size())) >> 32;
        __builtin_prefetch(&hot_[unstable_.at(static_cast<int>(k))]);
      }
      if (!p_.scan_every_fall) {
        const double z0 = hot_[i].z;
        if (FreeFall(i)) {
          ++st.falls;
          ++st.moves;
          if (hot_[i].z == z0) ++st.zero_moves;
          if (hook) hook(i, Vec3(bed_.pos[i].x(), bed_.pos[i].y(), z0), bed_.pos[i]);
          continue;
        }
      }
      const Vec3 from = bed_.pos[i];
      if (sup_.of[i][0] == kNone) {
        Fall(i);
        ++st.falls;
      } else {
        Roll(i, rng);
        ++st.rolls;
      }
      ++st.moves;
      if (bed_.pos[i] == from) ++st.zero_moves;
      if (hook) hook(i, from, bed_.pos[i]);
    }
    return st;
  }

 private:
  static double MaxRadius(const Bed& bed) {
    return bed.radius.empty() ? 0.5 : *std::max_element(bed.radius.begin(), bed.radius.end());
  }
  static double CellSize(const Bed& bed, double delta) { return 2 * MaxRadius(bed) + delta; }

  Obstacle ObstacleOf(int j) const {
    return {bed_.pos[j].x(), bed_.pos[j].z(), bed_.radius[j], j};
  }

  void GatherObstacles(int i) {
    scratch_.clear();
    cells_.ForEachNeighborOf(i, [&](int j, double x, double, double) {
      if (j != i) scratch_.push_back({x, bed_.pos[j].z(), bed_.radius[j], j});
      return true;
    });
  }

  // Disk i has moved: the disks resting on it drop it and are unstable again.
  void Moved(int i, const Vec3& to) {
    bed_.pos[i] = to;
    cells_.Move(i, to);
    hot_[i].z = to.z();
    hot_[i].row = cells_.RowOf(i);
    Unsupport(i);
  }
  void Unsupport(int i) {
    for (int j : dependents_[i]) {
      auto& s = sup_.of[j];
      if (s[0] == i) {
        // Its other support, if a disk, becomes its first; a wall alone
        // supports nothing.
        s[0] = IsParticleId(s[1]) ? s[1] : kNone;
        s[1] = kNone;
      } else {
        s[1] = kNone;
      }
      unstable_.Insert(j);
      Sync(j);
    }
    dependents_[i].clear();
    Sync(i);
  }

  // Mirrors i's support record and dependents into its hot flags; called
  // after every change to either.
  void Sync(int i) {
    hot_[i].flags = (sup_.of[i][0] != kNone ? kSupported : 0) |
                    (dependents_[i].empty() ? 0 : kHasDependents);
  }

  void AddSupport(int i, int slot, int body) {
    sup_.of[i][slot] = body;
    Sync(i);
    if (IsParticleId(body)) {
      dependents_[body].push_back(i);
      Sync(body);
    }
  }
  void DropSupport(int i, int slot) {
    const int body = sup_.of[i][slot];
    sup_.of[i][slot] = kNone;
    Sync(i);
    if (!IsParticleId(body)) return;
    auto& d = dependents_[body];
    auto it = std::find(d.begin(), d.end(), i);
    if (it != d.end()) {
      *it = d.back();
      d.pop_back();
    }
    Sync(body);
  }
  void OnFloor(int i) {
    DropSupport(i, 0);
    DropSupport(i, 1);
    sup_.SetFloor(i);
    Sync(i);
    unstable_.Erase(i);
  }

  // What a fall can meet: disks in the rows at and below i's cell whose
  // centre is below i's and horizontally within contact distance (the
  // image nearest i's cell; FallContact takes the nearest image again).
  //
  // The same scan certifies how far i can fall without meeting anything,
  // hot_[i].clear (see FreeFall): the highest centre height at which a
  // vertical fall of i would touch one of them (q.z + sqrt(R^2 - dx^2)),
  // and no lower than the rows scanned can vouch for: a disk not scanned
  // lies below the lower row, (row - 1) * cell, so i's centre can come down
  // to 2 r_max above that without reaching it. A disk just above i's centre
  // and in its path (a grazing neighbour, which FallContact skips while it
  // is level) could come below it by a fall that skips i in turn: it voids
  // the certificate.
  void GatherFallObstacles(int i) {
    scratch_.clear();
    const double cx = bed_.pos[i].x(), cz = bed_.pos[i].z(), ri = bed_.radius[i];
    const bool periodic = bed_.container.periodic_x();
    const double w = bed_.container.width;
    double clear = (cells_.RowOf(i) - 1) * cells_.cell_size() + 2 * rmax_ + kClearanceMargin;
    // All three rows: the row above holds no obstacle (the list is the
    // lower rows' scan, in its order) but may hold a level neighbour.
    cells_.ForEachNeighborOf(i, [&](int j, double x, double, double) {
      if (j == i) return true;
      const double z = bed_.pos[j].z();
      const double reach = ri + bed_.radius[j];
      const double dx = periodic ? Container::MinImage(x - cx, w) : x - cx;
      const double adx = std::abs(dx);
      // Beside i whatever the rounding of dx (FallContact takes j's image
      // anew, and j sees i from its own side).
      if (adx >= reach * (1 + kReachSlack)) return true;
      // Grazing: i and j may each see the other beside them, to rounding,
      // so either may pass the other.
      const bool grazing = adx >= reach * (1 - kReachSlack);
      if (z >= cz) {
        if (z - cz <= level_band_ || grazing) clear = kUnknown;
        return true;
      }
      if (adx < reach) scratch_.push_back({x, z, bed_.radius[j], j});
      if (grazing || cz - z <= level_band_) {
        // i may pass j, in a fall that scans (i never passes j's level in a
        // free fall), which voids j's certificate.
        hot_[j].clear = kUnknown;
        clear = std::max(clear, z + level_band_);
      }
      clear = std::max(clear, z + std::sqrt(std::max(0.0, (reach - adx) * (reach + adx))));
      return true;
    });
    hot_[i].clear = clear;
  }

  // A fall that cannot meet anything: FallContact would move i down by the
  // whole delta, so do that without the scan. True when it did. Exactly
  // FallContact's arithmetic (the floor's tests and c.z - delta), so the
  // result is bit-identical.
  //
  // The cell list is told only when i leaves its cell's row: its copy of a
  // falling disk's height goes stale within the row, so every scan here
  // reads heights from the bed (the cells, hence the order of every scan,
  // are those the list would have).
  // Everything a free fall reads is in hot_[i], one cache line.
  bool FreeFall(int i) {
    Hot& h = hot_[i];
    if (h.flags & kSupported) return false;
    const double t_floor = h.z - h.r;
    if (t_floor <= kTouchTolerance || t_floor <= p_.delta) return false;
    const double z = h.z - p_.delta;
    if (!(z > h.clear + kClearanceMargin)) return false;
    h.z = z;
    bed_.pos[i].z() = z;
    if (!cells_.InRowFalling(h.row, z)) {
      cells_.Move(i, bed_.pos[i]);
      h.row = cells_.RowOf(i);
    }
    if (h.flags & kHasDependents) Unsupport(i);
    return true;
  }

  // Disk j has rolled to a new place: it may now be in the path of any disk
  // whose certificate reaches below j's top, i.e. a disk within reach
  // horizontally, not below j's centre by more than the level band, and at
  // most 2 cells above it (a certificate never spans more than cell + delta
  // of height, and ends above j's top). Those are in the rows from j's row
  // - 1 to j's row + 3.
  void Rolled(int j) {
    hot_[j].clear = kUnknown;
    const Vec3 p = bed_.pos[j];
    const double rj = bed_.radius[j];
    const bool periodic = bed_.container.periodic_x();
    const double w = bed_.container.width;
    const auto void_near = [&](int k, double x, double, double) {
      if (hot_[k].clear == kUnknown || hot_[k].z < p.z() - level_band_ - kClearanceMargin) {
        return true;
      }
      const double dx = periodic ? Container::MinImage(x - p.x(), w) : x - p.x();
      if (std::abs(dx) < rj + bed_.radius[k] + kClearanceMargin) hot_[k].clear = kUnknown;
      return true;
    };
    cells_.ForEachNeighborOf(j, void_near);
    cells_.ForEachNear(Vec3(p.x(), p.y(), p.z() + 2 * cells_.cell_size()), void_near);
  }

  void Fall(int i) {
    GatherFallObstacles(i);
    const FallResult f =
        FallContact({bed_.pos[i], bed_.radius[i], i}, p_.delta, scratch_, bed_.container);
    if (f.center != bed_.pos[i]) Moved(i, f.center);
    if (f.contact.kind == ContactKind::kFloor) {
      OnFloor(i);
    } else if (f.contact.kind == ContactKind::kDisk) {
      AddSupport(i, 0, f.contact.id);
    }
  }

  static int BodyOf(const Contact& c) {
    switch (c.kind) {
      case ContactKind::kDisk:
        return c.id;
      case ContactKind::kFloor:
        return kFloor;
      case ContactKind::kLeftWall:
        return kLeftWall;
      case ContactKind::kRightWall:
        return kRightWall;
      case ContactKind::kNone:
        break;
    }
    return kNone;
  }

  void Roll(int i, RandomStream& rng) {
    const int q = sup_.of[i][0];
    const Vec3 c = bed_.pos[i];
    Obstacle on = ObstacleOf(q);
    on.x = NearestImageX(on.x, c.x(), bed_.container);
    std::optional<RollDirection> dir = DescendingDirection(c, on, bed_.container);
    if (!dir) dir = rng.Below(2) == 0 ? RollDirection::kClockwise : RollDirection::kCounterClockwise;
    GatherObstacles(i);
    const RollResult r =
        RollContact({c, bed_.radius[i], i}, on, *dir, p_.delta, scratch_, bed_.container);
    Vec3 to = r.center;
    if (bed_.container.periodic_x()) to.x() = Container::WrapNear(to.x(), bed_.container.width);
    if (to != c) {
      Moved(i, to);
      Rolled(i);
    }
    if (r.lost_support) {
      DropSupport(i, 0);
      return;
    }
    if (r.contact.kind == ContactKind::kNone) return;
    if (r.contact.kind == ContactKind::kFloor) {
      OnFloor(i);
      return;
    }
    const Vec3& now = bed_.pos[i];
    const double ri = bed_.radius[i];
    const Support first = Support::OnDisk(on);
    Support second;
    if (r.contact.kind == ContactKind::kDisk) {
      Obstacle b = ObstacleOf(r.contact.id);
      b.x = NearestImageX(b.x, now.x(), bed_.container);
      second = Support::OnDisk(b);
    } else {
      second = r.contact.kind == ContactKind::kLeftWall ? Support::LeftWall() : Support::RightWall();
    }
    if (IsStableOn(now, ri, first, second, bed_.container)) {
      AddSupport(i, 1, BodyOf(r.contact));
      unstable_.Erase(i);
      return;
    }
    // Not a stable pair: the lower of the two contacts is the only support.
    // A wall's contact is level with the centre, never below a disk's.
    if (r.contact.kind == ContactKind::kDisk &&
        ContactPoint(now, ri, second, bed_.container).z() <
            ContactPoint(now, ri, first, bed_.container).z()) {
      DropSupport(i, 0);
      AddSupport(i, 0, r.contact.id);
    }
  }

  // A certificate no fall may rely on (unknown, or voided).
  static constexpr double kUnknown = HUGE_VAL;
  // Slack on both sides of a certificate, in d: far above the rounding of
  // the heights compared (a few 1e-14 at the heights of an expanded bed),
  // far below delta.
  static constexpr double kClearanceMargin = 1e-9;
  // Relative slack on a contact distance: a pair this close to grazing is
  // treated as touching by the certificates.
  static constexpr double kReachSlack = 1e-9;
  Bed& bed_;
  Supports& sup_;
  const PdParams& p_;
  const int n_;
  const double rmax_ = MaxRadius(bed_);
  // A disk above i's centre by at most this much, and in its path, voids i's
  // certificate: FallContact treats it as level (within kTangentTolerance R,
  // R <= 2 r_max) and may let either pass the other.
  const double level_band_ = 4 * kTangentTolerance * rmax_ + kClearanceMargin;
  CellList cells_;
  UnstableSet unstable_;
  std::vector<std::vector<int>> dependents_;  // dependents_[j]: disks with j as a support
  std::vector<Obstacle> scratch_;
  // What a pick of a falling disk reads, in one place. `clear`: the disk,
  // without support, may fall freely (meet nothing) as long as its centre
  // stays above this height; kUnknown if not known. Valid while the disk
  // has only fallen since it was set: a disk that falls straight down only
  // leaves room below others, and one that rolls voids the certificates it
  // may spoil (Rolled). `z` is bed_.pos[i].z(), `row` its cell's row.
  static constexpr int kSupported = 1, kHasDependents = 2;
  struct alignas(32) Hot {
    double z = 0;
    double clear = kUnknown;
    double r = 0;
    int32_t row = 0;
    int32_t flags = 0;
  };
  std::vector<Hot> hot_;
};

}  // namespace

PdStats PdDeposit(Bed& bed, Supports& supports, const PdParams& params, RandomStream& rng,
                  const PdMoveHook& hook) {
  if (bed.size() == 0) return {};
  Deposition d(bed, supports, params);
  return d.Run(rng, hook);
}

int64_t RandomDisplacements(Bed& bed, int sweeps, double range, RandomStream& rng) {
  const int n = bed.size();
  if (n == 0 || sweeps <= 0 || range <= 0) return 0;
  const double rmax = *std::max_element(bed.radius.begin(), bed.radius.end());
  // A trial centre is within range * sqrt(2) of the current one.
  CellList cells(bed.container, 2 * rmax + 1.5 * range);
  cells.Rebuild(bed.pos);
  const Container& box = bed.container;
  const bool walls = box.has_side_walls(), periodic = box.periodic_x();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  int64_t accepted = 0;
  for (int s = 0; s < sweeps; ++s) {
    for (int k = n - 1; k > 0; --k) std::swap(order[k], order[rng.Below(k + 1)]);
    for (int i : order) {
      const double r = bed.radius[i];
      const double qx = bed.pos[i].x() + (2.0 * rng.Uniform32() - 1.0) * range;
      const double qz = bed.pos[i].z() + (2.0 * rng.Uniform32() - 1.0) * range;
      if (qz < r) continue;
      if (walls && (qx < r || qx > box.width - r)) continue;
      const bool blocked = !cells.ForEachNeighborOf(i, [&](int j, double x, double, double z) {
        if (j == i) return true;
        const double dx = periodic ? Container::MinImage(x - qx, box.width) : x - qx;
        const double dz = z - qz, reach = r + bed.radius[j];
        return dx * dx + dz * dz >= reach * reach;
      });
      if (blocked) continue;
      Vec3 q(qx, 0.0, qz);
      if (periodic) q.x() = Container::WrapNear(qx, box.width);
      bed.pos[i] = q;
      cells.Move(i, q);
      ++accepted;
    }
  }
  return accepted;
}

void Expand(Bed& bed, double expansion, ExpansionLaw law) {
  if (law == ExpansionLaw::kHomogeneous) {
    for (auto& p : bed.pos) p.z() *= expansion;
    return;
  }
  double top = 0;
  for (const auto& p : bed.pos) top = std::max(top, p.z());
  if (top <= 0) return;
  const double k = (expansion - 1.0) / top;
  for (auto& p : bed.pos) p.z() += k * p.z() * p.z();
}

}  // namespace tapsim::sim::pseudodynamics
