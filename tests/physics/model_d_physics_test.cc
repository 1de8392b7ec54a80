// MODELS.md's checks for model D at CI scale, on whole taps of a real bed in
// the paper-D box (W = 12.39 d, soft walls) through the TappingModel
// interface a sweep uses, at a gentle and a strong Gamma. (The two-body
// checks, restitution, contact time and the overlap of a disk at rest, are
// the engine's unit tests in sim/models/granular_dynamics/dem_test.cc.)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include "gtest/gtest.h"
#include "sim/models/granular_dynamics/granular_dynamics_model.h"
#include "sim/sweep/presets.h"

namespace tapsim::sim {
namespace {

using granular_dynamics::DemContact;

constexpr int kDisks = 200;

SweepSpec Bed() {
  SweepSpec s = *Preset("paper-D");
  s.particles = kDisks;
  s.seed = 17;
  return s;
}

// The bed is at rest, its overlaps are those of soft disks under their own
// weight, every recorded support is a current contact, and the arches are
// those of a 2D packing: some always (the paper: they never vanish in model
// D), mean size between 2 and 3.5, from history and from the geometric rule.
void CheckRestingBed(const GranularDynamicsModel& m, const char* when) {
  SCOPED_TRACE(when);
  const Observation o = m.Observe();
  EXPECT_FALSE(o.capped);
  EXPECT_LT(m.dem().KineticEnergy() / kDisks, 1e-6);
  EXPECT_EQ(m.dem().container_z(), 0.0);
  EXPECT_GT(o.phi, 0.70);
  EXPECT_LT(o.phi, M_PI / (2 * std::sqrt(3.0)));

  // A bottom disk carries at most the whole bed: overlap <= N m g / k_n.
  std::set<std::pair<int, int>> touching;
  double max_overlap = 0;
  for (const DemContact& c : m.dem().Contacts()) {
    max_overlap = std::max(max_overlap, c.overlap);
    EXPECT_GT(c.overlap, 0);
    touching.insert({c.i, c.j});
  }
  EXPECT_LT(max_overlap, kDisks / 1e5);

  const Supports& s = *m.supports();
  ASSERT_TRUE(ValidateSupports(s).ok());
  int stable = 0;
  for (int i = 0; i < s.size(); ++i) {
    stable += s.IsStable(i);
    if (!s.IsStable(i) || s.OnFloor(i)) continue;
    for (int k = 0; k < 2; ++k) {
      const int j = s.of[i][k];
      // Walls are DemWall ids in the contact list; disks are ordered pairs.
      const bool found = j == kLeftWall    ? touching.count({i, granular_dynamics::kLeftWall}) > 0
                         : j == kRightWall ? touching.count({i, granular_dynamics::kRightWall}) > 0
                                           : touching.count({std::min(i, j), std::max(i, j)}) > 0;
      EXPECT_TRUE(found) << "disk " << i << " support " << j << " is not a contact";
    }
  }
  // Rattlers and disks held by friction on a one-sided pair have no pair.
  EXPECT_GT(stable, kDisks * 8 / 10);

  EXPECT_TRUE(o.has_arches);
  EXPECT_GT(o.arches, 0);
  EXPECT_GE(o.mean_arch_size, 2);
  EXPECT_LT(o.mean_arch_size, 3.5);
  EXPECT_GT(o.in_arches, 0);
  EXPECT_LT(o.in_arches, 1);
  ASSERT_TRUE(ValidateSupports(m.geometric_supports()).ok());
  const ArchStats geometric = m.GeometricArches();
  EXPECT_GT(geometric.arches, 0);
  EXPECT_GE(geometric.mean_arch_size, 2);
  EXPECT_LT(geometric.mean_arch_size, 3.5);
  std::printf(
      "%s: phi %.4f, A %.4f, stable %d of %d, max overlap %.2g; arches %g (mean %.3f) "
      "by history, %d (mean %.3f) geometric\n",
      when, o.phi, o.expansion, stable, kDisks, max_overlap, o.arches, o.mean_arch_size,
      geometric.arches, geometric.mean_arch_size);
}

TEST(ModelDPhysicsTest, TapsExpandTheBedMoreAtLargerGammaAndItReturnsToRestWithArches) {
  GranularDynamicsModel m(Bed(), 0);
  ASSERT_TRUE(m.Prepare().ok());
  CheckRestingBed(m, "deposit");

  ASSERT_TRUE(m.Tap(5.0, 1).ok());
  CheckRestingBed(m, "Gamma 5");
  const double gentle = m.Observe().expansion;
  ASSERT_TRUE(m.Tap(20.0, 2).ok());
  CheckRestingBed(m, "Gamma 20");
  const double strong = m.Observe().expansion;

  // The measured A exceeds 1 and grows with Gamma: the centre of mass rises
  // roughly as Gamma^2 (the paper's Fig. 1).
  EXPECT_GT(gentle, 1.0);
  EXPECT_GT(strong - 1, 4 * (gentle - 1));
}

}  // namespace
}  // namespace tapsim::sim
