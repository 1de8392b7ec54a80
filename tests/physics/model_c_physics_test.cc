// MODELS.md's checks for model C, at CI scale: whole taps of real beds, in 2D
// and 3D, through the TappingModel interface a sweep uses.
#include <cmath>
#include <numbers>

#include "gtest/gtest.h"
#include "sim/analysis/packing_fraction.h"
#include "sim/models/model_params.h"
#include "sim/models/monte_carlo/monte_carlo_model.h"
#include "sim/sweep/task_run.h"
#include "sim/testing/small_specs.h"

namespace tapsim::sim {
namespace {

SweepSpec Bed2D() {
  return SmallSweep(ModelKind::kC, {2, 8, 0, Boundary::kWalls}, 150, {0.5}, {}, 21);
}

SweepSpec Bed3D() {
  SweepSpec s = Bed2D();
  s.container = Container{3, 4.5, 4.5, Boundary::kPeriodic};
  s.particles = 120;
  return s;
}

double MinGap(const Bed& bed) {
  double gap = 1e300;
  for (int i = 0; i < bed.size(); ++i) {
    gap = std::min(gap, bed.pos[i].z() - bed.radius[i]);
    if (bed.container.has_side_walls()) {
      gap = std::min({gap, bed.pos[i].x() - bed.radius[i],
                      bed.container.width - bed.radius[i] - bed.pos[i].x()});
    }
    for (int j = i + 1; j < bed.size(); ++j) {
      const double dist = bed.container.Separation(bed.pos[i], bed.pos[j]).norm();
      gap = std::min(gap, dist - bed.radius[i] - bed.radius[j]);
    }
  }
  return gap;
}

// Every tap leaves a bed without overlaps, whose particles all stopped by
// the acceptance rule (not the cap), at a packing fraction in the range of a
// random loose packing and below close packing.
void CheckTaps(const SweepSpec& spec, double phi_lo, double phi_hi, double close_packing) {
  MonteCarloModel model(spec, 0);
  ASSERT_TRUE(model.Prepare().ok());
  for (uint32_t tap = 1; tap <= 4; ++tap) {
    ASSERT_TRUE(model.Tap(tap % 2 ? 1.25 : 5.0, tap).ok());
    EXPECT_FALSE(model.last_stats().capped);
    // The rule: fewer than k = ceil(threshold x window) accepted moves in
    // the window, for every particle.
    EXPECT_LT(model.last_stats().max_recent_accepted,
              std::ceil(Param(spec, "threshold") * Param(spec, "window") - 1e-9));
    EXPECT_GE(MinGap(model.bed()), 0.0);
    const Observation o = model.Observe();
    EXPECT_GT(o.phi, phi_lo) << "tap " << tap;
    EXPECT_LT(o.phi, phi_hi) << "tap " << tap;
    EXPECT_LT(o.phi, close_packing);
    EXPECT_LT(o.phi_half, close_packing);
    EXPECT_GT(o.bed_height, 2.0);
    EXPECT_LT(o.cm_height, o.bed_height);
  }
}

TEST(ModelCPhysicsTest, DisksSettleIntoALoosePackingWithoutOverlap) {
  CheckTaps(Bed2D(), 0.70, 0.86, std::numbers::pi / (2 * std::sqrt(3.0)));
}

TEST(ModelCPhysicsTest, SpheresSettleIntoALoosePackingWithoutOverlap) {
  CheckTaps(Bed3D(), 0.45, 0.64, std::numbers::pi / (3 * std::sqrt(2.0)));
}

// The robust top ignores a particle left high "in the air"; the highest-top
// rule would not.
TEST(ModelCPhysicsTest, RobustTopIgnoresAStragglerAboveTheBed) {
  MonteCarloModel model(Bed2D(), 0);
  ASSERT_TRUE(model.Prepare().ok());
  Bed bed = model.bed();
  const double robust = BedHeight(bed, HeightRule::kRobustTop);
  bed.pos[0] = Vec3(4, 0, 60);
  EXPECT_NEAR(BedHeight(bed, HeightRule::kRobustTop), robust, 60.0 / 8 + 1e-9);
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kHighestTop), 60.5);
}

}  // namespace
}  // namespace tapsim::sim
