#include "sim/models/drop_and_roll/dr_deposition.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <set>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/analysis/arches.h"
#include "sim/analysis/packing_xyz.h"
#include "sim/models/drop_and_roll/deposit_check_3d.h"
#include "sim/models/drop_and_roll/hybrid_model.h"
#include "sim/models/drop_and_roll/mc_compaction.h"
#include "sim/models/drop_and_roll/sphere_geometry.h"
#include "sim/models/initial_column.h"
#include "sim/models/model_params.h"
#include "sim/rng/stream_ids.h"
#include "sim/sweep/presets.h"
#include "sim/sweep/task_run.h"
#include "sim/testing/resume_testing.h"
#include "sim/testing/small_specs.h"

namespace tapsim::sim::drop_and_roll {
namespace {

constexpr double kBudget = 1e-9;  // MODELS.md: no overlap beyond 1e-9
const Container kBox{3, 7, 7, Boundary::kPeriodic};
const double kH = std::sqrt(3.0) / 2;  // height of the unit triangle

Bed MakeBed(std::vector<Vec3> pos, Container box = kBox) {
  Bed bed;
  bed.container = box;
  bed.pos = std::move(pos);
  bed.radius.assign(bed.pos.size(), 0.5);
  return bed;
}

// Spheres 0..n-2 rest on the floor; the last is dropped. Returns its supports.
std::set<int> Drop(Bed& bed, DrStats* stats = nullptr, double delta = 0.01) {
  Supports s = Supports::Unsupported(bed.size(), 3);
  for (int i = 0; i + 1 < bed.size(); ++i) s.SetFloor(i);
  RandomStream rng(1, StreamId::kBallistic, 0, 0);
  const DrStats st = DrDeposit(bed, s, {delta, 1000000}, rng);
  EXPECT_FALSE(st.capped);
  if (stats) *stats = st;
  const absl::Status valid = CheckDeposit3D(bed, s, kBudget);
  EXPECT_TRUE(valid.ok()) << valid;
  const auto& last = s.of[bed.size() - 1];
  return {last[0], last[1], last[2]};
}

TEST(DrDepositionTest, ASphereDroppedOnATouchingTrioRestsAtTheTetrahedronApex) {
  const Vec3 centroid(3.5, 3 + kH / 3, 0);
  for (const Vec3& off : {Vec3(0, 0, 0), Vec3(0.04, 0.03, 0), Vec3(-0.05, 0.01, 0)}) {
    Bed bed = MakeBed({Vec3(3, 3, 0.5), Vec3(4, 3, 0.5), Vec3(3.5, 3 + kH, 0.5),
                       centroid + off + Vec3(0, 0, 5)});
    EXPECT_EQ(Drop(bed), (std::set<int>{0, 1, 2}));
    const Vec3 apex = centroid + Vec3(0, 0, 0.5 + std::sqrt(2.0 / 3.0));
    EXPECT_NEAR((bed.pos[3] - apex).norm(), 0, 1e-9) << off.transpose();
  }
}

TEST(DrDepositionTest, ASphereDroppedOnTwoRollsIntoTheirGrooveThenToAThird) {
  // 0 and 1 touch; 2 touches neither, across the groove at 1.2 from its axis.
  Bed bed = MakeBed({Vec3(3, 3, 0.5), Vec3(4, 3, 0.5), Vec3(3.5, 4.2, 0.5), Vec3(3.45, 3.2, 5)});
  DrStats st;
  EXPECT_EQ(Drop(bed, &st), (std::set<int>{0, 1, 2}));
  EXPECT_GT(st.grooves, 0);
  EXPECT_GT(st.rolls, 0);
  // The groove circle (radius rho about the axis y = 3, z = 0.5) meets
  // sphere 2 where rho^2 - 2.4 rho sin t + 1.44 = 1.
  const double rho = std::sqrt(0.75), s = (rho * rho + 0.44) / (2.4 * rho);
  EXPECT_NEAR(bed.pos[3].x(), 3.5, 1e-9);
  EXPECT_NEAR(bed.pos[3].y(), 3 + rho * s, 1e-9);
  EXPECT_NEAR(bed.pos[3].z(), 0.5 + rho * std::sqrt(1 - s * s), 1e-9);
}

TEST(DrDepositionTest, AGrooveRollOfTwoReachesTheFloor) {
  Bed bed = MakeBed({Vec3(3, 3, 0.5), Vec3(4, 3, 0.5), Vec3(3.45, 3.2, 5)});
  DrStats st;
  EXPECT_EQ(Drop(bed, &st), (std::set<int>{kFloor}));
  EXPECT_GT(st.grooves, 0);
  EXPECT_NEAR(bed.pos[2].x(), 3.5, 1e-9);
  EXPECT_NEAR(bed.pos[2].y(), 3 + kH, 1e-9);
  EXPECT_EQ(bed.pos[2].z(), 0.5);
}

TEST(DrDepositionTest, ASphereDroppedOffCentreOnOneRollsOffIt) {
  Bed bed = MakeBed({Vec3(3, 3, 0.5), Vec3(3.3, 3.1, 5)});
  DrStats st;
  EXPECT_EQ(Drop(bed, &st), (std::set<int>{kFloor}));
  EXPECT_GT(st.rolls, 0);
  const Vec3 d = bed.pos[1] - bed.pos[0];
  EXPECT_EQ(bed.pos[1].z(), 0.5);
  EXPECT_NEAR(std::hypot(d.x(), d.y()), 1, 1e-9);
  EXPECT_NEAR(std::atan2(d.y(), d.x()), std::atan2(0.1, 0.3), 1e-9);  // the plane it fell in
}

TEST(DrDepositionTest, ATrioAcrossThePeriodicCornerHoldsASphere) {
  // The trio straddles x = 0 and y = 0; the dropped sphere sees it through
  // its minimum images.
  const Vec3 a(6.8, 6.9, 0.5);
  auto wrap = [](Vec3 p) {
    p.x() = Container::Wrap(p.x(), 7);
    p.y() = Container::Wrap(p.y(), 7);
    return p;
  };
  const Vec3 centroid = a + Vec3(0.5, kH / 3, 0);
  Bed bed = MakeBed({a, wrap(a + Vec3(1, 0, 0)), wrap(a + Vec3(0.5, kH, 0)),
                     wrap(centroid + Vec3(0.03, -0.02, 5))});
  EXPECT_EQ(Drop(bed), (std::set<int>{0, 1, 2}));
  const Vec3 apex = wrap(centroid + Vec3(0, 0, std::sqrt(2.0 / 3.0)));
  EXPECT_NEAR((bed.pos[3] - apex).norm(), 0, 1e-9);
}

TEST(DrDepositionTest, EveryDepositOfARandomColumnIsValid) {
  for (uint64_t seed : {1, 2, 3}) {
    const Container box{3, 4, 4, Boundary::kPeriodic};
    RandomStream place(seed, StreamId::kInitialPlacement, 0, 0);
    auto bed = PlaceDiluteColumn(box, 150, 0.5, 0.2, place);
    ASSERT_TRUE(bed.ok());
    RandomStream mc(seed, StreamId::kHybridMonteCarlo, 0, 0);
    const CompactionStats cs = McCompact(*bed, {}, mc);
    EXPECT_EQ(cs.trials, 150 * 200);
    EXPECT_GT(cs.accepted, 0);
    Supports s = Supports::Unsupported(150, 3);
    RandomStream rng(seed, StreamId::kBallistic, 0, 0);
    const DrStats st = DrDeposit(*bed, s, {}, rng);
    EXPECT_FALSE(st.capped);
    const absl::Status valid = CheckDeposit3D(*bed, s, kBudget);
    ASSERT_TRUE(valid.ok()) << "seed " << seed << ": " << valid;
    // The recorded supports give arches the analysis can read.
    EXPECT_TRUE(ValidateSupports(s).ok());
  }
}

TEST(DrDepositionTest, TheCheckRefusesBadDeposits) {
  Bed bed = MakeBed({Vec3(3, 3, 0.5), Vec3(3.5, 3, 0.5)});
  Supports s = Supports::Unsupported(2, 3);
  s.SetFloor(0);
  s.SetFloor(1);
  EXPECT_FALSE(CheckDeposit3D(bed, s).ok());  // they overlap
  bed.pos[1] = Vec3(4.5, 3, 0.6);
  EXPECT_FALSE(CheckDeposit3D(bed, s).ok());  // not touching the floor
  bed.pos[1] = Vec3(4.5, 3, 0.5);
  EXPECT_TRUE(CheckDeposit3D(bed, s).ok());
  s.Clear(1);
  EXPECT_FALSE(CheckDeposit3D(bed, s).ok());  // unstable
}

// Two spheres leaning on each other, each also resting on two floor
// spheres of its own: mutually stable, one arch of size 2.
TEST(DrDepositionTest, AHandBuilt3DArchOfTwo) {
  const double u = 0.3, v = 0.55, h = 0.5 + std::sqrt(1 - u * u - v * v);
  Bed bed = MakeBed({Vec3(2.5, 3, h), Vec3(3.5, 3, h),                  // 0, 1: the arch
                     Vec3(2.5 - u, 3 - v, 0.5), Vec3(2.5 - u, 3 + v, 0.5),  // under 0
                     Vec3(3.5 + u, 3 - v, 0.5), Vec3(3.5 + u, 3 + v, 0.5)});
  Supports s = Supports::Unsupported(6, 3);
  s.of[0] = {1, 2, 3};
  s.of[1] = {0, 4, 5};
  for (int i = 2; i < 6; ++i) s.SetFloor(i);
  const absl::Status valid = CheckDeposit3D(bed, s, kBudget);
  ASSERT_TRUE(valid.ok()) << valid;
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.size_counts, (std::map<int, int64_t>{{2, 1}}));
  EXPECT_EQ(a.mean_arch_size, 2);
  // Neither could stand alone: without the other, its two floor spheres
  // leave the vertical outside.
  const std::array<Ball, 3> without{Ball{bed.pos[2], 0.5, 2}, Ball{bed.pos[3], 0.5, 3},
                                    Ball{Vec3(2.5 - u, 3, -5), 0.5, 9}};
  EXPECT_FALSE(IsStableOnThree(bed.pos[0], 0.5, without, kBox));
  // A deposition handed this record has nothing to do.
  RandomStream rng(1, StreamId::kBallistic, 0, 0);
  const Bed before = bed;
  EXPECT_EQ(DrDeposit(bed, s, {}, rng).moves, 0);
  EXPECT_EQ(bed.pos, before.pos);
}

// Sphere 1 rests on 0 mid-air (0 unsupported): 0 falls, 1 must follow. In
// sequence, 1 goes back into the queue at its height and moves again only
// after 0 has come to rest.
TEST(DrDepositionTest, AMovingSphereTakesTheSupportFromThoseOnIt) {
  for (DrOrder order : {DrOrder::kRandomSteps, DrOrder::kSequential}) {
    SCOPED_TRACE(static_cast<int>(order));
    Bed bed = MakeBed({Vec3(3, 3, 3), Vec3(3, 3, 4), Vec3(5, 5, 0.5)});
    Supports s = Supports::Unsupported(3, 3);
    s.of[1] = {0, kNone, kNone};
    s.SetFloor(2);
    RandomStream rng(4, StreamId::kBallistic, 0, 0);
    std::vector<int> movers;
    DrParams p;
    p.order = order;
    const DrStats st = DrDeposit(bed, s, p, rng, [&](int id, const Vec3&, const Vec3&) {
      movers.push_back(id);
    });
    EXPECT_FALSE(st.capped);
    ASSERT_TRUE(CheckDeposit3D(bed, s, kBudget).ok()) << CheckDeposit3D(bed, s, kBudget);
    EXPECT_TRUE(s.OnFloor(0));
    if (order != DrOrder::kSequential) continue;
    ASSERT_FALSE(movers.empty());
    const auto first_upper = std::find(movers.begin(), movers.end(), 1);
    EXPECT_TRUE(std::all_of(movers.begin(), first_upper, [](int id) { return id == 0; }));
    EXPECT_TRUE(std::all_of(first_upper, movers.end(), [](int id) { return id == 1; }));
  }
}

// Sphere 1 hangs 0.005 above sphere 0, which hangs above the floor: a gap
// smaller than one step. In sequence the lower goes first, all the way down,
// and only then the upper; with random steps their moves interleave (for
// this seed) and the upper touches the lower in mid-air.
std::vector<int> MoverSequence(DrOrder order, uint64_t seed, bool* met_in_air) {
  Bed bed = MakeBed({Vec3(3, 3, 2), Vec3(3, 3, 3.005)});
  Supports s = Supports::Unsupported(2, 3);
  RandomStream rng(seed, StreamId::kBallistic, 0, 0);
  std::vector<int> movers;
  *met_in_air = false;
  DrParams p;
  p.order = order;
  const DrStats st = DrDeposit(bed, s, p, rng, [&](int id, const Vec3&, const Vec3&) {
    movers.push_back(id);
    if (id == 1 && s.of[1][0] == 0 && !s.OnFloor(0)) *met_in_air = true;
  });
  EXPECT_FALSE(st.capped);
  const absl::Status valid = CheckDeposit3D(bed, s, kBudget);
  EXPECT_TRUE(valid.ok()) << valid;
  return movers;
}

TEST(DrDepositionTest, InSequenceTheLowestSphereMovesToRestBeforeTheNext) {
  bool met = false;
  const std::vector<int> seq = MoverSequence(DrOrder::kSequential, 5, &met);
  ASSERT_FALSE(seq.empty());
  EXPECT_EQ(seq.front(), 0);
  // 0, 0, ..., 0, 1, 1, ..., 1: one run each.
  const auto first_upper = std::find(seq.begin(), seq.end(), 1);
  ASSERT_NE(first_upper, seq.end());
  EXPECT_TRUE(std::all_of(seq.begin(), first_upper, [](int id) { return id == 0; }));
  EXPECT_TRUE(std::all_of(first_upper, seq.end(), [](int id) { return id == 1; }));
  EXPECT_FALSE(met);

  const std::vector<int> random = MoverSequence(DrOrder::kRandomSteps, 5, &met);
  int switches = 0;
  for (size_t k = 1; k < random.size(); ++k) switches += random[k] != random[k - 1];
  EXPECT_GT(switches, 1);
  EXPECT_TRUE(met);
}

// A random sphere to rest, then the next draw: the movers come in runs, and
// a run ends only when its sphere is stable. Drawn first, the upper sphere
// falls onto the lower one while that is still in the air: the order meets
// unstable spheres, as the paper's words say (for some of these seeds).
TEST(DrDepositionTest, ARandomSphereMovesToRestBeforeTheNextDraw) {
  int met_in_air = 0, upper_first = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE(seed);
    Bed bed = MakeBed({Vec3(3, 3, 2), Vec3(3, 3, 3.005)});
    Supports s = Supports::Unsupported(2, 3);
    RandomStream rng(seed, StreamId::kBallistic, 0, 0);
    DrParams p;
    p.order = DrOrder::kRandomToRest;
    std::vector<int> movers;
    bool last_stable = false, met = false;
    int broken_runs = 0;
    const DrStats st = DrDeposit(bed, s, p, rng, [&](int id, const Vec3&, const Vec3&) {
      if (!movers.empty() && movers.back() != id && !last_stable) ++broken_runs;
      movers.push_back(id);
      last_stable = s.IsStable(id);
      if (id == 1 && s.of[1][0] == 0 && !s.OnFloor(0)) met = true;
    });
    EXPECT_FALSE(st.capped);
    const absl::Status valid = CheckDeposit3D(bed, s, kBudget);
    EXPECT_TRUE(valid.ok()) << valid;
    ASSERT_FALSE(movers.empty());
    EXPECT_EQ(broken_runs, 0);
    met_in_air += met;
    upper_first += movers.front() == 1;
  }
  EXPECT_GT(upper_first, 0);
  EXPECT_LT(upper_first, 12);
  EXPECT_GT(met_in_air, 0);
}

