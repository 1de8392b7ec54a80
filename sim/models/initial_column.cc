#include "sim/models/initial_column.h"

#include <cmath>
#include <numbers>

#include "sim/spatial/cell_list.h"

namespace tapsim::sim {

absl::StatusOr<Bed> PlaceDiluteColumn(const Container& container, int n, double radius,
                                      double column_phi, RandomStream& rng) {
  constexpr int kMaxTriesPerParticle = 100000;
  const double d = 2 * radius;
  const double measure = container.dim == 2
                             ? std::numbers::pi * radius * radius
                             : 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  const double height = n * measure / (container.cross_section() * column_phi);
  const bool walls = container.has_side_walls();
  const double x_lo = walls ? radius : 0.0;
  const double x_span = walls ? container.width - d : container.width;

  Bed bed;
  bed.container = container;
  bed.pos.reserve(n);
  bed.radius.assign(n, radius);
  CellList cells(container, d);
  for (int i = 0; i < n; ++i) {
    for (int tries = 0;; ++tries) {
      if (tries == kMaxTriesPerParticle) {
        return absl::ResourceExhaustedError(
            "initial column: could not place particles without overlap");
      }
      Vec3 p(x_lo + x_span * rng.Uniform(),
             container.dim == 3 ? container.depth * rng.Uniform() : 0.0,
             radius + 1e-6 + height * rng.Uniform());
      const bool free = cells.ForEachNear(p, [&](int, double x, double y, double z) {
        const double dx = x - p.x(), dy = y - p.y(), dz = z - p.z();
        return dx * dx + dy * dy + dz * dz >= d * d;
      });
      if (free) {
        bed.pos.push_back(p);
        cells.Insert(p);
        break;
      }
    }
  }
  return bed;
}

}  // namespace tapsim::sim
