#include "sim/models/pseudodynamics/pd_deposition.h"

#include <bit>
#include <cmath>
#include <set>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/analysis/arches.h"
#include "sim/models/model_params.h"
#include "sim/models/pseudodynamics/contact_geometry.h"
#include "sim/models/pseudodynamics/deposit_check.h"
#include "sim/models/pseudodynamics/pseudodynamics_model.h"
#include "sim/rng/stream_ids.h"
#include "sim/sweep/presets.h"
#include "sim/sweep/task_run.h"
#include "sim/testing/resume_testing.h"
#include "sim/testing/small_specs.h"

namespace tapsim::sim::pseudodynamics {
namespace {

constexpr double kBudget = 1e-9;  // MODELS.md: no overlap beyond 1e-9

Bed MakeBed(Container box, std::vector<Vec3> pos) {
  Bed bed;
  bed.container = box;
  bed.pos = std::move(pos);
  bed.radius.assign(bed.pos.size(), 0.5);
  return bed;
}

Vec3 At(double x, double z) { return Vec3(x, 0, z); }

// MODELS.md's check for models A and B (CheckDeposit): valid supports, no
// overlap beyond 1e-9, nothing below the floor or through a wall.
void ExpectValidDeposit(const Bed& bed, const Supports& s) {
  const absl::Status st = CheckDeposit(bed, s, kBudget);
  ASSERT_TRUE(st.ok()) << st;
}

Supports None(int n) { return Supports::Unsupported(n, 2); }

TEST(PdDepositTest, ADiskFallsToTheFloor) {
  Bed bed = MakeBed({2, 4, 0, Boundary::kWalls}, {At(2, 3.2)});
  Supports s = None(1);
  RandomStream rng(1, StreamId::kPseudodynamics, 0, 0);
  const PdStats st = PdDeposit(bed, s, {}, rng);
  EXPECT_NEAR(bed.pos[0].z(), 0.5, kTouchTolerance);  // to the rounding of 270 steps
  EXPECT_EQ(bed.pos[0].x(), 2);
  EXPECT_TRUE(s.OnFloor(0));
  EXPECT_NEAR(st.falls, 270, 1);  // 2.7 d by delta = 0.01
  EXPECT_EQ(st.rolls, 0);
}

TEST(PdDepositTest, ADiskOnTwoFloorDisksOverAGapRestsOnBoth) {
  // Floor disks at x = 1 and 2.2; the top one falls from x = 1.3 onto the
  // left one, rolls right into the right one: a stable pair.
  Bed bed = MakeBed({2, 4, 0, Boundary::kWalls}, {At(1, 0.5), At(2.2, 0.5), At(1.3, 3)});
  Supports s = None(3);
  s.SetFloor(0);
  s.SetFloor(1);
  RandomStream rng(1, StreamId::kPseudodynamics, 0, 0);
  PdDeposit(bed, s, {}, rng);
  ExpectValidDeposit(bed, s);
  EXPECT_EQ(std::set<int>({s.of[2][0], s.of[2][1]}), std::set<int>({0, 1}));
  EXPECT_NEAR(bed.pos[2].x(), 1.6, 1e-12);  // midway, by symmetry
  EXPECT_NEAR(bed.pos[2].z(), 1.3, 1e-12);  // 0.5 + sqrt(1 - 0.6^2)
}

TEST(PdDepositTest, ADiskThatRollsOffFallsAgainAndRestsOnTheFloor) {
  // One floor disk; the falling disk lands on its right shoulder and rolls
  // down to its equator, loses it, falls to the floor.
  Bed bed = MakeBed({2, 6, 0, Boundary::kWalls}, {At(2, 0.5), At(2.6, 3)});
  Supports s = None(2);
  s.SetFloor(0);
  RandomStream rng(1, StreamId::kPseudodynamics, 0, 0);
  PdDeposit(bed, s, {}, rng);
  ExpectValidDeposit(bed, s);
  EXPECT_TRUE(s.OnFloor(1));
  EXPECT_NEAR(bed.pos[1].x(), 3, 1e-12);  // rolled off at the equator: x = 2 + 1
}

TEST(PdDepositTest, ADiskRollingIntoAWallRestsOnTheDiskAndTheWall) {
  Bed bed = MakeBed({2, 1.8, 0, Boundary::kWalls}, {At(1.3, 0.5), At(0.6, 3)});
  Supports s = None(2);
  s.SetFloor(0);
  RandomStream rng(1, StreamId::kPseudodynamics, 0, 0);
  PdDeposit(bed, s, {}, rng);
  ExpectValidDeposit(bed, s);
  EXPECT_EQ(s.of[1][0], 0);
  EXPECT_EQ(s.of[1][1], kLeftWall);
  EXPECT_NEAR(bed.pos[1].x(), 0.5, 1e-12);
}

TEST(PdDepositTest, ADiskExactlyAboveItsSupportRollsToARandomSide) {
  // Never a fixed side: over seeds, both sides occur.
  std::set<bool> sides;
  for (uint64_t seed = 1; seed <= 16; ++seed) {
    Bed bed = MakeBed({2, 8, 0, Boundary::kWalls}, {At(4, 0.5), At(4, 3)});
    Supports s = None(2);
    s.SetFloor(0);
    RandomStream rng(seed, StreamId::kPseudodynamics, 0, 0);
    PdDeposit(bed, s, {}, rng);
    ExpectValidDeposit(bed, s);
    ASSERT_TRUE(s.OnFloor(1));
    sides.insert(bed.pos[1].x() > 4);
    EXPECT_NEAR(std::abs(bed.pos[1].x() - 4), 1, 1e-12);
  }
  EXPECT_EQ(sides.size(), 2u);
}

TEST(PdDepositTest, DisksRestingOnAMovingDiskLoseItAndSettleAgain) {
  // Disk 1 is recorded as resting on disk 0, which hangs in the air: when 0
  // falls, 1 must drop it and come down too.
  Bed bed = MakeBed({2, 6, 0, Boundary::kWalls},
                    {At(3, 3), At(3 + std::sin(0.3), 3 + std::cos(0.3))});
  Supports s = None(2);
  s.of[1][0] = 0;
  RandomStream rng(3, StreamId::kPseudodynamics, 0, 0);
  PdDeposit(bed, s, {}, rng);
  ExpectValidDeposit(bed, s);
  EXPECT_TRUE(s.OnFloor(0));
  EXPECT_TRUE(s.OnFloor(1));
}

TEST(PdDepositTest, NoMoveStepsIntoOverlapAndMovesAreAtMostDelta) {
  RandomStream place(5, StreamId::kInitialPlacement, 0, 0);
  Bed bed = MakeBed({2, 6, 0, Boundary::kWalls}, {});
  for (int k = 0; k < 40; ++k) bed.pos.push_back(At(0.75 + (k % 5) * 1.1, 1 + (k / 5) * 1.3 + 0.2 * (k % 2)));
  bed.radius.assign(bed.pos.size(), 0.5);
  Supports s = None(bed.size());
  RandomStream rng(5, StreamId::kPseudodynamics, 0, 0);
  PdParams p;
  double longest = 0;
  int64_t hooked = 0;
  PdDeposit(bed, s, p, rng, [&](int, const Vec3& from, const Vec3& to) {
    longest = std::max(longest, (to - from).norm());
    ++hooked;
  });
  EXPECT_GT(hooked, 100);
  EXPECT_LE(longest, p.delta + 1e-15);
  ExpectValidDeposit(bed, s);
}

TEST(RandomDisplacementsTest, MovesDisksWithoutOverlapAndIsDeterministic) {
  auto make = [] {
    Bed bed = MakeBed({2, 5, 0, Boundary::kWalls}, {});
    for (int k = 0; k < 20; ++k) bed.pos.push_back(At(0.55 + (k % 4) * 1.05, 0.55 + (k / 4) * 1.05));
    bed.radius.assign(bed.pos.size(), 0.5);
    return bed;
  };
  Bed a = make(), b = make();
  RandomStream ra(9, StreamId::kRandomDisplacement, 0, 1), rb(9, StreamId::kRandomDisplacement, 0, 1);
  const int64_t na = RandomDisplacements(a, 10, 0.1, ra);
  EXPECT_EQ(RandomDisplacements(b, 10, 0.1, rb), na);
  EXPECT_GT(na, 0);
  EXPECT_LT(na, 200);  // some moves are rejected in so tight a bed
  EXPECT_EQ(a.pos, b.pos);
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_GE(a.pos[i].z(), 0.5);
    EXPECT_GE(a.pos[i].x(), 0.5);
    EXPECT_LE(a.pos[i].x(), 4.5);
    for (int j = i + 1; j < a.size(); ++j) EXPECT_GE((a.pos[i] - a.pos[j]).norm(), 1.0);
  }
}

TEST(CheckDepositTest, FindsEachKindOfFault) {
  const Container box{2, 4, 0, Boundary::kWalls};
  Bed bed = MakeBed(box, {At(1, 0.5), At(2.2, 0.5), At(1.6, 1.3)});
  Supports s = None(3);
  s.SetFloor(0);
  s.SetFloor(1);
  s.of[2] = {0, 1, kNone};
  EXPECT_TRUE(CheckDeposit(bed, s).ok()) << CheckDeposit(bed, s);
  Supports unstable = s;
  unstable.of[2][1] = kNone;
  EXPECT_EQ(CheckDeposit(bed, unstable).code(), absl::StatusCode::kFailedPrecondition);
  Bed overlap = bed;
  overlap.pos[1].x() = 1.9;  // overlaps disk 0 by 0.1, and 2 loses its contact
  EXPECT_FALSE(CheckDeposit(overlap, s).ok());
  Bed floating = bed;
  floating.pos[0].z() = 0.6;
  EXPECT_THAT(std::string(CheckDeposit(floating, s).message()), testing::HasSubstr("disk 0"));
  Bed through = MakeBed(box, {At(0.3, 0.5)});
  Supports one = None(1);
  one.SetFloor(0);
  EXPECT_THAT(std::string(CheckDeposit(through, one).message()), testing::HasSubstr("left wall"));
}

TEST(ExpandTest, HomogeneousAndQuadraticLaws) {
  Bed bed = MakeBed({2, 5, 0, Boundary::kWalls}, {At(1, 0.5), At(1, 1.5), At(2, 4)});
  Bed h = bed, q = bed;
  Expand(h, 2, ExpansionLaw::kHomogeneous);
  Expand(q, 2, ExpansionLaw::kQuadratic);
  EXPECT_EQ(h.pos[1].z(), 3);
  EXPECT_EQ(q.pos[2].z(), 8);                         // the top rises as far
  EXPECT_DOUBLE_EQ(q.pos[0].z(), 0.5 + 0.25 / 4);     // the bottom less
  EXPECT_GE(q.pos[1].z() - q.pos[0].z(), 1.0);        // gaps never shrink
}

SweepSpec SmallB(Boundary boundary) {
  return SmallSweep(ModelKind::kB, {2, 6, 0, boundary}, 60, {0.5, 2},
                    {.equilibrate = 1, .average = 2, .every = 1}, 11);
}

TEST(PseudodynamicsModelTest, EveryDepositIsValidWithWallsAndPeriodic) {
  for (Boundary b : {Boundary::kWalls, Boundary::kPeriodic}) {
    PseudodynamicsModel m(SmallB(b), 0);
    ASSERT_TRUE(m.Prepare().ok());
    ExpectValidDeposit(m.bed(), *m.supports());
    for (uint32_t tap = 1; tap <= 3; ++tap) {
      ASSERT_TRUE(m.Tap(1 + 1.5 * 1.5, tap).ok());
      ExpectValidDeposit(m.bed(), *m.supports());
      EXPECT_FALSE(m.last_stats().capped);
      EXPECT_GT(m.last_displacements(), 0);
    }
    const Observation o = m.Observe();
    EXPECT_TRUE(o.has_arches);
    EXPECT_GT(o.phi, 0.6);
    EXPECT_LT(o.phi, 0.907);
    EXPECT_GT(o.arches, 0);  // a random deposit of 60 disks always has arches
    EXPECT_GE(o.mean_arch_size, 2);
  }
}

TEST(PseudodynamicsModelTest, QuadraticExpansionGivesValidDeposits) {
  SweepSpec spec = SmallB(Boundary::kWalls);
  spec.params["expansion_law"] = 1;
  PseudodynamicsModel m(spec, 0);
  ASSERT_TRUE(m.Prepare().ok());
  ASSERT_TRUE(m.Tap(3, 1).ok());
  ExpectValidDeposit(m.bed(), *m.supports());
}

TEST(PseudodynamicsModelTest, TheSameSeedGivesTheSameBedAndACheckpointContinuesBitIdentically) {
  const SweepSpec spec = SmallB(Boundary::kWalls);
  PseudodynamicsModel a(spec, 0), b(spec, 0);
  ASSERT_TRUE(a.Prepare().ok());
  ASSERT_TRUE(b.Prepare().ok());
  EXPECT_EQ(a.bed().pos, b.bed().pos);
  ASSERT_TRUE(a.Tap(2, 1).ok());
  const std::string saved = a.SaveState();
  ASSERT_TRUE(a.Tap(3, 2).ok());
  PseudodynamicsModel c(spec, 0);
  ASSERT_TRUE(c.RestoreState(saved).ok());
  ASSERT_TRUE(c.Tap(3, 2).ok());
  EXPECT_EQ(a.bed().pos, c.bed().pos);
  EXPECT_EQ(a.supports()->of, c.supports()->of);
  EXPECT_EQ(a.SaveState(), c.SaveState());
  const Observation oa = a.Observe(), oc = c.Observe();
  EXPECT_EQ(oa.phi, oc.phi);
  EXPECT_EQ(oa.arch_sizes, oc.arch_sizes);
  // Another seed gives another bed.
  SweepSpec other = spec;
  other.seed = 12;
  PseudodynamicsModel d(other, 0);
  ASSERT_TRUE(d.Prepare().ok());
  EXPECT_NE(d.bed().pos, b.bed().pos);
}

TEST(PseudodynamicsModelTest, ACorruptCheckpointIsRefused) {
  PseudodynamicsModel a(SmallB(Boundary::kWalls), 0);
  ASSERT_TRUE(a.Prepare().ok());
  std::string saved = a.SaveState();
  PseudodynamicsModel b(SmallB(Boundary::kWalls), 0);
  EXPECT_FALSE(b.RestoreState(saved.substr(0, saved.size() - 3)).ok());
  EXPECT_FALSE(b.RestoreState(saved + "x").ok());
}

TEST(PseudodynamicsModelTest, ATaskRunOfModelBReportsArchesAndResumesBitIdentically) {
  const SweepSpec spec = SmallB(Boundary::kWalls);
  ASSERT_TRUE(Validate(spec).ok()) << Validate(spec);
  std::vector<Sample> full;
  std::vector<PointSummary> sums;
  ASSERT_TRUE(RunTask(spec, 1,
                      {[&](const Sample& s) { full.push_back(s); },
                       [&](const PointSummary& p) { sums.push_back(p); }})
                  .ok());
  ASSERT_EQ(full.size(), 2u);
  ASSERT_EQ(sums.size(), 1u);
  EXPECT_FALSE(sums[0].arch_sizes.empty());
  EXPECT_GE(sums[0].mean_arch_size.mean, 2);
  for (const Sample& s : full) {
    EXPECT_GE(s.arches, 0);
    EXPECT_GE(s.in_arches, 0);
    EXPECT_LT(s.in_arches, 1);  // a fraction
    EXPECT_EQ(s.arches == 0, std::isnan(s.mean_arch_size));
  }
  // Resume after the first tap.
  const std::vector<Sample> resumed = SamplesResumedAfterFirstStep(spec, 1);
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    EXPECT_EQ(resumed[i].phi, full[i].phi);
    EXPECT_EQ(resumed[i].arches, full[i].arches);
    EXPECT_EQ(std::isnan(resumed[i].mean_arch_size), std::isnan(full[i].mean_arch_size));
    if (!std::isnan(full[i].mean_arch_size)) {
      EXPECT_EQ(resumed[i].mean_arch_size, full[i].mean_arch_size);
    }
  }
}