TEST(DrDepositionTest, EverySequentialDepositOfARandomColumnIsValidAndRepeatable) {
  for (const auto& [seed, order] :
       {std::pair{uint64_t{1}, DrOrder::kSequential}, std::pair{uint64_t{2}, DrOrder::kSequential},
        std::pair{uint64_t{1}, DrOrder::kRandomToRest},
        std::pair{uint64_t{3}, DrOrder::kRandomToRest}}) {
    SCOPED_TRACE(static_cast<int>(order));
    const Container box{3, 4, 4, Boundary::kPeriodic};
    Bed beds[2];
    Supports sups[2] = {Supports::Unsupported(150, 3), Supports::Unsupported(150, 3)};
    for (int copy = 0; copy < 2; ++copy) {
      RandomStream place(seed, StreamId::kInitialPlacement, 0, 0);
      auto bed = PlaceDiluteColumn(box, 150, 0.5, 0.2, place);
      ASSERT_TRUE(bed.ok());
      RandomStream mc(seed, StreamId::kHybridMonteCarlo, 0, 0);
      McCompact(*bed, {}, mc);
      RandomStream rng(seed, StreamId::kBallistic, 0, 0);
      DrParams p;
      p.order = order;
      const DrStats st = DrDeposit(*bed, sups[copy], p, rng);
      EXPECT_FALSE(st.capped);
      const absl::Status valid = CheckDeposit3D(*bed, sups[copy], kBudget);
      ASSERT_TRUE(valid.ok()) << "seed " << seed << ": " << valid;
      beds[copy] = *std::move(bed);
    }
    EXPECT_EQ(beds[0].pos, beds[1].pos);
    EXPECT_EQ(sups[0].of, sups[1].of);
  }
}

