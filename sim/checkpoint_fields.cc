#include "sim/checkpoint_fields.h"

#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "sim/analysis/overlaps.h"

namespace tapsim::sim {

bool SameContainer(const Container& a, const Container& b) {
  return a.dim == b.dim && a.width == b.width && a.boundary == b.boundary &&
         (a.dim == 2 || a.depth == b.depth);
}

absl::Status CheckRestoredBed(const sim::Bed& bed, double max_overlap) {
  if (absl::Status st = CheckCoordinates(bed); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("checkpoint: ", st.message()));
  }
  const double slack = max_overlap;
  for (int i = 0; i < bed.size(); ++i) {
    const Vec3& p = bed.pos[i];
    const double r = bed.radius[i];
    const bool below_floor = p.z() - r < -slack;
    const bool outside_walls =
        bed.container.has_side_walls() && (p.x() - r < -slack || p.x() + r > bed.container.width + slack);
    if (below_floor || outside_walls) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "checkpoint: particle %d at (%g, %g, %g) is %s", i, p.x(), p.y(), p.z(),
          below_floor ? "below the floor" : "outside the side walls"));
    }
  }
  absl::StatusOr<std::optional<Overlap>> deep = FindDeepOverlap(bed, max_overlap);
  if (!deep.ok()) return absl::InvalidArgumentError(absl::StrCat("checkpoint: ", deep.status().message()));
  if (deep->has_value()) {
    const Overlap& x = **deep;
    return absl::InvalidArgumentError(absl::StrFormat(
        "checkpoint: particles %d and %d overlap by %g d; no deposit leaves more than %g",
        x.i, x.j, x.depth, max_overlap));
  }
  return absl::OkStatus();
}

}  // namespace tapsim::sim
