#include "sim/analysis/arches.h"

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "sim/analysis/supports.h"

namespace tapsim::sim {
namespace {

using Slots = std::array<int, kMaxSupports>;

// Monodisperse disks (d = 1) at the given (x, z).
Bed Disks(Boundary boundary, double width, const std::vector<std::pair<double, double>>& xz) {
  Bed bed;
  bed.container = Container{.dim = 2, .width = width, .boundary = boundary};
  for (const auto& [x, z] : xz) {
    bed.pos.emplace_back(x, 0, z);
    bed.radius.push_back(0.5);
  }
  return bed;
}

Supports GeometricOrDie(const Bed& bed) {
  absl::StatusOr<Supports> s = GeometricSupports(bed);
  EXPECT_TRUE(s.ok()) << s.status();
  return s.ok() ? *std::move(s) : Supports::Unsupported(bed.size(), bed.dim());
}

Supports Given(int dim, const std::vector<Slots>& of) {
  Supports s;
  s.dim = dim;
  s.of = of;
  EXPECT_TRUE(ValidateSupports(s).ok()) << ValidateSupports(s);
  return s;
}

// Two disks U1, U2 leaning on each other over the gap between two floor disks
// L1, L2, each also resting on its own floor disk. The contacts are exact:
// U1 - L1 = (0.8, 0.6), U2 - U1 = (1, 0), L2 - U2 = (0.8, -0.6).
// Indices: L1 0, L2 1, U1 2, U2 3.
std::vector<std::pair<double, double>> LeaningPair(double shift = 0) {
  return {{2.0 + shift, 0.5}, {4.6 + shift, 0.5}, {2.8 + shift, 1.1}, {3.8 + shift, 1.1}};
}

TEST(ArchesTest, TwoDisksLeaningOverAGapFormOneArchOfTwo) {
  const Supports s = GeometricOrDie(Disks(Boundary::kWalls, 10, LeaningPair()));
  EXPECT_TRUE(s.OnFloor(0));
  EXPECT_TRUE(s.OnFloor(1));
  EXPECT_EQ(s.of[2], (Slots{0, 3, kNone}));  // U1: L1 on its left, U2 on its right
  EXPECT_EQ(s.of[3], (Slots{2, 1, kNone}));
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.particles_in_arches, 2);
  EXPECT_EQ(a.size_counts, (std::map<int, int64_t>{{2, 1}}));
  EXPECT_EQ(a.arch_of, (std::vector<int>{-1, -1, 0, 0}));
  EXPECT_DOUBLE_EQ(a.mean_arch_size, 2.0);
  EXPECT_DOUBLE_EQ(a.fraction_in_arches(), 0.5);
}

TEST(ArchesTest, PullingThePairApartLeavesNoArch) {
  auto xz = LeaningPair();
  xz[3].first += 0.01;  // U2 no longer touches U1: both are left with one contact
  const Supports s = GeometricOrDie(Disks(Boundary::kWalls, 10, xz));
  EXPECT_FALSE(s.IsStable(2));
  EXPECT_FALSE(s.IsStable(3));
  EXPECT_EQ(FindArches(s).arches, 0);
}

TEST(ArchesTest, PairAcrossThePeriodicBoundary) {
  // The same arch shifted so that U1 (x = 5.5) and U2 (x = 0.5) touch across
  // x = 0 = 6; L2 sits at 1.3 after wrapping.
  const double width = 6;
  auto xz = LeaningPair(2.7);
  for (auto& [x, z] : xz) x = Container::Wrap(x, width);
  ASSERT_LT(xz[3].first, 1.0);
  const Supports s = GeometricOrDie(Disks(Boundary::kPeriodic, width, xz));
  EXPECT_EQ(s.of[2], (Slots{0, 3, kNone}));
  EXPECT_EQ(s.of[3], (Slots{2, 1, kNone}));
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.arch_of, (std::vector<int>{-1, -1, 0, 0}));
}

TEST(ArchesTest, DisksOnTheFloorFormNone) {
  // A full row, touching each other and both walls.
  const Supports s = GeometricOrDie(
      Disks(Boundary::kWalls, 5, {{0.5, 0.5}, {1.5, 0.5}, {2.5, 0.5}, {3.5, 0.5}, {4.5, 0.5}}));
  for (int i = 0; i < s.size(); ++i) EXPECT_TRUE(s.OnFloor(i)) << i;
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 0);
  EXPECT_EQ(a.particles_in_arches, 0);
  EXPECT_TRUE(a.size_counts.empty());
  EXPECT_EQ(a.arch_of, std::vector<int>(5, -1));
  EXPECT_TRUE(std::isnan(a.mean_arch_size));  // no arch: no size (see MeanArchSize)
  EXPECT_EQ(a.fraction_in_arches(), 0.0);
}