// ---- The TappingModel ----

SweepSpec SmallA() {
  return SmallSweep(ModelKind::kA, {3, 4, 4, Boundary::kPeriodic}, 80, {1, 2},
                    {.equilibrate = 1, .average = 2, .every = 1}, 11);
}

TEST(HybridModelTest, EveryTapGivesAValidDepositWithArches) {
  HybridModel m(SmallA(), 0);
  ASSERT_TRUE(m.Prepare().ok());
  ASSERT_TRUE(CheckDeposit3D(m.bed(), *m.supports(), kBudget).ok());
  for (uint32_t tap = 1; tap <= 3; ++tap) {
    ASSERT_TRUE(m.Tap(1 + 2 * 2, tap).ok());
    const absl::Status valid = CheckDeposit3D(m.bed(), *m.supports(), kBudget);
    ASSERT_TRUE(valid.ok()) << "tap " << tap << ": " << valid;
    EXPECT_FALSE(m.last_stats().capped);
    EXPECT_EQ(m.last_compaction().trials, 80 * Param(SmallA(), "mc_sweeps"));
  }
  const Observation o = m.Observe();
  EXPECT_TRUE(o.has_arches);
  EXPECT_GT(o.phi, 0.45);
  EXPECT_LT(o.phi, 0.7405);
  EXPECT_DOUBLE_EQ(o.expansion, 5);
}