// A fingerprint of a bed and its supports: FNV-1a over the bit patterns of
// every centre's x and z and every support record.
uint64_t Fingerprint(const Bed& bed, const Supports& sup) {
  uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](uint64_t v) {
    for (int b = 0; b < 8; ++b, v >>= 8) h = (h ^ (v & 0xff)) * 1099511628211ull;
  };
  for (int i = 0; i < bed.size(); ++i) {
    mix(std::bit_cast<uint64_t>(bed.pos[i].x()));
    mix(std::bit_cast<uint64_t>(bed.pos[i].z()));
    mix(static_cast<uint64_t>(static_cast<uint32_t>(sup.of[i][0])));
    mix(static_cast<uint64_t>(static_cast<uint32_t>(sup.of[i][1])));
  }
  return h;
}

// The packing a fixed spec and seed give, pinned bit for bit: recorded from
// main at c8700a3 (before the free-fall certificates of issue 19), so a speed
// change to the deposition that alters a single bit of a single disk fails
// here. paper-B's container and parameters, fewer disks; a deposit and three
// taps at epsilon 2 (A = 5) and one at epsilon 0.5.
uint64_t PinnedRun(Boundary boundary, int particles, std::vector<int64_t>& moves) {
  SweepSpec spec = *Preset("paper-B");
  spec.particles = particles;
  spec.container.boundary = boundary;
  spec.seed = 19;
  PseudodynamicsModel m(spec, 3);
  EXPECT_TRUE(m.Prepare().ok());
  moves.push_back(m.last_stats().moves);
  const double expansions[] = {5, 5, 1.25, 5};
  for (uint32_t tap = 1; tap <= 4; ++tap) {
    EXPECT_TRUE(m.Tap(expansions[tap - 1], tap).ok());
    moves.push_back(m.last_stats().moves);
    EXPECT_FALSE(m.last_stats().capped);
  }
  return Fingerprint(m.bed(), *m.supports());
}

