#include "client/packing_file.h"

#include <array>
#include <cstring>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/analysis/arches.h"
#include "sim/analysis/packing_xyz.h"
#include "sim/analysis/supports.h"

namespace tapsim::client {
namespace {

using ::testing::HasSubstr;

ContainerChoice Choice(int dim, double width, double depth, const std::string& boundary) {
  ContainerChoice c;
  c.dim = dim;
  c.width = width;
  c.depth = depth;
  c.boundary = boundary;
  return c;
}

TEST(PackingFileTest, Csv2DWithRadius) {
  absl::StatusOr<Packing> p = ParsePacking("x,z,r\n2,0.5,0.5\n\n# note\n4.6, 0.5 ,0.5\r\n", "a.csv");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->dim, 2);
  ASSERT_EQ(p->pos.size(), 2u);
  EXPECT_EQ(p->pos[1], sim::Vec3(4.6, 0, 0.5));
  EXPECT_EQ(p->radius[1], 0.5);
  EXPECT_EQ(p->line[1], 5);
  absl::StatusOr<sim::Bed> bed = MakeBed(*p, {});
  ASSERT_TRUE(bed.ok()) << bed.status();
  EXPECT_EQ(bed->dim(), 2);
  EXPECT_EQ(bed->container.boundary, sim::Boundary::kWalls);
  EXPECT_DOUBLE_EQ(bed->container.width, 5.1);  // max(x + r)
}

TEST(PackingFileTest, Csv3DWithDiameterAndOtherColumns) {
  absl::StatusOr<Packing> p = ParsePacking("id,X,Y,Z,D\n0,1,2,3,1\n1,2,2,3,2\n", "b.csv");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->dim, 3);
  EXPECT_EQ(p->pos[1], sim::Vec3(2, 2, 3));
  EXPECT_EQ(p->radius[1], 1.0);
  EXPECT_FALSE(MakeBed(*p, {}).ok());  // 3D needs the periods
  absl::StatusOr<sim::Bed> bed = MakeBed(*p, Choice(0, 5, 1.5, ""));
  ASSERT_TRUE(bed.ok()) << bed.status();
  EXPECT_EQ(bed->dim(), 3);
  EXPECT_DOUBLE_EQ(bed->pos[0].y(), 0.5);  // wrapped into [0, depth)
}

TEST(PackingFileTest, ExtendedXyz) {
  const std::string text =
      "2\n"
      "Lattice=\"8 0 0 0 6 0 0 0 20\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T F\"\n"
      "Si 1 2 0.5 0.5\n"
      "Si 2 2 0.5 0.5\n";
  absl::StatusOr<Packing> p = ParsePacking(text, "c.xyz");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->dim, 3);
  EXPECT_EQ(p->pos[1], sim::Vec3(2, 2, 0.5));
  EXPECT_EQ(p->lattice_width, 8.0);
  EXPECT_EQ(p->lattice_depth, 6.0);
  absl::StatusOr<sim::Bed> bed = MakeBed(*p, {});
  ASSERT_TRUE(bed.ok()) << bed.status();
  EXPECT_DOUBLE_EQ(bed->container.width, 8);
  EXPECT_DOUBLE_EQ(bed->container.depth, 6);
}