TEST(HybridModelTest, TheSameSeedGivesTheSameBedAndACheckpointContinuesBitIdentically) {
  const SweepSpec spec = SmallA();
  HybridModel a(spec, 0), b(spec, 0);
  ASSERT_TRUE(a.Prepare().ok());
  ASSERT_TRUE(b.Prepare().ok());
  ASSERT_TRUE(a.Tap(2, 1).ok());
  ASSERT_TRUE(b.Tap(2, 1).ok());
  EXPECT_EQ(a.SaveState(), b.SaveState());
  const std::string saved = a.SaveState();
  ASSERT_TRUE(a.Tap(3, 2).ok());
  HybridModel c(spec, 0);
  ASSERT_TRUE(c.RestoreState(saved).ok());
  EXPECT_EQ(c.SaveState(), saved);
  ASSERT_TRUE(c.Tap(3, 2).ok());
  EXPECT_EQ(a.bed().pos, c.bed().pos);
  EXPECT_EQ(a.supports()->of, c.supports()->of);
  EXPECT_EQ(a.SaveState(), c.SaveState());
  EXPECT_EQ(a.Observe().phi, c.Observe().phi);
  EXPECT_EQ(a.Observe().arch_sizes, c.Observe().arch_sizes);
  SweepSpec other = spec;
  other.seed = 12;
  HybridModel d(other, 0);
  ASSERT_TRUE(d.Prepare().ok());
  EXPECT_NE(d.bed().pos, b.bed().pos);
}