TEST(ArchesTest, StablePyramidHasNoArch) {
  // Every upper disk rests on two lower ones; none supports its supporter.
  const double h = std::sqrt(3.0) / 2;
  const Supports s = GeometricOrDie(
      Disks(Boundary::kWalls, 10,
            {{1, 0.5}, {2, 0.5}, {3, 0.5}, {1.5, 0.5 + h}, {2.5, 0.5 + h}, {2, 0.5 + 2 * h}}));
  EXPECT_EQ(s.of[3], (Slots{0, 1, kNone}));
  EXPECT_EQ(s.of[4], (Slots{1, 2, kNone}));
  EXPECT_EQ(s.of[5], (Slots{3, 4, kNone}));
  EXPECT_EQ(FindArches(s).arches, 0);
}

TEST(ArchesTest, ChainOfThreeMutuallyStableDisksFormsOneArchOfThree) {
  // La -> A = (0.6, 0.8), A -> B = (0.8, 0.6), B -> C = (0.8, -0.6),
  // C -> Lc = (0.6, -0.8): B is the keystone, A and C lean on it and on La, Lc.
  // Indices: La 0, A 1, B 2, C 3, Lc 4.
  const Supports s = GeometricOrDie(
      Disks(Boundary::kWalls, 10, {{1, 0.5}, {1.6, 1.3}, {2.4, 1.9}, {3.2, 1.3}, {3.8, 0.5}}));
  EXPECT_EQ(s.of[1], (Slots{0, 2, kNone}));
  EXPECT_EQ(s.of[2], (Slots{1, 3, kNone}));
  EXPECT_EQ(s.of[3], (Slots{2, 4, kNone}));
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.particles_in_arches, 3);
  EXPECT_EQ(a.size_counts, (std::map<int, int64_t>{{3, 1}}));
  EXPECT_EQ(a.arch_of, (std::vector<int>{-1, 0, 0, 0, -1}));
  EXPECT_DOUBLE_EQ(a.mean_arch_size, 3.0);
}

TEST(ArchesTest, ArchOnASideWall) {
  // U1 leans on the left wall and on U2, which rests on L2 on the floor:
  // U1 -> U2 = (0.8, -0.6), U2 -> L2 = (0.6, -0.8). Indices: U1 0, U2 1, L2 2.
  const Supports s =
      GeometricOrDie(Disks(Boundary::kWalls, 5, {{0.5, 1.9}, {1.3, 1.3}, {1.9, 0.5}}));
  EXPECT_EQ(s.of[0], (Slots{kLeftWall, 1, kNone}));
  EXPECT_EQ(s.of[1], (Slots{0, 2, kNone}));
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.size_counts, (std::map<int, int64_t>{{2, 1}}));  // the wall is no member
  EXPECT_EQ(a.arch_of, (std::vector<int>{0, 0, -1}));
}

TEST(ArchesTest, TwoSpheresSupportingEachOtherFormOneArch3D) {
  // U1 and U2 touch along x; each rests on two floor spheres, at
  // (-0.48, -+0.6, -0.64) from U1 and (0.48, -+0.6, -0.64) from U2.
  // Indices: L1a 0, L1b 1, L2a 2, L2b 3, U1 4, U2 5.
  Bed bed;
  bed.container = Container{.dim = 3, .width = 6, .depth = 6, .boundary = Boundary::kPeriodic};
  const Vec3 u1(2.5, 3, 0.5 + 0.64), u2(3.5, 3, 0.5 + 0.64);
  bed.pos = {u1 + Vec3(-0.48, -0.6, -0.64),
             u1 + Vec3(-0.48, 0.6, -0.64),
             u2 + Vec3(0.48, -0.6, -0.64),
             u2 + Vec3(0.48, 0.6, -0.64),
             u1,
             u2};
  bed.radius.assign(6, 0.5);
  const Supports s = GeometricOrDie(bed);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s.of[i], (Slots{kFloor, kFloor, kFloor})) << i;
  EXPECT_EQ(s.of[4], (Slots{0, 1, 5}));
  EXPECT_EQ(s.of[5], (Slots{2, 3, 4}));
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.arch_of, (std::vector<int>{-1, -1, -1, -1, 0, 0}));
}

// ---- Supports given directly: the union-find alone ----

TEST(ArchesTest, MutualTriangleIsOneArch) {
  // 2D: each of 0, 1, 2 is supported by the other two (a cycle of mutual pairs).
  const ArchStats a = FindArches(Given(2, {{1, 2, kNone}, {0, 2, kNone}, {0, 1, kNone}}));
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.size_counts, (std::map<int, int64_t>{{3, 1}}));
}