TEST(PackingFileTest, ExtendedXyzWithZeroYIs2D) {
  absl::StatusOr<Packing> p =
      ParsePacking("1\nProperties=pos:R:3:diameter:R:1\n1 0 0.5 1\n", "d.xyz");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->dim, 2);
  EXPECT_EQ(p->radius[0], 0.5);
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// What tapsim writes (sim/analysis/packing_xyz.h), tapsim reads back: the
// same doubles bit for bit, the container's width (and depth), and its
// periodicity from pbc.
TEST(PackingFileTest, ExtendedXyzOfFormatExtendedXyzRoundTripsBitForBit) {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 2, .width = 12.39, .boundary = sim::Boundary::kPeriodic};
  bed.pos = {sim::Vec3(0.1 + 0.2, 0, 0.5), sim::Vec3(1.0 / 3, 0, 1.4142135623730951),
             sim::Vec3(12.389999999999999, 0, 2e-3 + 0.5)};
  bed.radius = {0.5, 0.45 + 1e-17, 0.5000000000000001};
  sim::Supports s = sim::Supports::Unsupported(3, 2);
  s.SetFloor(0);
  s.of[1] = {0, sim::kRightWall, sim::kNone};
  const std::vector<const sim::Supports*> records = {nullptr, &s};
  for (const sim::Supports* supports : records) {
    const std::string text = sim::FormatExtendedXyz(bed, supports, "point=0 model=C taps=3");
    absl::StatusOr<Packing> p = ParsePacking(text, "point-0.xyz");
    ASSERT_TRUE(p.ok()) << p.status() << "\n" << text;
    EXPECT_EQ(p->dim, 2);
    ASSERT_EQ(p->pos.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      for (int a = 0; a < 3; ++a) EXPECT_TRUE(SameBits(p->pos[i][a], bed.pos[i][a])) << i << a;
      EXPECT_TRUE(SameBits(p->radius[i], bed.radius[i])) << i;
    }
    ASSERT_TRUE(p->lattice_width.has_value());
    EXPECT_TRUE(SameBits(*p->lattice_width, 12.39));
    EXPECT_EQ(p->periodic_x, true);
    absl::StatusOr<sim::Bed> back = MakeBed(*p, {});
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->container.boundary, sim::Boundary::kPeriodic);
    EXPECT_EQ(back->container.width, 12.39);
  }
}

TEST(PackingFileTest, ExtendedXyzOfA3DBedKeepsWidthAndDepth) {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 3, .width = 4.5, .depth = 3.25,
                                 .boundary = sim::Boundary::kPeriodic};
  bed.pos = {sim::Vec3(0.7, 2.9, 0.5), sim::Vec3(4.4, 0.1, 0.51)};
  bed.radius = {0.5, 0.5};
  absl::StatusOr<Packing> p = ParsePacking(sim::FormatExtendedXyz(bed, nullptr, ""), "3d.xyz");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->dim, 3);
  EXPECT_EQ(p->lattice_width, 4.5);
  EXPECT_EQ(p->lattice_depth, 3.25);
  EXPECT_EQ(p->pos[1], bed.pos[1]);
  absl::StatusOr<sim::Bed> back = MakeBed(*p, {});
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->container.depth, 3.25);
}

// The arches of a written packing, found again from its geometry alone, are
// those its recorded supports give: two disks leaning over a gap, one arch.
TEST(PackingFileTest, WrittenPackingGivesTheArchesOfItsSupports) {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 2, .width = 10, .boundary = sim::Boundary::kWalls};
  bed.pos = {sim::Vec3(2.0, 0, 0.5), sim::Vec3(4.6, 0, 0.5), sim::Vec3(2.8, 0, 1.1),
             sim::Vec3(3.8, 0, 1.1)};
  bed.radius = {0.5, 0.5, 0.5, 0.5};
  sim::Supports recorded = sim::Supports::Unsupported(4, 2);
  recorded.SetFloor(0);
  recorded.SetFloor(1);
  recorded.of[2] = {0, 3, sim::kNone};
  recorded.of[3] = {2, 1, sim::kNone};
  absl::StatusOr<Packing> p =
      ParsePacking(sim::FormatExtendedXyz(bed, &recorded, "point=0 model=B"), "arch.xyz");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->periodic_x, false);
  absl::StatusOr<sim::Bed> back = MakeBed(*p, {});
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->container.boundary, sim::Boundary::kWalls);
  absl::StatusOr<sim::Supports> found = sim::GeometricSupports(*back);
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_EQ(sim::FindArches(*found).arches, sim::FindArches(recorded).arches);
  EXPECT_EQ(sim::FindArches(*found).arch_of, sim::FindArches(recorded).arch_of);
}

