#include "client/packing_file.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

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
