#include "sim/models/granular_dynamics/restitution.h"

#include <utility>
#include <vector>

#include "absl/status/status.h"

namespace tapsim::sim::granular_dynamics {

absl::StatusOr<HeadOnCollision> CollideHeadOn(const DemParams& params, double approach_speed) {
  DemParams p = params;
  p.g = 0;
  absl::StatusOr<DemEngine> made =
      DemEngine::Create(p, 10.0, std::vector<double>{4.495, 5.505}, std::vector<double>{5.0, 5.0});
  if (!made.ok()) return made.status();
  DemEngine dem = *std::move(made);
  dem.SetVelocity(0, approach_speed / 2, 0, 0);
  dem.SetVelocity(1, -approach_speed / 2, 0, 0);
  const double v_in = dem.vx()[0] - dem.vx()[1];
  HeadOnCollision c;
  for (int s = 0; s < 100000; ++s) {
    dem.Step(dem.container_z(), 0.0);
    if (!dem.Contacts().empty()) {
      ++c.contact_steps;
    } else if (c.contact_steps > 0) {
      c.restitution = -(dem.vx()[0] - dem.vx()[1]) / v_in;
      return c;
    }
  }
  return absl::FailedPreconditionError(
      "head-on collision: the contact did not form and end within 100000 steps");
}

}  // namespace tapsim::sim::granular_dynamics
