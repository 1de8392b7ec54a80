#include "sim/models/monte_carlo/mc_deposition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "sim/spatial/cell_list.h"

namespace tapsim::sim {
namespace {

// Per-particle record of the sweeps of its last k accepted moves (k =
// ceil(threshold * window)): a particle is still moving while the oldest of
// them lies inside the window. The newest such "oldest" over all particles
// tells when every particle has stopped, in O(1) per sweep.
class AcceptanceWindow {
 public:
  AcceptanceWindow(int n, const McParams& p)
      : k_(std::max(1, static_cast<int>(std::ceil(p.threshold * p.window - 1e-9)))),
        window_(p.window),
        ring_(static_cast<size_t>(n) * k_, kNever),
        head_(n, 0) {}

  void Accept(int i, int64_t sweep) {
    int64_t* ring = &ring_[static_cast<size_t>(i) * k_];
    ring[head_[i]] = sweep;
    head_[i] = head_[i] + 1 == k_ ? 0 : head_[i] + 1;
    latest_kth_ = std::max(latest_kth_, ring[head_[i]]);  // oldest of the last k
  }
  // After sweep `sweep` has finished: has every particle fewer than k
  // acceptances in the last `window` sweeps?
  bool AllStopped(int64_t sweep) const {
    return sweep + 1 >= window_ && latest_kth_ <= sweep - window_;
  }
  int MaxRecent(int64_t sweep) const {
    int best = 0;
    for (size_t i = 0; i < head_.size(); ++i) {
      int c = 0;
      for (int j = 0; j < k_; ++j) c += ring_[i * k_ + j] > sweep - window_;
      best = std::max(best, c);
    }
    return best;
  }

 private:
  static constexpr int64_t kNever = std::numeric_limits<int64_t>::min() / 2;
  int k_;
  int64_t window_;
  std::vector<int64_t> ring_;
  std::vector<int> head_;
  int64_t latest_kth_ = kNever;
};

// Trial moves are tested against a Verlet list: for each particle, the
// particles (with every image) that were within contact + kSkin when the
// list was built. While every particle stays within kSkin / 2 of where it
// was at the build, no particle outside a list can be touched, so the list
// test is exact; a trial position farther than that from its build position
// rebuilds the lists first. In a freshly expanded bed the lists are nearly
// empty, in a settled one they hold the cage. Acceptance is decided by exact
// geometry either way, so the skin changes speed, never results.
class Kernel {
 public:
  Kernel(Bed& bed, const McParams& p)
      : bed_(bed),
        p_(p),
        n_(bed.size()),
        rmax_(*std::max_element(bed.radius.begin(), bed.radius.end())),
        three_d_(bed.dim() == 3),
        walls_(bed.container.has_side_walls()),
        periodic_x_(bed.container.periodic_x()),
        width_(bed.container.width),
        depth_(bed.container.depth),
        // A box narrower than two list ranges may hold two images of one
        // neighbour in range: test all three images there.
        narrow_(width_ < 2 * (2 * rmax_ + kSkin) || (three_d_ && depth_ < 2 * (2 * rmax_ + kSkin))),
        ref_(n_),
        start_(n_ + 1),
        blocker_(2 * n_, -1),
        seen_(n_, -1) {
    Rebuild();
  }

  bool TryMove(int i, RandomStream& rng, const McMoveHook& hook) {
    const Vec3 p = bed_.pos[i];
    const double r = bed_.radius[i];
    const double dx = (2.0 * rng.Uniform32() - 1.0) * p_.step_xy;
    const double dy = three_d_ ? (2.0 * rng.Uniform32() - 1.0) * p_.step_xy : 0.0;
    const double dz = -rng.Uniform32() * p_.step_z;
    const double qx = p.x() + dx, qy = p.y() + dy, qz = p.z() + dz;
    if (qz < r) return false;  // floor
    if (walls_ && (qx < r || qx > width_ - r)) return false;
    // A caged particle is blocked by the same one or two neighbours, move
    // after move: try them before the rest of its list.
    int* blockers = &blocker_[2 * i];
    if (blockers[0] >= 0 && Blocks(blockers[0], qx, qy, qz, r)) return false;
    if (blockers[1] >= 0 && Blocks(blockers[1], qx, qy, qz, r)) {
      std::swap(blockers[0], blockers[1]);
      return false;
    }
    // The blocker tests above are exact on their own; the list needs every
    // particle within half a skin of where the lists were built.
    if (Drift2(i, qx, qy, qz) > 0.25 * kSkin * kSkin) Rebuild();
    for (int k = start_[i]; k < start_[i + 1]; ++k) {
      const int j = list_[k];
      if (j == blockers[0] || j == blockers[1] || !Blocks(j, qx, qy, qz, r)) continue;
      blockers[1] = blockers[0];
      blockers[0] = j;
      return false;
    }
    Vec3 q(qx, qy, qz);
    if (periodic_x_) q.x() = Container::WrapNear(qx, width_);
    if (three_d_) q.y() = Container::WrapNear(qy, depth_);
    if (hook) hook(i, p, q);
    bed_.pos[i] = q;
    return true;
  }