TEST(HybridModelTest, InSequenceEveryTapIsValidAndACheckpointContinuesBitIdentically) {
  for (int order : {1, 2}) {
    SCOPED_TRACE(order);
    SweepSpec spec = SmallA();
    spec.params["order"] = order;
    HybridModel a(spec, 0), b(spec, 0);
    ASSERT_TRUE(a.Prepare().ok());
    ASSERT_TRUE(b.Prepare().ok());
    for (uint32_t tap = 1; tap <= 2; ++tap) {
      ASSERT_TRUE(a.Tap(1 + tap * tap, tap).ok());
      ASSERT_TRUE(b.Tap(1 + tap * tap, tap).ok());
      const absl::Status valid = CheckDeposit3D(a.bed(), *a.supports(), kBudget);
      ASSERT_TRUE(valid.ok()) << "tap " << tap << ": " << valid;
      EXPECT_FALSE(a.last_stats().capped);
    }
    EXPECT_EQ(a.SaveState(), b.SaveState());
    const std::string saved = a.SaveState();
    ASSERT_TRUE(a.Tap(5, 3).ok());
    HybridModel c(spec, 0);
    ASSERT_TRUE(c.RestoreState(saved).ok());
    ASSERT_TRUE(c.Tap(5, 3).ok());
    EXPECT_EQ(a.SaveState(), c.SaveState());
    // The order is part of the model: the random-step bed differs.
    SweepSpec random_steps = SmallA();
    random_steps.params["order"] = 0;
    HybridModel d(random_steps, 0);
    ASSERT_TRUE(d.Prepare().ok());
    ASSERT_TRUE(d.Tap(2, 1).ok());
    ASSERT_TRUE(d.Tap(5, 2).ok());
    EXPECT_NE(d.bed().pos, b.bed().pos);
  }
}

