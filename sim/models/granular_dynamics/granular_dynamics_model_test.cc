#include "sim/models/granular_dynamics/granular_dynamics_model.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "gtest/gtest.h"
#include "sim/analysis/supports.h"
#include "sim/models/granular_dynamics/history_supports.h"
#include "sim/testing/small_specs.h"

namespace tapsim::sim {
namespace {

using granular_dynamics::DemContact;
using granular_dynamics::EarliestSupportPair;
using granular_dynamics::SupportCandidate;

// A small bed: 48 disks in W = 6, soft walls.
SweepSpec SmallSpec(uint64_t seed = 7) {
  SweepSpec spec =
      SmallSweep(ModelKind::kD, {2, 6.0, 0, Boundary::kSoftWalls}, 48, {5.0}, {}, seed);
  spec.intensity_kind = IntensityKind::kGamma;
  return spec;
}

double KineticPerDisk(const GranularDynamicsModel& m) {
  return m.dem().KineticEnergy() / m.dem().size();
}

// Every filled support pair passes the stability test with the contact
// points of the disk's current contacts.
void ExpectPairsValid(const GranularDynamicsModel& m) {
  const auto candidates = granular_dynamics::SupportCandidates(m.dem());
  const Supports& s = *m.supports();
  for (int i = 0; i < s.size(); ++i) {
    if (!s.IsStable(i) || s.OnFloor(i)) continue;
    const SupportCandidate *a = nullptr, *b = nullptr;
    for (const SupportCandidate& c : candidates[i]) {
      if (c.id == s.of[i][0]) a = &c;
      if (c.id == s.of[i][1]) b = &c;
    }
    ASSERT_TRUE(a != nullptr && b != nullptr) << "disk " << i;
    EXPECT_TRUE(SegmentBelowCentre(a->point, b->point, kSupportTolerance)) << "disk " << i;
  }
}

TEST(GranularDynamicsModelTest, PrepareSettlesAtRestWithSupports) {
  GranularDynamicsModel m(SmallSpec(), 0);
  ASSERT_TRUE(m.Prepare().ok());
  EXPECT_FALSE(m.Observe().capped);
  EXPECT_LT(KineticPerDisk(m), 1e-6);
  // No overlap beyond the weight of the whole bed over k_n (a bottom disk
  // carries at most that); in practice a few m g / k_n.
  double max_overlap = 0;
  for (const DemContact& c : m.dem().Contacts()) max_overlap = std::max(max_overlap, c.overlap);
  EXPECT_LT(max_overlap, 48 / 1e5);
  EXPECT_TRUE(ValidateSupports(*m.supports()).ok());
  int stable = 0;
  for (int i = 0; i < m.supports()->size(); ++i) stable += m.supports()->IsStable(i);
  std::printf("stable by history: %d of 48; max overlap %.3g\n", stable, max_overlap);
  // Rattlers and disks held by friction on a one-sided pair (a disk on a
  // single disk straight below, or wedged from above) have no valid pair:
  // 4 of 48 at this seed.
  EXPECT_GE(stable, 40);
  ExpectPairsValid(m);
  EXPECT_TRUE(ValidateSupports(m.geometric_supports()).ok());
}

TEST(GranularDynamicsModelTest, TapExpandsAndReturnsToRest) {
  GranularDynamicsModel m(SmallSpec(), 0);
  ASSERT_TRUE(m.Prepare().ok());
  const double cm0 = m.Observe().cm_height;
  ASSERT_TRUE(m.Tap(5.0, 1).ok());
  const Observation o = m.Observe();
  EXPECT_FALSE(o.capped);
  EXPECT_TRUE(std::isfinite(o.expansion));
  EXPECT_GT(o.expansion, 1.0);
  EXPECT_LT(KineticPerDisk(m), 1e-6);
  EXPECT_EQ(m.dem().container_z(), 0.0);
  EXPECT_TRUE(o.has_arches);
  EXPECT_GT(o.phi, 0.5);
  EXPECT_NEAR(o.cm_height, cm0, 0.5);
  EXPECT_TRUE(ValidateSupports(*m.supports()).ok());
  ExpectPairsValid(m);
  EXPECT_TRUE(ValidateSupports(m.geometric_supports()).ok());
  const ArchStats geometric = m.GeometricArches();
  EXPECT_EQ(geometric.arch_of.size(), 48u);
  std::printf("A = %.4f after %lld steps; arches: history %g, geometric %d\n", o.expansion,
              static_cast<long long>(m.last_steps()), o.arches, geometric.arches);
}

TEST(GranularDynamicsModelTest, SameSeedSameBed) {
  GranularDynamicsModel a(SmallSpec(), 0), b(SmallSpec(), 0), c(SmallSpec(8), 0);
  ASSERT_TRUE(a.Prepare().ok());
  ASSERT_TRUE(b.Prepare().ok());
  ASSERT_TRUE(c.Prepare().ok());
  EXPECT_EQ(a.SaveState(), b.SaveState());
  EXPECT_NE(a.SaveState(), c.SaveState());
  for (int k = 0; k < a.bed().size(); ++k) EXPECT_EQ(a.bed().pos[k], b.bed().pos[k]);
}

TEST(GranularDynamicsModelTest, RestoreContinuesBitIdentically) {
  GranularDynamicsModel a(SmallSpec(), 0);
  ASSERT_TRUE(a.Prepare().ok());
  const std::string saved = a.SaveState();
  const auto prepared_supports = a.supports()->of;
  ASSERT_TRUE(a.Tap(3.0, 1).ok());
  GranularDynamicsModel b(SmallSpec(), 0);
  ASSERT_TRUE(b.RestoreState(saved).ok());
  EXPECT_EQ(b.SaveState(), saved);
  EXPECT_EQ(b.supports()->of, prepared_supports);
  ASSERT_TRUE(b.Tap(3.0, 1).ok());
  EXPECT_EQ(a.SaveState(), b.SaveState());
  EXPECT_EQ(a.supports()->of, b.supports()->of);
  EXPECT_EQ(a.Observe().expansion, b.Observe().expansion);
  EXPECT_FALSE(b.RestoreState(saved.substr(0, saved.size() - 1)).ok());
}

TEST(GranularDynamicsModelTest, RefusesPeriodicContainer) {
  SweepSpec spec = SmallSpec();
  spec.container.boundary = Boundary::kPeriodic;
  GranularDynamicsModel m(spec, 0);
  EXPECT_EQ(m.Prepare().code(), absl::StatusCode::kInvalidArgument);
}

TEST(GranularDynamicsModelTest, ParamsFallBackToDefaults) {
  SweepSpec spec = SmallSpec();
  EXPECT_EQ(Param(spec, "rest_ke"), 1e-6);
  spec.params["omega"] = 2.5;
  EXPECT_EQ(Param(spec, "omega"), 2.5);
  EXPECT_EQ(GranularDynamicsModel(spec, 0).omega(), 2.5);
  EXPECT_TRUE(std::isnan(Param(spec, "no_such")));
  for (const ParamDef& d : GranularDynamicsParamDefs()) {
    EXPECT_LE(d.min, d.default_value) << d.name;
    EXPECT_GE(d.max, d.default_value) << d.name;
  }
}

// Contact points at angle a (degrees from +x, counterclockwise) on a disk of
// radius 0.5, relative to its centre.
Vec3 At(double degrees) {
  const double a = degrees * 3.14159265358979323846 / 180.0;
  return Vec3(0.5 * std::cos(a), 0.0, 0.5 * std::sin(a));
}

TEST(EarliestSupportPairTest, PicksThePairCompleteFirst) {
  // L below-left formed first; R1 low on the right formed last; R2 higher on
  // the right formed in between. Valid pairs: {L, R1} (complete at 50) and
  // {L, R2} (complete at 20); {R1, R2} is one-sided.
  const std::vector<SupportCandidate> c = {{1, At(240), 10}, {2, At(300), 50}, {3, At(330), 20}};
  const auto s = EarliestSupportPair(c, kSupportTolerance);
  EXPECT_EQ(s[0], 1);
  EXPECT_EQ(s[1], 3);
  EXPECT_EQ(s[2], kNone);
}

TEST(EarliestSupportPairTest, TiesByEarlierStepThenIds) {
  // Both valid pairs complete at step 30: the one whose other contact is
  // older wins.
  const std::vector<SupportCandidate> c = {{4, At(250), 30}, {5, At(290), 5}, {6, At(300), 20}};
  const auto s = EarliestSupportPair(c, kSupportTolerance);
  EXPECT_EQ(s[0], 5);
  EXPECT_EQ(s[1], 4);
  // Equal steps: smallest ids.
  const std::vector<SupportCandidate> d = {{9, At(250), 7}, {8, At(290), 7}, {2, At(300), 7}};
  const auto t = EarliestSupportPair(d, kSupportTolerance);
  EXPECT_EQ(t[0], 2);
  EXPECT_EQ(t[1], 9);
}

TEST(EarliestSupportPairTest, FloorWallsAndNoPair) {
  const std::vector<SupportCandidate> floor = {{1, At(240), 1}, {kFloor, At(270), 99}};
  EXPECT_EQ(EarliestSupportPair(floor, kSupportTolerance)[0], kFloor);
  EXPECT_EQ(EarliestSupportPair(floor, kSupportTolerance)[1], kFloor);
  // A left wall at the height of the centre and a disk below-right.
  const std::vector<SupportCandidate> wall = {{kLeftWall, At(180), 3}, {7, At(300), 4}};
  const auto w = EarliestSupportPair(wall, kSupportTolerance);
  EXPECT_EQ(w[0], kLeftWall);
  EXPECT_EQ(w[1], 7);
  // Both contacts on one side, or one only: unstable.
  const std::vector<SupportCandidate> one_side = {{1, At(280), 1}, {2, At(330), 2}};
  EXPECT_EQ(EarliestSupportPair(one_side, kSupportTolerance)[0], kNone);
  EXPECT_EQ(EarliestSupportPair({{1, At(270), 1}}, kSupportTolerance)[0], kNone);
}

// The same three contacts as a bed: the geometric rule takes the lowest
// contact on each side ({L, R1}), the history rule the pair complete first.
TEST(EarliestSupportPairTest, DiffersFromGeometricRule) {
  Bed bed;
  bed.container.dim = 2;
  bed.container.width = 10.0;
  bed.container.boundary = Boundary::kSoftWalls;
  const Vec3 centre(5.0, 0.0, 3.0);
  bed.pos = {centre, centre + 2 * At(240), centre + 2 * At(300), centre + 2 * At(330)};
  bed.radius.assign(4, 0.5);
  GeometricOptions opt;
  opt.contact_tolerance = 1e-9;
  absl::StatusOr<Supports> geo = GeometricSupports(bed, opt);
  ASSERT_TRUE(geo.ok()) << geo.status();
  EXPECT_TRUE(geo->HasSupport(0, 1));
  EXPECT_TRUE(geo->HasSupport(0, 2));
  const std::vector<SupportCandidate> c = {{1, At(240), 10}, {2, At(300), 50}, {3, At(330), 20}};
  const auto s = EarliestSupportPair(c, kSupportTolerance);
  EXPECT_EQ(s[1], 3);
}

// A DEM wedge: disk 0 on the floor against the right wall, disk 1 against
// the left wall resting on disk 0. The history rule maps the DEM's walls to
// the analysis ids: disk 1 rests on {left wall, disk 0}, disk 0 on the floor.
TEST(HistorySupportsTest, WallsAndFloorFromADemRun) {
  const double dz = std::sqrt(1.0 - 0.9 * 0.9);
  absl::StatusOr<granular_dynamics::DemEngine> dem = granular_dynamics::DemEngine::Create(
      granular_dynamics::DemParams{}, 1.9, {1.4, 0.5}, {0.5, 0.5 + dz});
  ASSERT_TRUE(dem.ok()) << dem.status();
  dem->Run(20000);
  const Supports s = granular_dynamics::HistorySupports(*dem);
  EXPECT_TRUE(ValidateSupports(s).ok());
  EXPECT_TRUE(s.OnFloor(0));
  EXPECT_TRUE(s.HasSupport(1, kLeftWall));
  EXPECT_TRUE(s.HasSupport(1, 0));
}

}  // namespace
}  // namespace tapsim::sim
