#include "sim/models/pseudodynamics/deposit_check.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "sim/models/pseudodynamics/contact_geometry.h"

namespace tapsim::sim::pseudodynamics {
namespace {

Support SupportOf(const Bed& bed, int i, int body) {
  switch (body) {
    case kFloor:
      return Support::Floor();
    case kLeftWall:
      return Support::LeftWall();
    case kRightWall:
      return Support::RightWall();
    default: {
      const Vec3& p = bed.pos[body];
      return Support::OnDisk(
          {NearestImageX(p.x(), bed.pos[i].x(), bed.container), p.z(), bed.radius[body], body});
    }
  }
}

absl::Status Fault(int i, const auto&... what) {
  return absl::FailedPreconditionError(absl::StrCat("disk ", i, ": ", what...));
}

}  // namespace

absl::Status CheckDeposit(const Bed& bed, const Supports& s, double tol) {
  if (bed.dim() != 2) return absl::InvalidArgumentError("CheckDeposit: a 2D bed only");
  if (s.size() != bed.size() || s.dim != 2) {
    return absl::InvalidArgumentError("CheckDeposit: supports do not match the bed");
  }
  if (absl::Status st = ValidateSupports(s); !st.ok()) return st;
  const Container& box = bed.container;
  for (int i = 0; i < bed.size(); ++i) {
    const Vec3& c = bed.pos[i];
    const double r = bed.radius[i];
    if (c.z() - r < -tol) return Fault(i, "below the floor (z = ", c.z(), ")");
    if (box.has_side_walls()) {
      if (c.x() - r < -tol) return Fault(i, "through the left wall (x = ", c.x(), ")");
      if (c.x() + r > box.width + tol) return Fault(i, "through the right wall (x = ", c.x(), ")");
    } else if (c.x() < 0 || c.x() >= box.width) {
      return Fault(i, "centre outside the periodic box (x = ", c.x(), ")");
    }
    if (!s.IsStable(i)) return Fault(i, "unstable (supports ", s.of[i][0], ", ", s.of[i][1], ")");
    if (s.OnFloor(i)) {
      if (std::abs(c.z() - r) > tol) return Fault(i, "on the floor but not touching it");
    } else {
      for (int k = 0; k < 2; ++k) {
        const int b = s.of[i][k];
        double gap = 0;
        if (IsParticleId(b)) {
          gap = ContactGap(c, r, SupportOf(bed, i, b).disk, box);
        } else if (b == kLeftWall) {
          gap = c.x() - r;
        } else if (b == kRightWall) {
          gap = box.width - r - c.x();
        } else {
          return Fault(i, "support ", b, " is not a disk or a wall");
        }
        if (std::abs(gap) > tol) return Fault(i, "support ", b, " does not touch it (gap ", gap, ")");
      }
      if (!IsStableOn(c, r, SupportOf(bed, i, s.of[i][0]), SupportOf(bed, i, s.of[i][1]), box)) {
        return Fault(i, "supports ", s.of[i][0], " and ", s.of[i][1], " are not a stable pair");
      }
    }
    for (int j = i + 1; j < bed.size(); ++j) {
      const Obstacle o{bed.pos[j].x(), bed.pos[j].z(), bed.radius[j], j};
      const double gap = ContactGap(c, r, o, box);
      if (gap < -tol) return Fault(i, "overlaps disk ", j, " by ", -gap);
    }
  }
  return absl::OkStatus();
}

}  // namespace tapsim::sim::pseudodynamics