TEST(HybridModelTest, ACorruptCheckpointIsRefused) {
  HybridModel a(SmallA(), 0);
  ASSERT_TRUE(a.Prepare().ok());
  const std::string saved = a.SaveState();
  HybridModel b(SmallA(), 0);
  EXPECT_FALSE(b.RestoreState(saved.substr(0, saved.size() - 3)).ok());
  EXPECT_FALSE(b.RestoreState(saved + "x").ok());
  std::string bad_tag = saved;
  bad_tag[0] ^= 0x5a;
  EXPECT_FALSE(b.RestoreState(bad_tag).ok());
  // A model of another size refuses it.
  SweepSpec bigger = SmallA();
  bigger.particles = 81;
  HybridModel c(bigger, 0);
  EXPECT_FALSE(c.RestoreState(saved).ok());
}

TEST(HybridModelTest, ATaskRunOfModelAReportsArchesAndResumesBitIdentically) {
  const SweepSpec spec = SmallA();
  ASSERT_TRUE(Validate(spec).ok()) << Validate(spec);
  std::vector<Sample> full;
  ASSERT_TRUE(RunTask(spec, 1, {[&](const Sample& s) { full.push_back(s); }, nullptr}).ok());
  ASSERT_EQ(full.size(), 2u);
  // Resume after the first tap.
  const std::vector<Sample> resumed = SamplesResumedAfterFirstStep(spec, 1);
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    EXPECT_EQ(resumed[i].phi, full[i].phi);
    EXPECT_EQ(resumed[i].arches, full[i].arches);
  }
}