TEST(ArchesTest, CycleOfMutualPairsIn3D) {
  // 1, 2, 3 support each other pairwise and all rest on 0, which is on the
  // floor; 4 rests on 1, 2, 3 without supporting any of them.
  const ArchStats a =
      FindArches(Given(3, {{kFloor, kFloor, kFloor}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}, {1, 2, 3}}));
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.particles_in_arches, 3);
  EXPECT_EQ(a.arch_of, (std::vector<int>{-1, 0, 0, 0, -1}));
}

TEST(ArchesTest, OneWaySupportsJoinNothing) {
  // 1 rests on 0 and the wall, 2 on 1 and 0: a stable stack, no mutual pair.
  const ArchStats a =
      FindArches(Given(2, {{kFloor, kFloor, kNone}, {kLeftWall, 0, kNone}, {1, 0, kNone}}));
  EXPECT_EQ(a.arches, 0);
  EXPECT_EQ(a.arch_of, std::vector<int>(3, -1));
}

TEST(ArchesTest, ArchesAreNumberedBySmallestMember) {
  // Arch {2, 5} and arch {1, 3, 7} (the chain 7 - 1 - 3); 0, 4, 6 on the floor.
  const Slots floor{kFloor, kFloor, kNone};
  const ArchStats a = FindArches(Given(2, {floor,
                                           {3, 7, kNone},
                                           {5, 0, kNone},
                                           {1, 4, kNone},
                                           floor,
                                           {2, 6, kNone},
                                           floor,
                                           {1, 6, kNone}}));
  EXPECT_EQ(a.arches, 2);
  EXPECT_EQ(a.particles_in_arches, 5);
  EXPECT_EQ(a.arch_of, (std::vector<int>{-1, 0, 1, 0, -1, 1, -1, 0}));
  EXPECT_EQ(a.size_counts, (std::map<int, int64_t>{{2, 1}, {3, 1}}));
  EXPECT_DOUBLE_EQ(a.mean_arch_size, (4.0 + 9.0) / (2.0 + 3.0));
}

TEST(ArchesTest, LongChainJoinedInAnyOrder) {
  // A chain of 10 mutual pairs whose indices are scrambled, closed by walls.
  const int n = 10;
  const std::vector<int> at = {7, 2, 9, 0, 5, 3, 8, 1, 6, 4};  // chain position k -> index
  std::vector<Slots> of(n);
  for (int k = 0; k < n; ++k) {
    of[at[k]] = {k > 0 ? at[k - 1] : kLeftWall, k + 1 < n ? at[k + 1] : kRightWall, kNone};
  }
  const ArchStats a = FindArches(Given(2, of));
  EXPECT_EQ(a.arches, 1);
  EXPECT_EQ(a.size_counts, (std::map<int, int64_t>{{10, 1}}));
  EXPECT_EQ(a.arch_of, std::vector<int>(n, 0));
  EXPECT_DOUBLE_EQ(a.mean_arch_size, 10.0);
}

TEST(ArchesTest, PartialSupportsStillJoin) {
  // Rule 2 asks only that each be a support of the other: a model's record
  // mid-deposition (one support each) is read as it is.
  const ArchStats a = FindArches(Given(2, {{1, kNone, kNone}, {kNone, 0, kNone}}));
  EXPECT_EQ(a.arches, 1);
}

TEST(ArchesTest, StrayIdsJoinNothing) {
  Supports s = Supports::Unsupported(2, 2);
  s.of[0] = {1, 7, kNone};      // 7: no such particle
  s.of[1] = {1, kNone, kNone};  // itself
  EXPECT_FALSE(ValidateSupports(s).ok());
  const ArchStats a = FindArches(s);
  EXPECT_EQ(a.arches, 0);
  EXPECT_EQ(a.arch_of, (std::vector<int>{-1, -1}));
}

TEST(ArchesTest, EmptyBed) {
  const ArchStats a = FindArches(Supports::Unsupported(0, 3));
  EXPECT_EQ(a.arches, 0);
  EXPECT_TRUE(a.arch_of.empty());
  EXPECT_TRUE(std::isnan(a.mean_arch_size));
  EXPECT_EQ(a.fraction_in_arches(), 0.0);
}

// ---- The mean-size formula ----

TEST(MeanArchSizeTest, SecondMomentOverFirst) {
  // n(2) = 3, n(3) = 1: (4*3 + 9*1) / (2*3 + 3*1) = 21/9.
  EXPECT_DOUBLE_EQ(MeanArchSize({{2, 3}, {3, 1}}), 21.0 / 9.0);
  EXPECT_DOUBLE_EQ(MeanArchSize({{4, 2}}), 4.0);
  EXPECT_DOUBLE_EQ(MeanArchSize({{2, 1}, {10, 1}}), 104.0 / 12.0);
}