// The support columns FormatExtendedXyz writes read back as the record, in
// 2D and 3D; a file without them has none.
TEST(PackingFileTest, ExtendedXyzSupportColumnsAreTheRecord) {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 2, .width = 10, .boundary = sim::Boundary::kWalls};
  bed.pos = {sim::Vec3(0.5, 0, 0.5), sim::Vec3(1.5, 0, 0.5), sim::Vec3(1, 0, 1.37),
             sim::Vec3(9.5, 0, 0.9)};
  bed.radius = {0.5, 0.5, 0.5, 0.5};
  sim::Supports s = sim::Supports::Unsupported(4, 2);
  s.SetFloor(0);
  s.SetFloor(1);
  s.of[2] = {0, 1, sim::kNone};
  s.of[3] = {sim::kRightWall, sim::kNone, sim::kNone};
  absl::StatusOr<Packing> p = ParsePacking(sim::FormatExtendedXyz(bed, &s, ""), "2d.xyz");
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_TRUE(p->supports.has_value());
  EXPECT_EQ(*p->supports, s.of);
  p = ParsePacking(sim::FormatExtendedXyz(bed, nullptr, ""), "bare.xyz");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_FALSE(p->supports.has_value());

  bed.container = sim::Container{.dim = 3, .width = 4, .depth = 4,
                                 .boundary = sim::Boundary::kPeriodic};
  bed.pos = {sim::Vec3(1, 1, 0.5), sim::Vec3(2, 1, 0.5), sim::Vec3(1.5, 2, 0.5),
             sim::Vec3(1.5, 1.3, 1.3)};
  sim::Supports s3 = sim::Supports::Unsupported(4, 3);
  for (int i = 0; i < 3; ++i) s3.SetFloor(i);
  s3.of[3] = {0, 1, 2};
  p = ParsePacking(sim::FormatExtendedXyz(bed, &s3, ""), "3d.xyz");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->dim, 3);
  ASSERT_TRUE(p->supports.has_value());
  EXPECT_EQ(*p->supports, s3.of);
}

TEST(PackingFileTest, BadPbcIsRefused) {
  const std::string head = "1\nProperties=species:S:1:pos:R:3:radius:R:1 pbc=\"";
  EXPECT_FALSE(ParsePacking(head + "T F\"\nP 1 0 0.5 0.5\n", "f").ok());
  EXPECT_FALSE(ParsePacking(head + "yes no no\"\nP 1 0 0.5 0.5\n", "f").ok());
  absl::StatusOr<Packing> p = ParsePacking(head + "1 0 0\"\nP 1 0 0.5 0.5\n", "f");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->periodic_x, true);
  absl::StatusOr<sim::Bed> walls = MakeBed(*p, Choice(0, 4, 0, "walls"));  // the flag wins
  ASSERT_TRUE(walls.ok()) << walls.status();
  EXPECT_EQ(walls->container.boundary, sim::Boundary::kWalls);
}

void ExpectBad(const std::string& text, const std::string& where, const std::string& what) {
  absl::StatusOr<Packing> p = ParsePacking(text, "f");
  ASSERT_FALSE(p.ok()) << text;
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr(where)) << text;
  EXPECT_THAT(p.status().message(), HasSubstr(what)) << text;
}

TEST(PackingFileTest, RefusesMalformedInputWithTheLine) {
  ExpectBad("x,r\n1,0.5\n", "f:1:", "no z column");
  ExpectBad("x,z\n1,0.5\n", "f:1:", "no r (or d) column");
  ExpectBad("x,z,r\n1,0.5,0.5\n2,0.5\n", "f:3:", "2 fields");
  ExpectBad("x,z,r\n1,0.5,0.5\n\n2,abc,0.5\n", "f:4:", "z: 'abc'");
  ExpectBad("x,z,r\n1,0.5,-1\n", "f:2:", "radius must be > 0");
  ExpectBad("x,z,r\n1,nan,0.5\n", "f:2:", "not a finite number");
  ExpectBad("x,z,r\n", "f:1:", "no particle");
  ExpectBad("3\nProperties=species:S:1:pos:R:3:radius:R:1\nA 1 0 1 0.5\nA 2 0 1 0.5\n", "f:5:",
            "want 3 particle lines, found 2");
  ExpectBad("1\nProperties=species:S:1:pos:R:3:radius:R:1\nA 1 0 0.5\n", "f:3:", "4 fields");
  ExpectBad("1\nProperties=species:S:1:pos:R:3\nA 1 0 0.5\n", "f:2:", "no radius");
  ExpectBad("1\n\nA 1 0 x 0.5\n", "f:3:", "z: 'x'");
  // Found by tests/fuzz: a field count that overflowed the column sum.
  ExpectBad("1\nProperties=species:S:1:pos:R:3:extra:R:2147483647:radius:R:1\nA 1 0 1 0.5\n",
            "f:2:", "more than 4096 fields");
}

