#include "sim/models/drop_and_roll/mc_compaction.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "sim/spatial/cell_list.h"

namespace tapsim::sim::drop_and_roll {

CompactionStats McCompact(Bed& bed, const CompactionParams& p, RandomStream& rng) {
  CompactionStats st;
  const int n = bed.size();
  if (n == 0 || p.sweeps <= 0 || p.step <= 0) return st;
  const double rmax = *std::max_element(bed.radius.begin(), bed.radius.end());
  // A trial centre lies within sqrt(3) step of the current one, so whatever
  // it can overlap is within 2 r_max + sqrt(3) step of a point of its cell.
  CellList cells(bed.container, 2 * rmax + 1.7321 * p.step);
  cells.Rebuild(bed.pos);
  const Container& box = bed.container;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (int s = 0; s < p.sweeps; ++s) {
    for (int k = n - 1; k > 0; --k) std::swap(order[k], order[rng.Below(k + 1)]);
    for (int i : order) {
      ++st.trials;
      const double r = bed.radius[i];
      const Vec3 from = bed.pos[i];
      const double qx = from.x() + (2.0 * rng.Uniform32() - 1.0) * p.step;
      const double qy = from.y() + (2.0 * rng.Uniform32() - 1.0) * p.step;
      const double qz = from.z() + (2.0 * rng.Uniform32() - 1.0) * p.step;
      if (qz < r) continue;
      const double dz = qz - from.z();
      if (dz > 0 && rng.Uniform32() >= std::exp(-dz / p.temperature)) continue;
      const bool blocked = !cells.ForEachNeighborOf(i, [&](int j, double x, double y, double z) {
        if (j == i) return true;
        const double ex = Container::MinImage(x - qx, box.width);
        const double ey = Container::MinImage(y - qy, box.depth);
        const double ez = z - qz, reach = r + bed.radius[j];
        return ex * ex + ey * ey + ez * ez >= reach * reach;
      });
      if (blocked) continue;
      const Vec3 q(Container::WrapNear(qx, box.width), Container::WrapNear(qy, box.depth), qz);
      bed.pos[i] = q;
      cells.Move(i, q);
      ++st.accepted;
    }
  }
  return st;
}

}  // namespace tapsim::sim::drop_and_roll