TEST(MeanArchSizeTest, SizesBelowTwoAreIgnored) {
  EXPECT_DOUBLE_EQ(MeanArchSize({{0, 4}, {1, 5}, {2, 3}, {3, 1}}), 21.0 / 9.0);
  EXPECT_TRUE(std::isnan(MeanArchSize({{1, 5}})));
}

TEST(MeanArchSizeTest, NoArchesIsNaN) {
  EXPECT_TRUE(std::isnan(MeanArchSize({})));
  EXPECT_TRUE(std::isnan(MeanArchSize({{2, 0}, {5, 0}})));
}

TEST(MeanArchSizeTest, LargeCountsStayExact) {
  // Per-point accumulation over many taps.
  EXPECT_DOUBLE_EQ(MeanArchSize({{2, 3'000'000'000LL}, {3, 1'000'000'000LL}}), 21.0 / 9.0);
}

// ---- The wedge diagnostic (WithoutHighMutualLinks) ----

// Spheres (d = 1) in a periodic 3 x 3 box at the given centres.
Bed Spheres(const std::vector<Vec3>& centres) {
  Bed bed;
  bed.container = Container{.dim = 3, .width = 3, .depth = 3, .boundary = Boundary::kPeriodic};
  for (const Vec3& c : centres) {
    bed.pos.push_back(c);
    bed.radius.push_back(0.5);
  }
  return bed;
}

// Spheres 2 and 3 lean on each other level (their contact at the height of
// both centres), each also on two floor spheres (0, 1 and 4, 5): hand-built
// records, the geometry is only what the cut reads.
TEST(ArchesTest, ALevelPairIsCountedAtEveryCutHeight) {
  const Bed bed = Spheres({Vec3(0.5, 1, 0.5), Vec3(0.5, 2, 0.5), Vec3(1, 1.5, 1.2),
                           Vec3(2, 1.5, 1.2), Vec3(2.5, 1, 0.5), Vec3(2.5, 2, 0.5)});
  const Supports s = Given(3, {{kFloor, kFloor, kFloor},
                               {kFloor, kFloor, kFloor},
                               {0, 1, 3},
                               {2, 4, 5},
                               {kFloor, kFloor, kFloor},
                               {kFloor, kFloor, kFloor}});
  ASSERT_EQ(FindArches(s).arches, 1);
  for (double h : {0.0, 0.05, 0.1, 0.2, 0.3}) {
    SCOPED_TRACE(h);
    const Supports cut = WithoutHighMutualLinks(bed, s, h);
    EXPECT_EQ(cut.of, s.of);
    const ArchStats a = FindArches(cut);
    EXPECT_EQ(a.arches, 1);
    EXPECT_EQ(a.particles_in_arches, 2);
  }
}

// A wedge: sphere 1 is held by sphere 2, whose centre is 0.7 d above its
// own, so their contact lies 0.35 d above sphere 1's centre; 2 rests on 1
// too. Counted up to a cut of 0.35 d, dropped at 0.3 (and below); across a
// periodic boundary the same.
TEST(ArchesTest, AWedgePointThreeFiveAboveIsDroppedAtACutOfPointThree) {
  const double dx = std::sqrt(1 - 0.7 * 0.7);
  for (double x0 : {1.0, 2.9}) {
    SCOPED_TRACE(x0);
    // Sphere 1 on sphere 0; sphere 2 up and to the right by dx (wrapped).
    const Bed bed = Spheres(
        {Vec3(x0, 1.5, 0.5), Vec3(x0, 1.5, 1.5), Vec3(Container::WrapNear(x0 + dx, 3), 1.5, 2.2)});
    const Supports s = Given(3, {{kFloor, kFloor, kFloor}, {0, 2, kNone}, {1, kNone, kNone}});
    ASSERT_EQ(FindArches(s).arches, 1);
    for (double h : {0.35 + 1e-9, 0.4, 1.0}) {
      SCOPED_TRACE(h);
      EXPECT_EQ(FindArches(WithoutHighMutualLinks(bed, s, h)).arches, 1);
    }
    for (double h : {0.0, 0.05, 0.1, 0.2, 0.3, 0.34}) {
      SCOPED_TRACE(h);
      const Supports cut = WithoutHighMutualLinks(bed, s, h);
      EXPECT_EQ(FindArches(cut).arches, 0);
      // Only the lower sphere's slot of the upper one is emptied.
      EXPECT_EQ(cut.of[1], (Slots{0, kNone, kNone}));
      EXPECT_EQ(cut.of[2], s.of[2]);
      EXPECT_EQ(cut.of[0], s.of[0]);
    }
  }
}

}  // namespace
}  // namespace tapsim::sim