// The final packing exports as model B's does: its recorded supports, three
// columns per sphere, after the arch index.
TEST(HybridModelTest, ThePackingExportsWithThreeSupportsPerSphere) {
  HybridModel m(SmallA(), 0);
  ASSERT_TRUE(m.Prepare().ok());
  const std::string xyz = FormatExtendedXyz(m.bed(), m.supports(), "");
  std::vector<std::string> lines;
  for (size_t at = 0, end; at < xyz.size(); at = end + 1) {
    end = xyz.find('\n', at);
    if (end == std::string::npos) end = xyz.size();
    lines.push_back(xyz.substr(at, end - at));
  }
  ASSERT_GE(lines.size(), 82u);
  EXPECT_EQ(lines[0], "80");
  EXPECT_NE(lines[1].find("pbc=\"T T F\""), std::string::npos) << lines[1];
  for (int i = 0; i < 80; ++i) {
    std::vector<std::string> f;
    for (size_t at = 0, end; at < lines[i + 2].size(); at = end + 1) {
      end = lines[i + 2].find(' ', at);
      if (end == std::string::npos) end = lines[i + 2].size();
      if (end > at) f.push_back(lines[i + 2].substr(at, end - at));
    }
    ASSERT_EQ(f.size(), 9u) << lines[i + 2];  // P x y z r arch s0 s1 s2
    const auto& s = m.supports()->of[i];
    EXPECT_EQ(f[6] + " " + f[7] + " " + f[8],
              std::to_string(s[0]) + " " + std::to_string(s[1]) + " " + std::to_string(s[2]));
  }
}

// A fingerprint of a bed and its supports: FNV-1a over the bit patterns of
// every centre and every support record.
uint64_t Fingerprint(const Bed& bed, const Supports& sup) {
  uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](uint64_t v) {
    for (int b = 0; b < 8; ++b, v >>= 8) h = (h ^ (v & 0xff)) * 1099511628211ull;
  };
  for (int i = 0; i < bed.size(); ++i) {
    for (int a = 0; a < 3; ++a) mix(std::bit_cast<uint64_t>(bed.pos[i][a]));
    for (int k = 0; k < 3; ++k) mix(static_cast<uint64_t>(static_cast<uint32_t>(sup.of[i][k])));
  }
  return h;
}

// paper-A's box and parameters with fewer spheres: a deposit, two taps at
// epsilon 2 (A = 5) and one at epsilon 0.5, pinned bit for bit (recorded
// from main at c8700a3, before the free-fall certificates of issue 19, with
// model A version 1's 200 Metropolis sweeps, given here so that the pin
// holds the algorithm, not the default).
uint64_t PinnedRun(double order, std::vector<int64_t>& moves) {
  SweepSpec spec = *Preset("paper-A");
  spec.particles = 300;
  spec.seed = 19;
  spec.params["order"] = order;
  spec.params["mc_sweeps"] = 200;
  HybridModel m(spec, 2);
  EXPECT_TRUE(m.Prepare().ok());
  moves.push_back(m.last_stats().moves);
  const double expansions[] = {5, 1.25, 5};
  for (uint32_t tap = 1; tap <= 3; ++tap) {
    EXPECT_TRUE(m.Tap(expansions[tap - 1], tap).ok());
    moves.push_back(m.last_stats().moves);
    EXPECT_FALSE(m.last_stats().capped);
  }
  return Fingerprint(m.bed(), *m.supports());
}

TEST(HybridModelTest, PaperAPackingIsPinnedBitForBit) {
  std::vector<int64_t> random_steps, sequential;
  EXPECT_EQ(PinnedRun(0, random_steps), 0x3dbd79d1b970ce7eull);
  EXPECT_THAT(random_steps, testing::ElementsAre(104332, 286340, 14919, 283802));
  EXPECT_EQ(PinnedRun(1, sequential), 0x830ea623521fdf55ull);
  EXPECT_THAT(sequential, testing::ElementsAre(104837, 271239, 14639, 261770));
}

// The certified free falls against the scan of every fall: one deposition
// of an expanded paper-A bed each way, the same bits sphere for sphere. (At
// this size a first version diverged: two falling spheres side by side,
// exactly grazing, each saw the other beside it or in its path depending on
// the rounding of their horizontal distance.)
TEST(DrDepositionTest, CertifiedFreeFallsGiveTheBitsOfTheFullScan) {
  for (DrOrder order : {DrOrder::kRandomSteps, DrOrder::kSequential}) {
    SweepSpec spec = *Preset("paper-A");
    spec.particles = 1000;
    HybridModel m(spec, 0);
    ASSERT_TRUE(m.Prepare().ok());
    Bed bed = m.bed();
    for (Vec3& p : bed.pos) p.z() *= 2.5;
    Bed ref = bed;
    Supports s = Supports::Unsupported(bed.size(), 3), s_ref = s;
    DrParams fast, scan;
    fast.order = scan.order = order;
    scan.scan_every_fall = true;
    RandomStream rng(5, StreamId::kBallistic, 0, 1), rng_ref = rng;
    const DrStats st = DrDeposit(bed, s, fast, rng);
    const DrStats st_ref = DrDeposit(ref, s_ref, scan, rng_ref);
    EXPECT_EQ(st.moves, st_ref.moves);
    EXPECT_EQ(st.falls, st_ref.falls);
    EXPECT_EQ(st.rolls, st_ref.rolls);
    EXPECT_EQ(st.grooves, st_ref.grooves);
    EXPECT_GT(st.rolls, 0);
    for (int i = 0; i < bed.size(); ++i) {
      ASSERT_EQ(bed.pos[i], ref.pos[i]) << "sphere " << i;
      ASSERT_EQ(s.of[i], s_ref.of[i]) << "sphere " << i;
    }
  }
}

