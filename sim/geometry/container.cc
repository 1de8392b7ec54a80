#include "sim/geometry/container.h"

#include "absl/strings/str_cat.h"

namespace tapsim::sim {

absl::string_view BoundaryName(Boundary b) {
  switch (b) {
    case Boundary::kWalls:
      return "walls";
    case Boundary::kPeriodic:
      return "periodic";
    case Boundary::kSoftWalls:
      return "soft-walls";
  }
  return "walls";
}

absl::StatusOr<Boundary> ParseBoundary(absl::string_view name) {
  if (name == "walls") return Boundary::kWalls;
  if (name == "periodic") return Boundary::kPeriodic;
  if (name == "soft-walls") return Boundary::kSoftWalls;
  return absl::InvalidArgumentError(
      absl::StrCat("boundary: '", name, "' is not one of walls, periodic, soft-walls"));
}

}  // namespace tapsim::sim
