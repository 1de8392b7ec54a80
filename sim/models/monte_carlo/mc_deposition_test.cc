#include "sim/models/monte_carlo/mc_deposition.h"

#include <cmath>

#include "gtest/gtest.h"
#include "sim/models/initial_column.h"
#include "sim/models/monte_carlo/monte_carlo_model.h"

namespace tapsim::sim {
namespace {

// Overlap of particle i at p with the floor, a wall or any other particle.
bool Overlaps(const Bed& bed, int i, const Vec3& p) {
  const double r = bed.radius[i];
  if (p.z() < r) return true;
  if (bed.container.has_side_walls() && (p.x() < r || p.x() > bed.container.width - r)) return true;
  for (int j = 0; j < bed.size(); ++j) {
    if (j == i) continue;
    const double reach = r + bed.radius[j];
    if (bed.container.Separation(p, bed.pos[j]).squaredNorm() < reach * reach) return true;
  }
  return false;
}

Bed Column(const Container& c, int n, uint64_t seed) {
  RandomStream rng(seed, StreamId::kInitialPlacement, 0, 0);
  auto bed = PlaceDiluteColumn(c, n, 0.5, 0.2, rng);
  EXPECT_TRUE(bed.ok()) << bed.status();
  return *bed;
}

class McDepositionTest : public ::testing::TestWithParam<Container> {};

TEST_P(McDepositionTest, MovesNeverRiseNeverOverlapAndEveryParticleStops) {
  const Container c = GetParam();
  Bed bed = Column(c, 60, 11);
  for (int i = 0; i < bed.size(); ++i) ASSERT_FALSE(Overlaps(bed, i, bed.pos[i]));
  McParams params;
  int64_t checked = 0, wrapped = 0;
  McMoveHook hook = [&](int id, const Vec3& from, const Vec3& to) {
    ASSERT_LE(to.z(), from.z()) << "z increased";
    ASSERT_FALSE(Overlaps(bed, id, to)) << "accepted an overlapping move";
    if (c.periodic_x()) {
      ASSERT_GE(to.x(), 0.0);
      ASSERT_LT(to.x(), c.width);
      wrapped += std::abs(to.x() - from.x()) > c.width / 2;
    }
    ++checked;
  };
  for (int tap = 0; tap < 2; ++tap) {
    RandomStream rng(5, StreamId::kMonteCarloDeposition, 0, tap);
    if (tap > 0) ExpandHomogeneously(bed, 2.0);
    const McStats stats = McDeposit(bed, params, rng, hook);
    EXPECT_FALSE(stats.capped);
    EXPECT_GE(stats.sweeps, params.window);
    EXPECT_LT(stats.max_recent_accepted, params.threshold * params.window);
    EXPECT_EQ(stats.trials, stats.sweeps * bed.size());
  }
  EXPECT_GT(checked, 1000);
  if (c.periodic_x()) {
    EXPECT_GT(wrapped, 0) << "no move crossed the periodic boundary";
  }
  for (int i = 0; i < bed.size(); ++i) EXPECT_FALSE(Overlaps(bed, i, bed.pos[i]));
}

INSTANTIATE_TEST_SUITE_P(Containers, McDepositionTest,
                         ::testing::Values(Container{2, 6.0, 0, Boundary::kWalls},
                                           Container{2, 6.0, 0, Boundary::kPeriodic},
                                           Container{3, 4.0, 4.0, Boundary::kPeriodic}),
                         [](const ::testing::TestParamInfo<Container>& p) {
                           return std::string(p.param.dim == 2 ? "disks_" : "spheres_") +
                                  (p.param.periodic_x() ? "periodic" : "walls");
                         });

TEST(McDepositionTest, CapIsReportedNotHidden) {
  Bed bed = Column(Container{2, 6.0, 0, Boundary::kWalls}, 60, 3);
  McParams params;
  params.max_sweeps = 50;
  RandomStream rng(1, StreamId::kMonteCarloDeposition, 0, 0);
  const McStats stats = McDeposit(bed, params, rng);
  EXPECT_TRUE(stats.capped);
  EXPECT_EQ(stats.sweeps, 50);
}

TEST(McDepositionTest, SameSeedSameBedBitForBit) {
  const Container c{3, 4.0, 4.0, Boundary::kPeriodic};
  Bed a = Column(c, 40, 8), b = Column(c, 40, 8);
  RandomStream ra(9, StreamId::kMonteCarloDeposition, 2, 1),
      rb(9, StreamId::kMonteCarloDeposition, 2, 1);
  McDeposit(a, McParams{}, ra);
  McDeposit(b, McParams{}, rb);
  for (int i = 0; i < a.size(); ++i) EXPECT_EQ(a.pos[i], b.pos[i]);
  RandomStream rc(10, StreamId::kMonteCarloDeposition, 2, 1);
  Bed c2 = Column(c, 40, 8);
  McDeposit(c2, McParams{}, rc);
  int differ = 0;
  for (int i = 0; i < a.size(); ++i) differ += a.pos[i] != c2.pos[i];
  EXPECT_GT(differ, 30);
}

TEST(McDepositionTest, ExpansionScalesHeightsOnly) {
  Bed bed = Column(Container{2, 6.0, 0, Boundary::kWalls}, 10, 4);
  Bed before = bed;
  ExpandHomogeneously(bed, 3.0);
  for (int i = 0; i < bed.size(); ++i) {
    EXPECT_EQ(bed.pos[i].x(), before.pos[i].x());
    EXPECT_DOUBLE_EQ(bed.pos[i].z(), 3.0 * before.pos[i].z());
  }
}

}  // namespace
}  // namespace tapsim::sim
