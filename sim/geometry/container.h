// The container a bed lives in. Units: particle diameter d = 1.
//
// 2D: a floor at z = 0 and either hard side walls at x = 0 and x = width, or
// periodic x of period width (soft walls are model D's walls, at the same
// places). 3D: a floor at z = 0, periodic in x (width) and y (depth).
// There is never a lid: nothing may assume a maximum height.
#ifndef TAPSIM_SIM_GEOMETRY_CONTAINER_H_
#define TAPSIM_SIM_GEOMETRY_CONTAINER_H_

#include <cmath>
#include <string>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim::sim {

enum class Boundary { kWalls, kPeriodic, kSoftWalls };

absl::string_view BoundaryName(Boundary b);
absl::StatusOr<Boundary> ParseBoundary(absl::string_view name);

struct Container {
  int dim = 2;          // 2 or 3
  double width = 10.0;  // x extent, in d
  double depth = 0.0;   // y extent, in d (3D only)
  Boundary boundary = Boundary::kWalls;

  bool periodic_x() const { return dim == 3 || boundary == Boundary::kPeriodic; }
  bool periodic_y() const { return dim == 3; }
  bool has_side_walls() const { return !periodic_x(); }

  // Cross-section of the container: width (2D, a length) or width*depth (3D, an area).
  double cross_section() const { return dim == 2 ? width : width * depth; }

  // b - a, with periodic axes at their minimum image.
  Eigen::Vector3d Separation(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    Eigen::Vector3d d = b - a;
    if (periodic_x()) d.x() = MinImage(d.x(), width);
    if (periodic_y()) d.y() = MinImage(d.y(), depth);
    return d;
  }
  // The minimum-image separation along a periodic axis of period `period`.
  static double MinImage(double delta, double period) {
    return delta - period * std::nearbyint(delta / period);
  }
  // Wraps a coordinate that is at most one period outside [0, period):
  // the cheap form for small moves.
  static double WrapNear(double v, double period) {
    if (v < 0)
      v += period;
    else if (v >= period)
      v -= period;
    return v >= 0 && v < period ? v : Wrap(v, period);
  }
  // Wraps a coordinate into [0, period).
  static double Wrap(double v, double period) {
    double w = v - period * std::floor(v / period);
    return w >= period ? w - period : w;
  }
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_GEOMETRY_CONTAINER_H_
