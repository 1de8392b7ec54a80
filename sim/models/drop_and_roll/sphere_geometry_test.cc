#include "sim/models/drop_and_roll/sphere_geometry.h"

#include <cmath>
#include <vector>

#include "Eigen/Geometry"
#include "gtest/gtest.h"

namespace tapsim::sim::drop_and_roll {
namespace {

const Container kBox{3, 7, 7, Boundary::kPeriodic};

TEST(SphereGeometryTest, AFallStopsOnTheFloorOrExactlyOnASphere) {
  const std::vector<Ball> none;
  MoveResult f = Fall({Vec3(1, 1, 0.55), 0.5, 0}, 0.1, none, kBox);
  EXPECT_EQ(f.hit.kind, HitKind::kFloor);
  EXPECT_EQ(f.center.z(), 0.5);
  f = Fall({Vec3(1, 1, 3), 0.5, 0}, 0.1, none, kBox);
  EXPECT_EQ(f.hit.kind, HitKind::kNone);
  EXPECT_DOUBLE_EQ(f.center.z(), 2.9);
  // Onto a sphere offset by 0.6 horizontally: contact at height 0.8 above it.
  const std::vector<Ball> one{{Vec3(1.6, 1, 0.5), 0.5, 1}};
  f = Fall({Vec3(1, 1, 1.35), 0.5, 0}, 0.1, one, kBox);
  EXPECT_EQ(f.hit, (Hit{HitKind::kSphere, 1}));
  EXPECT_NEAR(f.center.z(), 1.3, 1e-15);
  // Touching it already: no move, the same contact.
  MoveResult again = Fall({f.center, 0.5, 0}, 0.1, one, kBox);
  EXPECT_EQ(again.hit, (Hit{HitKind::kSphere, 1}));
  EXPECT_EQ(again.center, f.center);
}

TEST(SphereGeometryTest, AFallSeesTheMinimumImage) {
  // The obstacle sits across the periodic boundary in x and y.
  const std::vector<Ball> one{{Vec3(6.8, 6.9, 0.5), 0.5, 1}};
  const MoveResult f = Fall({Vec3(0.1, 0.05, 1.6), 0.5, 0}, 0.5, one, kBox);
  ASSERT_EQ(f.hit, (Hit{HitKind::kSphere, 1}));
  EXPECT_NEAR(Gap(f.center, 0.5, one[0], kBox), 0, 1e-14);
}

TEST(SphereGeometryTest, ARollOnOneSphereLosesItLevelWithItsCentre) {
  const Ball s{Vec3(3, 3, 2), 0.5, 1};
  const std::vector<Ball> none;
  // Far from anything but the support, with a big step: it comes down level.
  const Ball m{Vec3(3 + std::sin(0.3), 3, 2 + std::cos(0.3)), 0.5, 0};
  const MoveResult r = RollOnOne(m, s, 0, 10, none, kBox);
  EXPECT_TRUE(r.lost_support);
  EXPECT_EQ(r.hit.kind, HitKind::kNone);
  EXPECT_NEAR(r.center.z(), 2, 1e-15);
  EXPECT_NEAR(r.center.x(), 4, 1e-15);
  EXPECT_NEAR(r.travel, 0.5 * M_PI - 0.3, 1e-12);
  // A small step: an arc of exactly delta, on the support.
  const MoveResult step = RollOnOne(m, s, 0, 0.01, none, kBox);
  EXPECT_FALSE(step.lost_support);
  EXPECT_NEAR((step.center - s.c).norm(), 1, 1e-15);
  EXPECT_NEAR(std::acos((step.center - s.c).z()), 0.31, 1e-12);
  EXPECT_NEAR(step.center.y(), 3, 1e-15);  // in the vertical plane through both
}

TEST(SphereGeometryTest, ARollStopsExactlyAtTheNextSphere) {
  const Ball s{Vec3(3, 3, 0.5), 0.5, 1};
  const std::vector<Ball> other{{Vec3(4, 3, 0.5), 0.5, 2}};
  const Ball m{Vec3(3.1, 3, 0.5 + std::sqrt(1 - 0.01)), 0.5, 0};
  const MoveResult r = RollOnOne(m, s, 0, 10, other, kBox);
  ASSERT_EQ(r.hit, (Hit{HitKind::kSphere, 2}));
  EXPECT_NEAR(Gap(r.center, 0.5, other[0], kBox), 0, 1e-15);
  EXPECT_NEAR(Gap(r.center, 0.5, s, kBox), 0, 1e-15);
  EXPECT_NEAR(r.center.x(), 3.5, 1e-12);  // the top of the pair
  // Rolling on, it only leaves that sphere... it is now in their groove.
  EXPECT_EQ(ChooseGrooveMotion({r.center, 0.5, 0}, s, other[0], kBox), GrooveMotion::kGroove);
}

TEST(SphereGeometryTest, AGrooveRollOfTwoFloorSpheresReachesTheFloor) {
  const Ball a{Vec3(3, 3, 0.5), 0.5, 1}, b{Vec3(4, 3, 0.5), 0.5, 2};
  const double rho = std::sqrt(0.75);
  const Ball m{Vec3(3.5, 3 + rho * std::sin(0.2), 0.5 + rho * std::cos(0.2)), 0.5, 0};
  const std::vector<Ball> none;
  const MoveResult r = RollInGroove(m, a, b, false, 10, none, kBox);
  ASSERT_EQ(r.hit.kind, HitKind::kFloor);
  EXPECT_EQ(r.center.z(), 0.5);
  EXPECT_NEAR(r.center.y(), 3 + rho, 1e-12);
  EXPECT_NEAR(r.center.x(), 3.5, 1e-12);
}

TEST(SphereGeometryTest, ATiltedGrooveReleasesTheSupportThatStopsCarrying) {
  // s2 a little lower than s1: rolling down the groove, s1's load reaches
  // zero (at t ~ 1.226 from the top of the circle, by a direct evaluation).
  const Ball s1{Vec3(3, 3, 5.2), 0.5, 1}, s2{Vec3(4, 3, 5.0), 0.5, 2};
  // A point of their groove circle near its top.
  const Vec3 axis = (s2.c - s1.c).normalized();
  const Vec3 m0 = s1.c + 0.5 * (s2.c - s1.c);
  const double rho = std::sqrt(1 - 0.25 * (s2.c - s1.c).squaredNorm());
  Vec3 up = Vec3(0, 0, 1) - axis.z() * axis;
  up.normalize();
  const Vec3 side = axis.cross(up);
  const Vec3 c = m0 + rho * (std::cos(0.4) * up + std::sin(0.4) * side);
  const Ball m{c, 0.5, 0};
  const std::vector<Ball> none;
  ASSERT_EQ(ChooseGrooveMotion(m, s1, s2, kBox), GrooveMotion::kGroove);
  const MoveResult r = RollInGroove(m, s1, s2, false, 10, none, kBox);
  ASSERT_EQ(r.hit.kind, HitKind::kNone);
  EXPECT_EQ(r.released, 0);
  EXPECT_NEAR(Gap(r.center, 0.5, s1, kBox), 0, 1e-12);
  EXPECT_NEAR(Gap(r.center, 0.5, s2, kBox), 0, 1e-12);
  EXPECT_NEAR(r.travel, rho * (1.226 - 0.4), 0.002);
  // Past that point, it would release s1.
  const MoveResult on = RollInGroove({r.center, 0.5, 0}, s1, s2, false, 10, none, kBox);
  EXPECT_EQ(on.released, 0);
  EXPECT_EQ(on.travel, 0);
}

TEST(SphereGeometryTest, TheTriangleTestAndTheSupportToDrop) {
  const double h = std::sqrt(3.0) / 2;
  const std::array<Ball, 3> trio{Ball{Vec3(3, 3, 0.5), 0.5, 1}, Ball{Vec3(4, 3, 0.5), 0.5, 2},
                                 Ball{Vec3(3.5, 3 + h, 0.5), 0.5, 3}};
  const Vec3 apex(3.5, 3 + h / 3, 0.5 + std::sqrt(2.0 / 3.0));
  EXPECT_TRUE(IsStableOnThree(apex, 0.5, trio, kBox));
  // Leaning out over the edge 1-2 (away from 3): drop 3.
  const std::array<Ball, 3> spread{Ball{Vec3(3, 3, 0.5), 0.5, 1}, Ball{Vec3(4, 3, 0.5), 0.5, 2},
                                   Ball{Vec3(3.5, 3.2 + 2 * h, 1.6), 0.5, 3}};
  const Vec3 c(3.5, 3.2 - 0.3, 0.5 + std::sqrt(0.75 - 0.09));
  EXPECT_FALSE(IsStableOnThree(c, 0.5, spread, kBox));
  EXPECT_EQ(SupportToDrop(c, 0.5, spread, 3, kBox), 2);
}

}  // namespace
}  // namespace tapsim::sim::drop_and_roll
