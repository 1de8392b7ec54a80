#include "sim/analysis/overlaps.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "sim/spatial/cell_list.h"

namespace tapsim::sim {

namespace {

bool Inside(double v) { return std::isfinite(v) && std::abs(v) <= kMaxCoordinate; }

}  // namespace

int FirstBadCoordinate(const Bed& bed) {
  for (int i = 0; i < bed.size(); ++i) {
    const Vec3& p = bed.pos[i];
    const double r = bed.radius[i];
    if (!Inside(p.x()) || !Inside(p.y()) || !Inside(p.z()) || !Inside(r) || !(r > 0)) return i;
  }
  return -1;
}

absl::Status CheckCoordinates(const Bed& bed) {
  const int i = FirstBadCoordinate(bed);
  if (i < 0) return absl::OkStatus();
  const Vec3& p = bed.pos[i];
  return absl::InvalidArgumentError(absl::StrCat(
      "particle ", i, " at (", p.x(), ", ", p.y(), ", ", p.z(), ") radius ", bed.radius[i],
      ": coordinates must be finite and within +-", kMaxCoordinate, " d, the radius positive"));
}

absl::StatusOr<std::optional<Overlap>> FindDeepOverlap(const Bed& bed, double max_relative) {
  if (bed.size() < 2) return std::nullopt;
  const double r_max = *std::max_element(bed.radius.begin(), bed.radius.end());
  CellList cells(bed.container, 2 * r_max);
  cells.Rebuild(bed.pos);
  // Each pair is met from both ends; every entry scanned counts.
  const int64_t budget = 2 * kPairTestsPerParticle * bed.size();
  int64_t tests = 0;
  std::optional<Overlap> found;
  for (int i = 0; i < bed.size() && !found && tests <= budget; ++i) {
    cells.ForEachNeighborOf(i, [&](int j, double, double, double) {
      if (++tests > budget) return false;
      if (j <= i) return true;
      const double gap = bed.container.Separation(bed.pos[i], bed.pos[j]).norm();
      const double depth = bed.radius[i] + bed.radius[j] - gap;
      const double relative = depth / (2 * std::min(bed.radius[i], bed.radius[j]));
      if (relative <= max_relative) return true;
      found = Overlap{i, j, depth, relative};
      return false;
    });
  }
  if (!found && tests > budget) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "more than ", kPairTestsPerParticle,
        " neighbours per particle within two radii: too crowded to check for overlaps "
        "(radii that differ by a factor of ten or more?)"));
  }
  return found;
}

}  // namespace tapsim::sim
