// MODELS.md's checks for model A, at CI scale: whole taps of a real bed in a
// 5 x 5 periodic box (the paper's 7 x 7 cross-section scaled down, ~12 layers
// deep like paper-A's 1000 spheres in 7 x 7 would be ~20) through the
// TappingModel interface a sweep uses, at a gentle and a strong tap.
#include <cmath>

#include "gtest/gtest.h"
#include "sim/models/drop_and_roll/deposit_check_3d.h"
#include "sim/models/drop_and_roll/hybrid_model.h"
#include "sim/sweep/presets.h"

namespace tapsim::sim {
namespace {

SweepSpec Bed(double epsilon) {
  SweepSpec s = *Preset("paper-A");
  s.particles = 300;
  s.container.width = 5;
  s.container.depth = 5;
  s.intensities = {epsilon};
  s.seed = 31;
  return s;
}

// Every deposit is valid (three touching supports holding the sphere, or the
// floor; no overlap beyond 1e-9), the packing fraction lies between a very
// loose random packing (0.5) and random close packing (0.64), and there are
// arches of at least two spheres.
void CheckTaps(double epsilon) {
  HybridModel model(Bed(epsilon), 0);
  ASSERT_TRUE(model.Prepare().ok());
  ASSERT_TRUE(drop_and_roll::CheckDeposit3D(model.bed(), *model.supports()).ok());
  for (uint32_t tap = 1; tap <= 3; ++tap) {
    ASSERT_TRUE(model.Tap(1 + epsilon * epsilon, tap).ok());
    const absl::Status valid = drop_and_roll::CheckDeposit3D(model.bed(), *model.supports());
    ASSERT_TRUE(valid.ok()) << "tap " << tap << ": " << valid;
    ASSERT_FALSE(model.last_stats().capped);
    const Observation o = model.Observe();
    EXPECT_GT(o.phi, 0.50) << "tap " << tap;
    EXPECT_LT(o.phi, 0.64) << "tap " << tap;
    EXPECT_GT(o.arches, 0);
    EXPECT_GE(o.mean_arch_size, 2);
    EXPECT_GT(o.in_arches, 0);
    EXPECT_LT(o.in_arches, 1);
  }
}

TEST(ModelAPhysicsTest, GentleTaps) { CheckTaps(0.5); }
TEST(ModelAPhysicsTest, StrongTaps) { CheckTaps(3); }

}  // namespace
}  // namespace tapsim::sim
