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
        dependents_(bed.size()) {
    cells_.Rebuild(bed_.pos);
    for (auto& d : dependents_) d.reserve(4);
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < 2; ++k) {
        if (IsParticleId(sup_.of[i][k])) dependents_[sup_.of[i][k]].push_back(i);
      }
      if (!sup_.IsStable(i)) unstable_.Insert(i);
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
  static double CellSize(const Bed& bed, double delta) {
    const double rmax =
        bed.radius.empty() ? 0.5 : *std::max_element(bed.radius.begin(), bed.radius.end());
    return 2 * rmax + delta;
  }

  Obstacle ObstacleOf(int j) const {
    return {bed_.pos[j].x(), bed_.pos[j].z(), bed_.radius[j], j};
  }

  void GatherObstacles(int i) {
    scratch_.clear();
    cells_.ForEachNeighborOf(i, [&](int j, double x, double, double z) {
      if (j != i) scratch_.push_back({x, z, bed_.radius[j], j});
      return true;
    });
  }

  // Disk i has moved: the disks resting on it drop it and are unstable again.
  void Moved(int i, const Vec3& to) {
    bed_.pos[i] = to;
    cells_.Move(i, to);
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
    }
    dependents_[i].clear();
  }

  void AddSupport(int i, int slot, int body) {
    sup_.of[i][slot] = body;
    if (IsParticleId(body)) dependents_[body].push_back(i);
  }
  void DropSupport(int i, int slot) {
    const int body = sup_.of[i][slot];
    sup_.of[i][slot] = kNone;
    if (!IsParticleId(body)) return;
    auto& d = dependents_[body];
    auto it = std::find(d.begin(), d.end(), i);
    if (it != d.end()) {
      *it = d.back();
      d.pop_back();
    }
  }
  void OnFloor(int i) {
    DropSupport(i, 0);
    DropSupport(i, 1);
    sup_.SetFloor(i);
    unstable_.Erase(i);
  }

  // What a fall can meet: disks in the rows at and below i's cell whose
  // centre is below i's and horizontally within contact distance (the
  // image nearest i's cell; FallContact takes the nearest image again).
  void GatherFallObstacles(int i) {
    scratch_.clear();
    const double cx = bed_.pos[i].x(), cz = bed_.pos[i].z(), ri = bed_.radius[i];
    const bool periodic = bed_.container.periodic_x();
    const double w = bed_.container.width;
    cells_.ForEachLowerNeighborOf(i, [&](int j, double x, double, double z) {
      if (z >= cz || j == i) return true;
      const double reach = ri + bed_.radius[j];
      const double dx = periodic ? Container::MinImage(x - cx, w) : x - cx;
      if (std::abs(dx) < reach) scratch_.push_back({x, z, bed_.radius[j], j});
      return true;
    });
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
    if (to != c) Moved(i, to);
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

  Bed& bed_;
  Supports& sup_;
  const PdParams& p_;
  const int n_;
  CellList cells_;
  UnstableSet unstable_;
  std::vector<std::vector<int>> dependents_;  // dependents_[j]: disks with j as a support
  std::vector<Obstacle> scratch_;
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