TEST(PseudodynamicsModelTest, PaperBPackingIsPinnedBitForBit) {
  std::vector<int64_t> moves;
  const uint64_t h = PinnedRun(Boundary::kWalls, 500, moves);
  EXPECT_EQ(h, 0x85a623c62eb18075ull);
  EXPECT_THAT(moves, testing::ElementsAre(2792293, 3902292, 3872163, 236406, 3865878));
}

TEST(PseudodynamicsModelTest, PeriodicPackingIsPinnedBitForBit) {
  std::vector<int64_t> moves;
  const uint64_t h = PinnedRun(Boundary::kPeriodic, 300, moves);
  EXPECT_EQ(h, 0xfa9917e5b9cadb9aull);
  EXPECT_THAT(moves, testing::ElementsAre(1009745, 1355499, 1351540, 80719, 1362172));
}

// The certified free falls against the scan of every fall, one deposition
// each from the same state and stream: the same bits, disk for disk.
void ExpectSameDepositionBothWays(Bed bed, uint32_t seed) {
  Bed ref = bed;
  Supports s = None(bed.size()), s_ref = None(bed.size());
  PdParams fast, scan;
  scan.scan_every_fall = true;
  RandomStream rng(seed, StreamId::kPseudodynamics, 0, 1), rng_ref = rng;
  const PdStats st = PdDeposit(bed, s, fast, rng);
  const PdStats st_ref = PdDeposit(ref, s_ref, scan, rng_ref);
  EXPECT_EQ(st.moves, st_ref.moves);
  EXPECT_EQ(st.falls, st_ref.falls);
  EXPECT_EQ(st.rolls, st_ref.rolls);
  EXPECT_EQ(st.zero_moves, st_ref.zero_moves);
  EXPECT_GT(st.rolls, 0);
  for (int i = 0; i < bed.size(); ++i) {
    ASSERT_EQ(bed.pos[i].x(), ref.pos[i].x()) << "disk " << i;
    ASSERT_EQ(bed.pos[i].z(), ref.pos[i].z()) << "disk " << i;
    ASSERT_EQ(s.of[i], s_ref.of[i]) << "disk " << i;
  }
  ExpectValidDeposit(bed, s);
}