TEST(HybridModelTest, ModelAIsAvailableWithTheDocumentedDefaults) {
  EXPECT_TRUE(ModelAvailable(ModelKind::kA));
  EXPECT_EQ(ModelVersion(ModelKind::kA), 2);
  const SweepSpec spec = SmallA();
  EXPECT_EQ(Param(spec, "mc_delta"), 0.1);
  EXPECT_EQ(Param(spec, "mc_temperature"), 0.05);
  EXPECT_EQ(Param(spec, "mc_sweeps"), 2000);
  EXPECT_EQ(Param(spec, "delta"), 0.01);
  EXPECT_EQ(Param(spec, "column_phi"), 0.2);
  EXPECT_EQ(Param(spec, "order"), 1);
  SweepSpec third = spec;
  third.params["order"] = 2;
  EXPECT_TRUE(Validate(third).ok()) << Validate(third);
  third.params["order"] = 3;
  EXPECT_FALSE(Validate(third).ok());
  EXPECT_GT(Param(spec, "max_moves_per_sphere"), 0);
  auto model = MakeModel(spec, 0);
  ASSERT_TRUE(model.ok()) << model.status();
}



// A random sphere to rest can reach a place where it is held on two
// supports, one of them unstable, that the three-point rule cannot keep:
// the groove releases one support and the roll on the other meets it again
// at once, every step of zero length. Only the unstable support moving can
// end that, so the sphere's turn ends and the next draw comes (before, this
// deposition ran to its move cap: 1.2 M moves, 0.5 M of them zero-length,
// sphere 154 between 202 and 366). The other two orders pass it as they did.
TEST(DrDepositionTest, ARandomSphereHeldByAnUnstableSupportYieldsItsTurn) {
  constexpr double kStuck[][3] = {
#include "sim/models/drop_and_roll/stuck_bed_testdata.inc"
  };
  std::vector<Vec3> pos;
  for (const auto& c : kStuck) pos.emplace_back(c[0], c[1], c[2]);
  ASSERT_EQ(pos.size(), 400u);
  const Container box{3, 5, 5, Boundary::kPeriodic};
  for (const DrOrder order : {DrOrder::kRandomToRest, DrOrder::kRandomSteps, DrOrder::kSequential}) {
    SCOPED_TRACE(static_cast<int>(order));
    Bed bed = MakeBed(pos, box);
    Supports s = Supports::Unsupported(bed.size(), 3);
    RandomStream rng(2008, StreamId::kBallistic, 2, 22);
    DrParams p;
    p.order = order;
    p.max_moves = 1200000;
    int longest_idle = 0, idle = 0, last = -1;
    const DrStats st = DrDeposit(bed, s, p, rng, [&](int id, const Vec3& from, const Vec3& to) {
      idle = (id == last && from == to) ? idle + 1 : 0;
      last = id;
      longest_idle = std::max(longest_idle, idle);
    });
    EXPECT_FALSE(st.capped) << st.moves << " moves, " << st.zero_moves << " zero-length";
    const absl::Status valid = CheckDeposit3D(bed, s, kBudget);
    EXPECT_TRUE(valid.ok()) << valid;
    if (order == DrOrder::kRandomToRest) {
      EXPECT_LE(longest_idle, 16);
    }
  }
}

}  // namespace
}  // namespace tapsim::sim::drop_and_roll
