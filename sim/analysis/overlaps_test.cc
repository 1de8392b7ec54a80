#include "sim/analysis/overlaps.h"

#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "gtest/gtest.h"

namespace tapsim::sim {
namespace {

Bed Disks(Boundary boundary, double width, const std::vector<std::pair<double, double>>& xz,
          double r = 0.5) {
  Bed bed;
  bed.container = Container{.dim = 2, .width = width, .boundary = boundary};
  for (const auto& [x, z] : xz) {
    bed.pos.emplace_back(x, 0, z);
    bed.radius.push_back(r);
  }
  return bed;
}

TEST(OverlapsTest, TouchingDisksAreNotAnOverlap) {
  const Bed bed = Disks(Boundary::kWalls, 4, {{0.5, 0.5}, {1.5, 0.5}, {2.5, 0.5}});
  absl::StatusOr<std::optional<Overlap>> found = FindDeepOverlap(bed, 0);
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_FALSE(found->has_value());
}

TEST(OverlapsTest, DeepPairIsFoundWithItsDepthAndTheSmallestFirstIndex) {
  // 0 and 1 touch; 1 and 2 overlap by 0.1 d; 2 and 3 by 0.3 d.
  const Bed bed = Disks(Boundary::kWalls, 6, {{0.5, 0.5}, {1.5, 0.5}, {2.4, 0.5}, {3.1, 0.5}});
  absl::StatusOr<std::optional<Overlap>> found = FindDeepOverlap(bed, 0.05);
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ((*found)->i, 1);
  EXPECT_EQ((*found)->j, 2);
  EXPECT_NEAR((*found)->depth, 0.1, 1e-12);
  EXPECT_NEAR((*found)->relative, 0.1, 1e-12);
  // Within a tolerance of 0.2 d only the deeper pair counts.
  found = FindDeepOverlap(bed, 0.2);
  ASSERT_TRUE(found.ok() && found->has_value());
  EXPECT_EQ((*found)->i, 2);
  EXPECT_EQ((*found)->j, 3);
}

TEST(OverlapsTest, RelativeToTheSmallerDiameter) {
  Bed bed = Disks(Boundary::kWalls, 4, {{1.0, 1.0}, {1.5, 1.0}});
  bed.radius = {0.5, 0.1};  // gap 0.5, overlap 0.1 = half the small disk's diameter
  absl::StatusOr<std::optional<Overlap>> found = FindDeepOverlap(bed, 0.4);
  ASSERT_TRUE(found.ok() && found->has_value());
  EXPECT_NEAR((*found)->relative, 0.5, 1e-12);
  found = FindDeepOverlap(bed, 0.6);
  ASSERT_TRUE(found.ok());
  EXPECT_FALSE(found->has_value());
}

TEST(OverlapsTest, PeriodicImagesOverlapAcrossTheSeam) {
  const Bed bed = Disks(Boundary::kPeriodic, 5, {{0.2, 0.5}, {4.6, 0.5}});  // 0.6 apart
  absl::StatusOr<std::optional<Overlap>> found = FindDeepOverlap(bed, 0.01);
  ASSERT_TRUE(found.ok() && found->has_value());
  EXPECT_NEAR((*found)->depth, 0.4, 1e-12);
}

TEST(OverlapsTest, SpheresIn3D) {
  Bed bed;
  bed.container = Container{.dim = 3, .width = 4, .depth = 4, .boundary = Boundary::kPeriodic};
  bed.pos = {{1, 1, 0.5}, {1, 1.8, 0.5}, {3, 3, 0.5}};
  bed.radius = {0.5, 0.5, 0.5};
  absl::StatusOr<std::optional<Overlap>> found = FindDeepOverlap(bed, 0.1);
  ASSERT_TRUE(found.ok() && found->has_value());
  EXPECT_EQ((*found)->i, 0);
  EXPECT_EQ((*found)->j, 1);
  EXPECT_NEAR((*found)->depth, 0.2, 1e-12);
}

// The finding of issue 15: 10,000 coincident disks ran the arch analysis past
// 30 s and 4.3 GB. The check meets the first pair at once.
TEST(OverlapsTest, TenThousandCoincidentDisksAreRefusedAtTheFirstPair) {
  std::vector<std::pair<double, double>> xz(10000, {1.0, 0.5});
  const Bed bed = Disks(Boundary::kWalls, 2, xz);
  absl::StatusOr<std::optional<Overlap>> found = FindDeepOverlap(bed, 0.05);
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ((*found)->i, 0);
  EXPECT_NEAR((*found)->relative, 1.0, 1e-12);
}

// Accepting every overlap, a crowd of coincident disks exhausts the pair
// budget instead of being scanned pair by pair.
TEST(OverlapsTest, CrowdBeyondTheBudgetIsResourceExhausted) {
  std::vector<std::pair<double, double>> xz(10000, {1.0, 0.5});
  const Bed bed = Disks(Boundary::kWalls, 2, xz);
  absl::StatusOr<std::optional<Overlap>> found = FindDeepOverlap(bed, 2.0);
  EXPECT_EQ(found.status().code(), absl::StatusCode::kResourceExhausted) << found.status();
}

TEST(OverlapsTest, CoordinatesMustBeFiniteAndBounded) {
  Bed bed = Disks(Boundary::kWalls, 4, {{0.5, 0.5}, {1.5, 0.5}});
  EXPECT_TRUE(CheckCoordinates(bed).ok());
  for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(), 1e300, -2 * kMaxCoordinate}) {
    Bed b = bed;
    b.pos[1].z() = bad;
    absl::Status st = CheckCoordinates(b);
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(st.message().find("particle 1"), std::string::npos) << st;
  }
  for (double bad : {0.0, -0.5, std::numeric_limits<double>::quiet_NaN()}) {
    Bed b = bed;
    b.radius[0] = bad;
    EXPECT_EQ(CheckCoordinates(b).code(), absl::StatusCode::kInvalidArgument) << bad;
  }
}

}  // namespace
}  // namespace tapsim::sim
