// MODELS.md's checks for model B, at CI scale: whole taps of a real bed in
// the paper-B box (W = 13.4 d, hard walls) through the TappingModel interface
// a sweep uses, at the gentlest and the strongest taps of the paper's range.
#include <cmath>

#include "gtest/gtest.h"
#include "sim/models/pseudodynamics/deposit_check.h"
#include "sim/models/pseudodynamics/pseudodynamics_model.h"
#include "sim/sweep/presets.h"

namespace tapsim::sim {
namespace {

SweepSpec Bed(double epsilon, Boundary boundary) {
  SweepSpec s = *Preset("paper-B");
  s.particles = 300;
  s.container.boundary = boundary;
  s.intensities = {epsilon};
  s.seed = 31;
  return s;
}

// Every deposit is valid (two touching supports forming a stable pair, or
// the floor; no overlap beyond 1e-9), the packing fraction lies between a
// very loose random packing and the triangular lattice, and the arches are
// those of a 2D pseudodynamic packing: mean size between 2 and 3.5.
void CheckTaps(double epsilon, Boundary boundary) {
  PseudodynamicsModel model(Bed(epsilon, boundary), 0);
  ASSERT_TRUE(model.Prepare().ok());
  ASSERT_TRUE(pseudodynamics::CheckDeposit(model.bed(), *model.supports()).ok());
  for (uint32_t tap = 1; tap <= 4; ++tap) {
    ASSERT_TRUE(model.Tap(1 + epsilon * epsilon, tap).ok());
    const absl::Status valid = pseudodynamics::CheckDeposit(model.bed(), *model.supports());
    ASSERT_TRUE(valid.ok()) << "tap " << tap << ": " << valid;
    ASSERT_FALSE(model.last_stats().capped);
    const Observation o = model.Observe();
    EXPECT_GT(o.phi, 0.70) << "tap " << tap;
    EXPECT_LT(o.phi, M_PI / (2 * std::sqrt(3.0))) << "tap " << tap;
    EXPECT_GT(o.arches, 0);
    EXPECT_GE(o.mean_arch_size, 2);
    EXPECT_LT(o.mean_arch_size, 3.5);
    EXPECT_GT(o.in_arches, 0);
    EXPECT_LT(o.in_arches, 1);
  }
}

TEST(ModelBPhysicsTest, GentleTapsWithWalls) { CheckTaps(0.25, Boundary::kWalls); }
TEST(ModelBPhysicsTest, StrongTapsWithWalls) { CheckTaps(3, Boundary::kWalls); }
TEST(ModelBPhysicsTest, StrongTapsPeriodic) { CheckTaps(2, Boundary::kPeriodic); }

}  // namespace
}  // namespace tapsim::sim
