#include "server/run_limits.h"

#include "absl/strings/str_cat.h"

namespace tapsim::server {
namespace {

bool Over(int64_t value, int64_t limit) { return limit > 0 && value > limit; }

}  // namespace

absl::Status CheckRunLimits(const sim::SweepSpec& spec, const RunLimits& limits) {
  const int64_t points = sim::PointCount(spec);
  if (Over(points, limits.max_points)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "intensities: ", points, " points; this server takes at most ", limits.max_points,
        " per run (--max-points); split the sweep into several runs"));
  }
  const int64_t particles = spec.particles;
  if (Over(particles, limits.max_particles)) {
    return absl::InvalidArgumentError(absl::StrCat("particles: ", particles,
                                                   "; this server takes at most ",
                                                   limits.max_particles, " (--max-particles)"));
  }
  const int64_t taps = static_cast<int64_t>(spec.equilibrate) + spec.average;
  if (Over(taps, limits.max_taps)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "average: equilibrate + average = ", spec.equilibrate, " + ", spec.average, " = ", taps,
        " taps per point; this server takes at most ", limits.max_taps, " (--max-taps)"));
  }
  // Each factor is at most sim's ceiling (1e6 particles, 2e8 taps, and the
  // points of a message), so the product fits in a double exactly enough and
  // is compared as one: no int64 overflow.
  const double work =
      static_cast<double>(particles) * static_cast<double>(taps) * static_cast<double>(points);
  if (limits.max_work > 0 && work > static_cast<double>(limits.max_work)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "spec: particles x taps per point x points = ", particles, " x ", taps, " x ", points,
        " = ", work, " particle-taps; this server takes at most ", limits.max_work,
        " per run (--max-work); use fewer points, taps or particles, or split the sweep"));
  }
  return absl::OkStatus();
}

}  // namespace tapsim::server