 private:
  static constexpr double kSkin = 0.3;  // in d

  double MinImageX(double e) const {
    if (!periodic_x_) return e;
    return e > 0.5 * width_ ? e - width_ : (e < -0.5 * width_ ? e + width_ : e);
  }
  double MinImageY(double e) const {
    return e > 0.5 * depth_ ? e - depth_ : (e < -0.5 * depth_ ? e + depth_ : e);
  }

  double Drift2(int i, double qx, double qy, double qz) const {
    const double ex = MinImageX(qx - ref_[i].x());
    const double ey = three_d_ ? MinImageY(qy - ref_[i].y()) : 0.0;
    const double ez = qz - ref_[i].z();
    return ex * ex + ey * ey + ez * ez;
  }

  // Does particle j (any image) overlap a particle of radius r at q?
  bool Blocks(int j, double qx, double qy, double qz, double r) const {
    const Vec3& o = bed_.pos[j];
    const double reach = r + bed_.radius[j];
    const double ez = o.z() - qz;
    if (std::abs(ez) >= reach) return false;
    if (narrow_) return BlocksAnyImage(o, qx, qy, ez, reach);
    const double ex = MinImageX(o.x() - qx);
    if (std::abs(ex) >= reach) return false;
    const double ey = three_d_ ? MinImageY(o.y() - qy) : 0.0;
    return ex * ex + ey * ey + ez * ez < reach * reach;
  }

  bool BlocksAnyImage(const Vec3& o, double qx, double qy, double ez, double reach) const {
    const int kx = periodic_x_ ? 1 : 0, ky = three_d_ ? 1 : 0;
    for (int a = -kx; a <= kx; ++a) {
      for (int b = -ky; b <= ky; ++b) {
        const double ex = o.x() + a * width_ - qx, ey = three_d_ ? o.y() + b * depth_ - qy : 0.0;
        if (ex * ex + ey * ey + ez * ez < reach * reach) return true;
      }
    }
    return false;
  }

  void Rebuild() {
    CellList cells(bed_.container, 2 * rmax_ + kSkin);
    cells.Rebuild(bed_.pos);
    list_.clear();
    for (int i = 0; i < n_; ++i) {
      ++stamp_;
      start_[i] = static_cast<int>(list_.size());
      ref_[i] = bed_.pos[i];
      const Vec3& p = bed_.pos[i];
      cells.ForEachNeighborOf(i, [&](int j, double x, double y, double z) {
        const double range = bed_.radius[i] + bed_.radius[j] + kSkin;
        const double ex = x - p.x(), ey = y - p.y(), ez = z - p.z();
        if (j != i && seen_[j] != stamp_ && ex * ex + ey * ey + ez * ez < range * range) {
          seen_[j] = stamp_;  // a narrow box shows j at two images: list it once
          list_.push_back(j);
        }
        return true;
      });
    }
    start_[n_] = static_cast<int>(list_.size());
  }

  Bed& bed_;
  const McParams& p_;
  const int n_;
  const double rmax_;
  const bool three_d_, walls_, periodic_x_;
  const double width_, depth_;
  const bool narrow_;
  std::vector<Vec3> ref_;   // positions at the last build
  std::vector<int> start_;  // list of i: list_[start_[i] .. start_[i+1])
  std::vector<int> list_;
  std::vector<int> blocker_;   // the last two particles that blocked each one
  std::vector<int64_t> seen_;  // scratch for Rebuild: stamp_ of the list j is in
  int64_t stamp_ = 0;
};

}  // namespace

McStats McDeposit(Bed& bed, const McParams& params, RandomStream& rng, const McMoveHook& hook) {
  McStats stats;
  const int n = bed.size();
  if (n == 0) return stats;
  Kernel kernel(bed, params);
  AcceptanceWindow window(n, params);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  int64_t sweep = 0;
  for (; sweep < params.max_sweeps; ++sweep) {
    for (int k = n - 1; k > 0; --k) std::swap(order[k], order[rng.Below(k + 1)]);
    for (int i : order) {
      if (kernel.TryMove(i, rng, hook)) {
        window.Accept(i, sweep);
        ++stats.accepted;
      }
    }
    stats.trials += n;
    if (window.AllStopped(sweep)) {
      ++sweep;
      break;
    }
  }
  stats.sweeps = sweep;
  stats.capped = !window.AllStopped(sweep - 1);
  stats.max_recent_accepted = window.MaxRecent(sweep - 1);
  return stats;
}

}  // namespace tapsim::sim
