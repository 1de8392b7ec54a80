#include "sim/analysis/packing_xyz.h"

#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "sim/analysis/arches.h"

namespace tapsim::sim {
namespace {

using Slots = std::array<int, kMaxSupports>;

Bed Disks(Boundary boundary, double width, const std::vector<std::pair<double, double>>& xz) {
  Bed bed;
  bed.container = Container{.dim = 2, .width = width, .boundary = boundary};
  for (const auto& [x, z] : xz) {
    bed.pos.emplace_back(x, 0, z);
    bed.radius.push_back(0.5);
  }
  return bed;
}

std::vector<std::string> Lines(const std::string& text) {
  return absl::StrSplit(text, '\n');
}

// Two disks leaning on each other over the gap between two floor disks (one
// arch of two, as in arches_test.cc), and a disk held by the left wall and
// the first floor disk (its geometry is not checked here: only the record).
TEST(PackingXyzTest, TwoDimensionalBedWithSupportsGivesArchAndSupportColumns) {
  const Bed bed = Disks(Boundary::kWalls, 10, {{2.0, 0.5}, {4.6, 0.5}, {2.8, 1.1}, {3.8, 1.1},
                                               {0.5, 1.3}});
  Supports s = Supports::Unsupported(5, 2);
  s.SetFloor(0);
  s.SetFloor(1);
  s.of[2] = Slots{0, 3, kNone};
  s.of[3] = Slots{2, 1, kNone};
  s.of[4] = Slots{kLeftWall, 0, kNone};
  ASSERT_EQ(FindArches(s).arches, 1);

  const std::string xyz = FormatExtendedXyz(bed, &s, "point=3 epsilon=0.5 model=B taps=120");
  EXPECT_EQ(xyz,
            "5\n"
            "Lattice=\"10 0 0 0 1 0 0 0 1.8\" "
            "Properties=species:S:1:pos:R:3:radius:R:1:arch:I:1:support1:I:1:support2:I:1 "
            "pbc=\"F F F\" support_codes=\"-1:none -2:floor -3:left_wall -4:right_wall\" "
            "point=3 epsilon=0.5 model=B taps=120\n"
            "X 2 0 0.5 0.5 -1 -2 -2\n"
            "X 4.6 0 0.5 0.5 -1 -2 -2\n"
            "X 2.8 0 1.1 0.5 0 0 3\n"
            "X 3.8 0 1.1 0.5 0 2 1\n"
            "X 0.5 0 1.3 0.5 -1 -3 0\n");
}

TEST(PackingXyzTest, PeriodicTwoDimensionalBedIsPeriodicInXOnly) {
  Bed bed = Disks(Boundary::kPeriodic, 6, {{0.25, 0.5}});
  const std::vector<std::string> lines = Lines(FormatExtendedXyz(bed, nullptr, ""));
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[1],
            "Lattice=\"6 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1 "
            "pbc=\"T F F\"");
}

// Three spheres on the floor carry a fourth: no arch (the floor spheres are
// not supported by it), three support columns.
TEST(PackingXyzTest, ThreeDimensionalBedHasThreeSupportColumnsAndItsDepth) {
  Bed bed;
  bed.container = Container{.dim = 3, .width = 4, .depth = 5, .boundary = Boundary::kPeriodic};
  bed.pos = {Vec3(1, 1, 0.5), Vec3(2, 1, 0.5), Vec3(1.5, 1.8660254037844386, 0.5),
             Vec3(1.5, 1.2886751345948129, 1.3125)};
  bed.radius = {0.5, 0.5, 0.5, 0.5};
  Supports s = Supports::Unsupported(4, 3);
  for (int i = 0; i < 3; ++i) s.SetFloor(i);
  s.of[3] = Slots{0, 1, 2};

  const std::vector<std::string> lines = Lines(FormatExtendedXyz(bed, &s, "point=0 model=A"));
  ASSERT_EQ(lines.size(), 7u);  // N, comment, 4 particles, the final empty piece
  EXPECT_EQ(lines[0], "4");
  EXPECT_EQ(lines[1],
            "Lattice=\"4 0 0 0 5 0 0 0 1.8125\" "
            "Properties=species:S:1:pos:R:3:radius:R:1:arch:I:1:support1:I:1:support2:I:1:"
            "support3:I:1 pbc=\"T T F\" "
            "support_codes=\"-1:none -2:floor -3:left_wall -4:right_wall\" point=0 model=A");
  EXPECT_EQ(lines[2], "X 1 1 0.5 0.5 -1 -2 -2 -2");
  EXPECT_EQ(lines[4], "X 1.5 1.8660254037844386 0.5 0.5 -1 -2 -2 -2");
  EXPECT_EQ(lines[5], "X 1.5 1.2886751345948129 1.3125 0.5 -1 0 1 2");
  EXPECT_EQ(lines[6], "");
}

// Model C records no supports: positions and radii only, no support codes.
TEST(PackingXyzTest, WithoutSupportsOnlyPositionsAndRadii) {
  Bed bed = Disks(Boundary::kWalls, 12.39, {{0.1 + 0.2, 0.5}, {1.5, 0.5}});
  bed.radius[1] = 0.45;
  const std::string xyz = FormatExtendedXyz(bed, nullptr, "point=0 model=C");
  EXPECT_EQ(xyz,
            "2\n"
            "Lattice=\"12.39 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1 "
            "pbc=\"F F F\" point=0 model=C\n"
            "X 0.30000000000000004 0 0.5 0.5\n"
            "X 1.5 0 0.5 0.45\n");
}

TEST(PackingXyzTest, SupportsOfAnotherSizeAreLeftOut) {
  const Bed bed = Disks(Boundary::kWalls, 10, {{2.0, 0.5}, {4.6, 0.5}});
  const Supports s = Supports::Unsupported(3, 2);
  EXPECT_EQ(FormatExtendedXyz(bed, &s, ""), FormatExtendedXyz(bed, nullptr, ""));
}

TEST(PackingXyzTest, EmptyBedHasACountOfZeroAndAUnitHeight) {
  const Bed bed = Disks(Boundary::kWalls, 3, {});
  EXPECT_EQ(FormatExtendedXyz(bed, nullptr, ""),
            "0\nLattice=\"3 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1 "
            "pbc=\"F F F\"\n");
}

}  // namespace
}  // namespace tapsim::sim
