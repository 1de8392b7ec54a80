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
    head_[i] = (head_[i] + 1) % k_;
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

class Kernel {
 public:
  Kernel(Bed& bed, const McParams& p)
      : bed_(bed),
        p_(p),
        cells_(bed.container, CellSize(bed, p)),
        blocker_(bed.size(), -1),
        three_d_(bed.dim() == 3),
        walls_(bed.container.has_side_walls()) {
    cells_.Rebuild(bed.pos);
  }

  bool TryMove(int i, RandomStream& rng, const McMoveHook& hook) {
    const Vec3 p = bed_.pos[i];
    const double r = bed_.radius[i];
    const double dx = (2.0 * rng.Uniform32() - 1.0) * p_.step_xy;
    const double dy = three_d_ ? (2.0 * rng.Uniform32() - 1.0) * p_.step_xy : 0.0;
    const double dz = -rng.Uniform32() * p_.step_z;
    const double qx = p.x() + dx, qy = p.y() + dy, qz = p.z() + dz;
    if (qz < r) return false;  // floor
    if (walls_ && (qx < r || qx > bed_.container.width - r)) return false;
    if (blocker_[i] >= 0 && Blocks(blocker_[i], qx, qy, qz, r)) return false;
    const bool free = cells_.ForEachNeighborOf(i, [&](int j, double x, double y, double z) {
      if (j == i) return true;
      const double ex = x - qx, ez = z - qz;
      const double reach = r + bed_.radius[j];
      if (std::abs(ex) >= reach || std::abs(ez) >= reach) return true;
      const double ey = y - qy;
      if (ex * ex + ey * ey + ez * ez >= reach * reach) return true;
      blocker_[i] = j;
      return false;
    });
    if (!free) return false;
    Vec3 q(qx, qy, qz);
    if (bed_.container.periodic_x()) q.x() = Container::Wrap(qx, bed_.container.width);
    if (bed_.container.periodic_y()) q.y() = Container::Wrap(qy, bed_.container.depth);
    if (hook) hook(i, p, q);
    bed_.pos[i] = q;
    cells_.Move(i, q);
    return true;
  }

 private:
  static double CellSize(const Bed& bed, const McParams& p) {
    const double rmax = bed.radius.empty() ? 0.5 : *std::max_element(bed.radius.begin(), bed.radius.end());
    // A trial point may leave its cell by one step: widen the cells by that.
    return 2 * rmax + 2 * (p.step_xy + p.step_z);
  }

  bool Blocks(int j, double qx, double qy, double qz, double r) const {
    const Vec3& o = bed_.pos[j];
    double ex = o.x() - qx, ey = o.y() - qy;
    const double ez = o.z() - qz;
    if (bed_.container.periodic_x()) ex = Container::MinImage(ex, bed_.container.width);
    if (three_d_) ey = Container::MinImage(ey, bed_.container.depth);
    const double reach = r + bed_.radius[j];
    return ex * ex + ey * ey + ez * ez < reach * reach;
  }

  Bed& bed_;
  const McParams& p_;
  CellList cells_;
  std::vector<int> blocker_;
  bool three_d_, walls_;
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