TEST(PdDepositTest, CertifiedFreeFallsGiveTheBitsOfTheFullScan) {
  for (Boundary b : {Boundary::kWalls, Boundary::kPeriodic}) {
    SweepSpec spec = *Preset("paper-B");
    spec.particles = 400;
    spec.container.boundary = b;
    PseudodynamicsModel m(spec, 0);
    ASSERT_TRUE(m.Prepare().ok());
    Bed bed = m.bed();
    Expand(bed, 5, ExpansionLaw::kHomogeneous);
    RandomStream rd(7, StreamId::kRandomDisplacement, 0, 1);
    RandomDisplacements(bed, 10, 0.1, rd);
    ExpectSameDepositionBothWays(bed, 5);
  }
}

TEST(PdDepositTest, CertifiedFreeFallsGiveTheBitsOfTheFullScanPolydisperse) {
  // Radii 0.3-0.5 on a jittered grid, several rows per cell of the list.
  for (Boundary b : {Boundary::kWalls, Boundary::kPeriodic}) {
    Bed bed;
    bed.container = {2, 8.7, 0, b};
    RandomStream place(3, StreamId::kInitialPlacement, 0, 0);
    for (int row = 0; row < 40; ++row) {
      for (int col = 0; col < 8; ++col) {
        const double r = 0.3 + 0.2 * place.Uniform32();
        const double x = 0.6 + 1.05 * col + 0.04 * (place.Uniform32() - 0.5);
        const double z = 0.6 + 1.05 * row + 0.04 * (place.Uniform32() - 0.5);
        bed.pos.push_back(At(x, z));
        bed.radius.push_back(r);
      }
    }
    ExpectSameDepositionBothWays(bed, 11);
  }
}

TEST(PseudodynamicsModelTest, ModelBIsAvailableWithTheDocumentedDefaults) {
  EXPECT_TRUE(ModelAvailable(ModelKind::kB));
  const SweepSpec spec = SmallB(Boundary::kWalls);
  EXPECT_EQ(Param(spec, "delta"), 0.01);
  EXPECT_EQ(Param(spec, "n_rd"), 10);
  EXPECT_EQ(Param(spec, "rd_range"), 0.1);
  EXPECT_EQ(Param(spec, "expansion_law"), 0);
}

}  // namespace
}  // namespace tapsim::sim::pseudodynamics