TEST(PackingFileTest, RefusesBadSupportColumnsWithTheLine) {
  const std::string props = "Properties=species:S:1:pos:R:3:radius:R:1:arch:I:1:support1:I:1";
  const std::string two = props + ":support2:I:1\n";
  const std::string floor = "P 1 0 0.5 0.5 -1 -2 -2\n";
  // Columns.
  ExpectBad("1\n" + props + "\nP 1 0 0.5 0.5 -1 -2\n", "f:2:", "support1 without support2");
  ExpectBad("1\n" + props + ":support3:I:1\nP 1 0 0.5 0.5 -1 -2 -2\n", "f:2:",
            "support3 without support2");
  ExpectBad("1\n" + props + ":support2:I:2\nP 1 0 0.5 0.5 -1 -2 -2 -2\n", "f:2:",
            "want support2:I:1");
  ExpectBad("1\n" + props + ":support2:I:1:support3:I:1\nP 1 0 0.5 0.5 -1 -2 -2 -2\n", "f:2:",
            "support3 in a 2D packing");
  ExpectBad("1\n" + two + "P 1 1 0.5 0.5 -1 -2 -2\n", "f:2:", "a 3D packing needs support1");
  // Ids, on the particle's line.
  ExpectBad("2\n" + two + floor + "P 2 0 0.5 0.5 -1 0 2\n", "f:4:", "support2: id 2 out of range");
  ExpectBad("2\n" + two + floor + "P 2 0 0.5 0.5 -1 -5 0\n", "f:4:",
            "support1: id -5 out of range");
  ExpectBad("2\n" + two + floor + "P 2 0 0.5 0.5 -1 0 1\n", "f:4:", "particle 1 supports itself");
  ExpectBad("2\n" + two + floor + "P 2 0 0.5 0.5 -1 0 0.5\n", "f:4:",
            "support2: '0.5' is not an integer");
  // Codes and other particles are fine; conventions beyond the ids
  // (sim::ValidateSupports) are the caller's.
  absl::StatusOr<Packing> p = ParsePacking("2\n" + two + floor + "P 2 0 0.5 0.5 -1 0 0\n", "f");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ((*p->supports)[1], (std::array<int, 3>{0, 0, sim::kNone}));
}

TEST(PackingFileTest, ContainerChoices) {
  absl::StatusOr<Packing> p = ParsePacking("x,z,r\n2,0.5,0.5\n", "a.csv");
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(MakeBed(*p, Choice(0, 0, 0, "periodic")).ok());  // needs --width
  EXPECT_FALSE(MakeBed(*p, Choice(0, 0, 0, "lid")).ok());
  EXPECT_FALSE(MakeBed(*p, Choice(3, 0, 0, "")).ok());
  absl::StatusOr<sim::Bed> bed = MakeBed(*p, Choice(0, 1.5, 0, "periodic"));
  ASSERT_TRUE(bed.ok()) << bed.status();
  EXPECT_TRUE(bed->container.periodic_x());
  EXPECT_DOUBLE_EQ(bed->pos[0].x(), 0.5);
}

TEST(PackingFileTest, MissingFile) {
  EXPECT_EQ(ReadPacking("/nonexistent/p.csv").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace tapsim::client
