#include "sim/models/drop_and_roll/deposit_check_3d.h"

#include <array>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "sim/models/drop_and_roll/sphere_geometry.h"

namespace tapsim::sim::drop_and_roll {
namespace {

absl::Status Fault(int i, const auto&... what) {
  return absl::FailedPreconditionError(absl::StrCat("sphere ", i, ": ", what...));
}

}  // namespace

absl::Status CheckDeposit3D(const Bed& bed, const Supports& s, double tol) {
  if (bed.dim() != 3) return absl::InvalidArgumentError("CheckDeposit3D: a 3D bed only");
  if (s.size() != bed.size() || s.dim != 3) {
    return absl::InvalidArgumentError("CheckDeposit3D: supports do not match the bed");
  }
  if (absl::Status st = ValidateSupports(s); !st.ok()) return st;
  const Container& box = bed.container;
  for (int i = 0; i < bed.size(); ++i) {
    const Vec3& c = bed.pos[i];
    const double r = bed.radius[i];
    if (c.z() - r < -tol) return Fault(i, "below the floor (z = ", c.z(), ")");
    if (c.x() < 0 || c.x() >= box.width || c.y() < 0 || c.y() >= box.depth) {
      return Fault(i, "centre outside the periodic box (", c.x(), ", ", c.y(), ")");
    }
    const auto& slot = s.of[i];
    if (!s.IsStable(i)) return Fault(i, "unstable (supports ", slot[0], ", ", slot[1], ", ", slot[2], ")");
    if (s.OnFloor(i)) {
      if (std::abs(c.z() - r) > tol) return Fault(i, "on the floor but not touching it");
    } else {
      std::array<Ball, 3> three;
      for (int k = 0; k < 3; ++k) {
        const int b = slot[k];
        if (!IsParticleId(b)) return Fault(i, "support ", b, " is not a sphere");
        three[k] = {bed.pos[b], bed.radius[b], b};
        const double gap = Gap(c, r, three[k], box);
        if (std::abs(gap) > tol) return Fault(i, "support ", b, " does not touch it (gap ", gap, ")");
      }
      if (!IsStableOnThree(c, r, three, box)) {
        return Fault(i, "supports ", slot[0], ", ", slot[1], ", ", slot[2],
                     " do not hold it (the vertical misses their triangle)");
      }
    }
    for (int j = i + 1; j < bed.size(); ++j) {
      const double gap = Gap(c, r, {bed.pos[j], bed.radius[j], j}, box);
      if (gap < -tol) return Fault(i, "overlaps sphere ", j, " by ", -gap);
    }
  }
  return absl::OkStatus();
}

}  // namespace tapsim::sim::drop_and_roll
