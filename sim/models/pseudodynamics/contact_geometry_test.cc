#include "sim/models/pseudodynamics/contact_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "sim/rng/philox.h"

namespace tapsim::sim::pseudodynamics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kExact = 1e-12;  // closed-form answers, gaps after a move (unit sizes)
constexpr double kBudget = 1e-9;  // MODELS.md's overlap budget, for the property tests

Container Walls(double w) { return Container{2, w, 0, Boundary::kWalls}; }
Container Periodic(double w) { return Container{2, w, 0, Boundary::kPeriodic}; }
Vec3 At(double x, double z) { return Vec3(x, 0, z); }
// The point at angle theta (from +x, counter-clockwise) and distance d from (x, z).
Vec3 Polar(double x, double z, double d, double theta) {
  return At(x + d * std::cos(theta), z + d * std::sin(theta));
}
Obstacle Disk(const Vec3& p, double r, int id) { return {p.x(), p.z(), r, id}; }

// The gap, computed independently of the library (Eigen, explicit image).
double Gap(const Vec3& c, double r, const Obstacle& q, const Container& box) {
  Vec3 d = At(q.x, q.z) - c;
  if (box.periodic_x()) d.x() = Container::MinImage(d.x(), box.width);
  return d.norm() - (r + q.r);
}

// ---- Falls ------------------------------------------------------------------

TEST(FallContactTest, OntoTheFloorWithinDelta) {
  const Mover m{At(3, 0.8), 0.5, 0};
  const FallResult f = FallContact(m, 1.0, {}, Walls(6));
  EXPECT_EQ(f.contact, (Contact{ContactKind::kFloor, -1}));
  EXPECT_EQ(f.travel, 0.8 - 0.5);
  EXPECT_EQ(f.center, At(3, 0.5));
}

TEST(FallContactTest, ByDeltaWhenTheFloorIsFarther) {
  const Mover m{At(3, 2.0), 0.5, 0};
  const FallResult f = FallContact(m, 0.01, {}, Walls(6));
  EXPECT_EQ(f.contact.kind, ContactKind::kNone);
  EXPECT_EQ(f.travel, 0.01);
  EXPECT_EQ(f.center, At(3, 2.0 - 0.01));
}

TEST(FallContactTest, OntoTheFloorExactlyAtDelta) {
  const FallResult f = FallContact({At(3, 0.75), 0.5, 0}, 0.25, {}, Walls(6));
  EXPECT_EQ(f.contact.kind, ContactKind::kFloor);
  EXPECT_EQ(f.center.z(), 0.5);
}

TEST(FallContactTest, OntoADiskDirectlyBelow) {
  const Obstacle q{3, 0.5, 0.5, 7};
  const Mover m{At(3, 2.3), 0.5, 0};
  const FallResult f = FallContact(m, 1.0, {&q, 1}, Walls(6));
  EXPECT_EQ(f.contact, (Contact{ContactKind::kDisk, 7}));
  EXPECT_NEAR(f.travel, 0.8, kExact);
  EXPECT_NEAR(f.center.z(), 1.5, kExact);
  EXPECT_EQ(f.center.x(), 3.0);
  EXPECT_GE(ContactGap(f.center, 0.5, q, Walls(6)), 0.0);
  EXPECT_NEAR(Gap(f.center, 0.5, q, Walls(6)), 0.0, kExact);
}

TEST(FallContactTest, OntoADiskOffCentreAtTheAnalyticTravel) {
  // R = 0.9, |dx| = 0.6: contact height 0.5 + sqrt(0.81 - 0.36).
  const Obstacle q{3, 0.5, 0.5, 1};
  const Mover m{At(3.6, 3.0), 0.4, 0};
  const double z_contact = 0.5 + std::sqrt(0.45);
  const FallResult f = FallContact(m, 5.0, {&q, 1}, Walls(6));
  EXPECT_EQ(f.contact, (Contact{ContactKind::kDisk, 1}));
  EXPECT_NEAR(f.travel, 3.0 - z_contact, kExact);
  EXPECT_NEAR(f.center.z(), z_contact, kExact);
  const double gap = Gap(f.center, 0.4, q, Walls(6));
  EXPECT_GE(gap, 0.0);
  EXPECT_LE(gap, kExact);
}

TEST(FallContactTest, GapNeverNegativeOverManyOffsets) {
  const Container box = Walls(20);
  RandomStream rng(3, StreamId::kPseudodynamics, 0, 0);
  for (int k = 0; k < 2000; ++k) {
    const double rq = 0.3 + 0.4 * rng.Uniform(), r = 0.3 + 0.4 * rng.Uniform();
    const Obstacle q{10, 5 + 45 * rng.Uniform(), rq, 1};  // high enough to miss the floor
    const double dx = (2 * rng.Uniform() - 1) * (r + rq);
    const Mover m{At(10 + dx, q.z + r + rq + rng.Uniform()), r, 0};
    const FallResult f = FallContact(m, 3.0, {&q, 1}, box);  // t <= R + 1 < 3
    ASSERT_EQ(f.contact.kind, ContactKind::kDisk) << k;
    ASSERT_GE(ContactGap(f.center, r, q, box), 0.0) << k;
    ASSERT_GE(Gap(f.center, r, q, box), 0.0) << k;
    ASSERT_LE(Gap(f.center, r, q, box), kExact) << k;
  }
}

TEST(FallContactTest, ADiskJustOutOfReachIsNotHit) {
  const Container box = Walls(6);
  // Below, 1e-6 farther than delta.
  const Obstacle below{3, 0.5, 0.5, 1};
  FallResult f = FallContact({At(3, 1.5 + 0.01 + 1e-6), 0.5, 0}, 0.01, {&below, 1}, box);
  EXPECT_EQ(f.contact.kind, ContactKind::kNone);
  EXPECT_EQ(f.travel, 0.01);
  // Beside: the vertical path passes 1e-9 clear of it.
  const Obstacle beside{3, 1.0, 0.5, 2};
  f = FallContact({At(3 + 1 + 1e-9, 3.0), 0.5, 0}, 2.0, {&beside, 1}, box);
  EXPECT_EQ(f.contact.kind, ContactKind::kNone);
  EXPECT_EQ(f.travel, 2.0);
}

TEST(FallContactTest, AlreadyTouchingADiskBelowDoesNotMove) {
  const Container box = Walls(6);
  const Obstacle q{3, 0.5, 0.5, 4};
  for (double gap : {0.0, 0.5 * kTouchTolerance, -0.5 * kTouchTolerance}) {
    const Vec3 c = Polar(3, 0.5, 1.0 + gap, 1.1);
    const FallResult f = FallContact({c, 0.5, 0}, 0.01, {&q, 1}, box);
    EXPECT_EQ(f.contact, (Contact{ContactKind::kDisk, 4})) << gap;
    EXPECT_EQ(f.travel, 0.0) << gap;
    EXPECT_EQ(f.center, c) << gap;
  }
}

TEST(FallContactTest, TouchingADiskBesideOrAboveFallsFreely) {
  const Container box = Walls(6);
  const Obstacle q{3, 2.0, 0.5, 4};
  // The mover level with q, a hair below or above level (within the tangent
  // tolerance: grazing), or below it.
  for (double theta : {0.0, kPi, 1e-12, -1e-12, 0.3}) {
    const Vec3 c = Polar(3, 2.0, 1.0, theta + kPi);
    const FallResult f = FallContact({c, 0.5, 0}, 0.01, {&q, 1}, box);
    EXPECT_EQ(f.contact.kind, ContactKind::kNone) << theta;
    EXPECT_EQ(f.travel, 0.01) << theta;
  }
}

TEST(FallContactTest, GrazingADiskLevelWithItFallsFreely) {
  // Overlapping by 1e-15 (within the touch tolerance), 1e-10 above level:
  // the exact root says "touching, falling into it", but the fall is tangent
  // to within rounding and parts them at once.
  const Obstacle q{3, 2.0, 0.5, 4};
  const FallResult f =
      FallContact({At(3 - (1 - 1e-15), 2.0 + 1e-10), 0.5, 0}, 0.01, {&q, 1}, Walls(6));
  EXPECT_EQ(f.contact.kind, ContactKind::kNone);
  EXPECT_EQ(f.travel, 0.01);
}

TEST(FallContactTest, AlreadyOnTheFloorDoesNotMove) {
  const FallResult f = FallContact({At(3, 0.5), 0.5, 0}, 0.01, {}, Walls(6));
  EXPECT_EQ(f.contact.kind, ContactKind::kFloor);
  EXPECT_EQ(f.travel, 0.0);
}

TEST(FallContactTest, TheFirstOfSeveralAndNotItself) {
  const Container box = Walls(10);
  const std::vector<Obstacle> obs = {{5.0, 2.0, 0.5, 0},   // the mover itself, listed: skipped
                                     {5.2, 1.0, 0.5, 1},   // lower
                                     {4.5, 1.6, 0.5, 2},   // met first
                                     {7.0, 1.9, 0.5, 3}};  // beside
  const FallResult f = FallContact({At(5.0, 4.0), 0.5, 0}, 5.0, obs, box);
  EXPECT_EQ(f.contact, (Contact{ContactKind::kDisk, 2}));
  EXPECT_NEAR(f.center.z(), 1.6 + std::sqrt(1 - 0.25), kExact);
}

TEST(FallContactTest, PeriodicImage) {
  const Container box = Periodic(6);
  const Obstacle q{5.9, 0.5, 0.5, 1};  // at its image x = -0.1 near the mover
  const FallResult f = FallContact({At(0.5, 3.0), 0.5, 0}, 5.0, {&q, 1}, box);
  EXPECT_EQ(f.contact, (Contact{ContactKind::kDisk, 1}));
  EXPECT_NEAR(f.center.z(), 0.5 + std::sqrt(1 - 0.36), kExact);
  EXPECT_NEAR(Gap(f.center, 0.5, q, box), 0.0, kExact);
  // With walls the same disk is far away.
  EXPECT_EQ(FallContact({At(0.5, 3.0), 0.5, 0}, 5.0, {&q, 1}, Walls(6)).contact.kind,
            ContactKind::kFloor);
}

// ---- Rolls ------------------------------------------------------------------

// Three unit disks: the support and its neighbour on the floor, touching; the
// mover rolls down from 80 degrees on the support to 60 degrees, where the
// three form an equilateral triangle.
TEST(RollContactTest, OntoANeighbourAtTheEquilateralTriangle) {
  const Container box = Walls(10);
  const Obstacle s{5, 0.5, 0.5, 1}, q{6, 0.5, 0.5, 2};
  const Mover m{Polar(5, 0.5, 1, 80 * kPi / 180), 0.5, 0};
  const std::vector<Obstacle> obs = {s, q};
  const RollResult roll = RollContact(m, s, RollDirection::kClockwise, 1.0, obs, box);
  EXPECT_EQ(roll.contact, (Contact{ContactKind::kDisk, 2}));
  EXPECT_FALSE(roll.lost_support);
  EXPECT_NEAR(roll.angle, 20 * kPi / 180, kExact);
  EXPECT_NEAR(roll.center.x(), 5.5, kExact);
  EXPECT_NEAR(roll.center.z(), 0.5 + std::sqrt(3.0) / 2, kExact);
  EXPECT_NEAR(Gap(roll.center, 0.5, s, box), 0.0, kExact);
  EXPECT_NEAR(Gap(roll.center, 0.5, q, box), 0.0, kExact);
  EXPECT_TRUE(IsStableOn(roll.center, 0.5, Support::OnDisk(s), Support::OnDisk(q), box));

  // A shorter arc stops short of it, at exactly delta / R.
  const RollResult part = RollContact(m, s, RollDirection::kClockwise, 0.2, obs, box);
  EXPECT_EQ(part.contact.kind, ContactKind::kNone);
  EXPECT_EQ(part.angle, 0.2);
  EXPECT_NEAR((part.center - Polar(5, 0.5, 1, 60 * kPi / 180 + (20 * kPi / 180 - 0.2))).norm(), 0,
              kExact);
  EXPECT_NEAR(Gap(part.center, 0.5, s, box), 0.0, kExact);
}

TEST(RollContactTest, ArcLengthIsMeasuredAlongTheCentrePath) {
  // R = 0.3 + 0.5: an arc of 0.08 is 0.1 rad.
  const Obstacle s{5, 0.3, 0.3, 1};
  const Mover m{Polar(5, 0.3, 0.8, 1.2), 0.5, 0};
  const RollResult roll = RollContact(m, s, RollDirection::kCounterClockwise, 0.08, {}, Walls(10));
  EXPECT_DOUBLE_EQ(roll.angle, 0.1);
  EXPECT_NEAR((roll.center - Polar(5, 0.3, 0.8, 1.3)).norm(), 0, kExact);
}

TEST(RollContactTest, IntoTheWalls) {
  const Container box = Walls(6.2);
  // Right wall at x = 5.7: cos(theta) = 0.7.
  const Obstacle s{5, 0.5, 0.5, 1};
  RollResult roll =
      RollContact({Polar(5, 0.5, 1, 1.3), 0.5, 0}, s, RollDirection::kClockwise, 1.0, {}, box);
  EXPECT_EQ(roll.contact.kind, ContactKind::kRightWall);
  EXPECT_NEAR(roll.angle, 1.3 - std::acos(0.7), kExact);
  EXPECT_EQ(roll.center.x(), 6.2 - 0.5);
  EXPECT_NEAR(roll.center.z(), 0.5 + std::sqrt(1 - 0.49), kExact);
  // Left wall at x = 0.5 from a support at x = 1.2: cos(pi - theta) = 0.7.
  const Obstacle t{1.2, 0.5, 0.5, 1};
  roll = RollContact({Polar(1.2, 0.5, 1, kPi - 1.3), 0.5, 0}, t, RollDirection::kCounterClockwise,
                     1.0, {}, box);
  EXPECT_EQ(roll.contact.kind, ContactKind::kLeftWall);
  EXPECT_NEAR(roll.angle, 1.3 - std::acos(0.7), kExact);
  EXPECT_EQ(roll.center.x(), 0.5);
  // Periodic: no walls, the arc runs its length.
  roll = RollContact({Polar(5, 0.5, 1, 1.3), 0.5, 0}, s, RollDirection::kClockwise, 0.5, {},
                     Periodic(6.2));
  EXPECT_EQ(roll.contact.kind, ContactKind::kNone);
  EXPECT_EQ(roll.angle, 0.5);
}

TEST(RollContactTest, OntoTheFloorOffASmallerSupport) {
  // R = 0.7; the centre reaches z = 0.5 at sin(theta) = 3/7, above the support's centre.
  const Obstacle s{5, 0.2, 0.2, 1};
  const RollResult roll = RollContact({Polar(5, 0.2, 0.7, kPi / 3), 0.5, 0}, s,
                                      RollDirection::kClockwise, 2.0, {}, Walls(10));
  EXPECT_EQ(roll.contact.kind, ContactKind::kFloor);
  EXPECT_FALSE(roll.lost_support);
  EXPECT_NEAR(roll.angle, kPi / 3 - std::asin(3.0 / 7), kExact);
  EXPECT_EQ(roll.center.z(), 0.5);
  EXPECT_NEAR(Gap(roll.center, 0.5, s, Walls(10)), 0.0, kExact);
}

TEST(RollContactTest, OntoTheFloorLevelWithAnEqualSupport) {
  // The floor is met exactly where the centre comes level with the support's:
  // a floor contact, not a loss.
  const Obstacle s{5, 0.5, 0.5, 1};
  const RollResult roll = RollContact({Polar(5, 0.5, 1, 0.2), 0.5, 0}, s, RollDirection::kClockwise,
                                      1.0, {}, Walls(10));
  EXPECT_EQ(roll.contact.kind, ContactKind::kFloor);
  EXPECT_FALSE(roll.lost_support);
  EXPECT_NEAR(roll.angle, 0.2, kExact);
  EXPECT_EQ(roll.center.z(), 0.5);
  EXPECT_NEAR(roll.center.x(), 6.0, kExact);
}

TEST(RollContactTest, PassingBelowTheSupportsCentreLosesIt) {
  const Obstacle s{5, 3, 0.5, 1};
  RollResult roll =
      RollContact({Polar(5, 3, 1, 0.1), 0.5, 0}, s, RollDirection::kClockwise, 0.5, {}, Walls(10));
  EXPECT_TRUE(roll.lost_support);
  EXPECT_EQ(roll.contact.kind, ContactKind::kNone);
  EXPECT_NEAR(roll.angle, 0.1, kExact);
  EXPECT_EQ(roll.center, At(6, 3));  // exactly level, exactly on the support's circle
  // Counter-clockwise on the left side.
  roll = RollContact({Polar(5, 3, 1, kPi - 0.1), 0.5, 0}, s, RollDirection::kCounterClockwise, 0.5,
                     {}, Walls(10));
  EXPECT_TRUE(roll.lost_support);
  EXPECT_EQ(roll.center, At(4, 3));
  // An arc too short to get there.
  roll =
      RollContact({Polar(5, 3, 1, 0.1), 0.5, 0}, s, RollDirection::kClockwise, 0.05, {}, Walls(10));
  EXPECT_FALSE(roll.lost_support);
  // Level already, going down: lost at once; going up: rolls.
  roll = RollContact({At(6, 3), 0.5, 0}, s, RollDirection::kClockwise, 0.05, {}, Walls(10));
  EXPECT_TRUE(roll.lost_support);
  EXPECT_EQ(roll.angle, 0.0);
  roll = RollContact({At(6, 3), 0.5, 0}, s, RollDirection::kCounterClockwise, 0.05, {}, Walls(10));
  EXPECT_FALSE(roll.lost_support);
  EXPECT_GT(roll.center.z(), 3.0);
  // Below it already.
  roll = RollContact({Polar(5, 3, 1, -0.1), 0.5, 0}, s, RollDirection::kCounterClockwise, 0.05, {},
                     Walls(10));
  EXPECT_TRUE(roll.lost_support);
  EXPECT_EQ(roll.angle, 0.0);
}

TEST(RollContactTest, AContactBeforeTheLossWins) {
  const Obstacle s{5, 3, 0.5, 1}, q{6.2, 2.2, 0.5, 2};
  const std::vector<Obstacle> obs = {q};
  const RollResult roll =
      RollContact({Polar(5, 3, 1, 0.6), 0.5, 0}, s, RollDirection::kClockwise, 1.0, obs, Walls(10));
  EXPECT_EQ(roll.contact, (Contact{ContactKind::kDisk, 2}));
  EXPECT_FALSE(roll.lost_support);
  EXPECT_GT(roll.center.z(), 3.0);
  EXPECT_NEAR(Gap(roll.center, 0.5, q, Walls(10)), 0.0, kExact);
}

TEST(RollContactTest, TouchingABodyAhead) {
  const Container box = Walls(10);
  const Obstacle s{5, 0.5, 0.5, 1}, q{6, 0.5, 0.5, 2};
  const Vec3 c = Polar(5, 0.5, 1, kPi / 3);  // touching s and q
  const std::vector<Obstacle> obs = {q};
  RollResult roll = RollContact({c, 0.5, 0}, s, RollDirection::kClockwise, 0.01, obs, box);
  EXPECT_EQ(roll.contact, (Contact{ContactKind::kDisk, 2}));
  EXPECT_EQ(roll.angle, 0.0);
  EXPECT_EQ(roll.center, c);
  // Rolling away from it is free.
  roll = RollContact({c, 0.5, 0}, s, RollDirection::kCounterClockwise, 0.01, obs, box);
  EXPECT_EQ(roll.contact.kind, ContactKind::kNone);
  EXPECT_EQ(roll.angle, 0.01);
  // On q, rolling into s (listed among the obstacles: now it is one).
  const std::vector<Obstacle> both = {s, q};
  roll = RollContact({c, 0.5, 0}, q, RollDirection::kCounterClockwise, 0.01, both, box);
  EXPECT_EQ(roll.contact, (Contact{ContactKind::kDisk, 1}));
  EXPECT_EQ(roll.angle, 0.0);
}

TEST(RollContactTest, ContactsInLineWithTheSupportDoNotBlock) {
  // The mover touches s and q on opposite sides, all three centres in line:
  // rolling either way on s curves away from q (tangent at the start).
  const Container box = Walls(10);
  for (double theta : {0.25 * kPi, 0.4 * kPi, 0.75 * kPi, 1.0}) {
    const Obstacle s{5, 0.5, 0.5, 1};
    const Vec3 c = Polar(5, 0.5, 1, theta);
    const Obstacle q = Disk(Polar(5, 0.5, 2, theta), 0.5, 2);
    const std::vector<Obstacle> obs = {q};
    for (RollDirection dir : {RollDirection::kClockwise, RollDirection::kCounterClockwise}) {
      const RollResult roll = RollContact({c, 0.5, 0}, s, dir, 0.01, obs, box);
      EXPECT_EQ(roll.contact.kind, ContactKind::kNone) << theta;
      EXPECT_EQ(roll.angle, 0.01) << theta;
      EXPECT_GT(Gap(roll.center, 0.5, q, box), 0.0) << theta;
    }
  }
}

TEST(RollContactTest, PeriodicImages) {
  const Container box = Periodic(6);
  // The support at x = 5.9 is at -0.1 next to a mover at 0.4; a neighbour
  // at 0.9 on the other side. Equilateral again.
  const Obstacle s{5.9, 0.5, 0.5, 1}, q{0.9, 0.5, 0.5, 2};
  const Vec3 c = Polar(-0.1, 0.5, 1, 80 * kPi / 180);
  const std::vector<Obstacle> obs = {s, q};
  const RollResult roll = RollContact({c, 0.5, 0}, s, RollDirection::kClockwise, 1.0, obs, box);
  EXPECT_EQ(roll.contact, (Contact{ContactKind::kDisk, 2}));
  EXPECT_NEAR(roll.angle, 20 * kPi / 180, kExact);
  EXPECT_NEAR(roll.center.x(), 0.4, kExact);
}

TEST(DescendingDirectionTest, TheSideThatLowersTheCentre) {
  const Container box = Walls(10);
  const Obstacle s{5, 0.5, 0.5, 1};
  EXPECT_EQ(DescendingDirection(Polar(5, 0.5, 1, 1.2), s, box), RollDirection::kClockwise);
  EXPECT_EQ(DescendingDirection(Polar(5, 0.5, 1, 1.9), s, box), RollDirection::kCounterClockwise);
  // Rolling that way lowers the centre.
  for (double theta : {0.3, 1.2, 1.9, 2.8}) {
    const Vec3 c = Polar(5, 0.5, 1, theta);
    const RollResult roll =
        RollContact({c, 0.5, 0}, s, *DescendingDirection(c, s, box), 0.01, {}, box);
    EXPECT_LT(roll.center.z(), c.z()) << theta;
  }
  // Exactly below (to the touch tolerance): the caller draws the side.
  EXPECT_EQ(DescendingDirection(At(5, 1.5), s, box), std::nullopt);
  EXPECT_EQ(DescendingDirection(At(5 + 0.5 * kTouchTolerance, 1.5), s, box), std::nullopt);
  EXPECT_EQ(DescendingDirection(At(5 + 1e-8, 1.5), s, box), RollDirection::kClockwise);
  // Through a periodic boundary: the support at 5.9 is left of a mover at 0.2.
  EXPECT_EQ(DescendingDirection(At(0.2, 1.4), {5.9, 0.5, 0.5, 1}, Periodic(6)),
            RollDirection::kClockwise);
}

// ---- Stability --------------------------------------------------------------

TEST(StabilityTest, SymmetricOnTwoDisks) {
  const Container box = Walls(10);
  const Obstacle a{5, 0.5, 0.5, 1}, b{6, 0.5, 0.5, 2};
  EXPECT_TRUE(IsStableOn(At(5.5, 0.5 + std::sqrt(3.0) / 2), 0.5, Support::OnDisk(a),
                         Support::OnDisk(b), box));
}

TEST(StabilityTest, BothSupportsOnOneSide) {
  const Container box = Walls(10);
  const Vec3 c = At(5, 3);
  const Obstacle a = Disk(Polar(5, 3, 1, 200 * kPi / 180), 0.5, 1);
  const Obstacle b = Disk(Polar(5, 3, 1, 250 * kPi / 180), 0.5, 2);
  EXPECT_FALSE(IsStableOn(c, 0.5, Support::OnDisk(a), Support::OnDisk(b), box));
  // One on each side, but above the centre.
  const Obstacle e = Disk(Polar(5, 3, 1, 20 * kPi / 180), 0.5, 3);
  const Obstacle f = Disk(Polar(5, 3, 1, 170 * kPi / 180), 0.5, 4);
  EXPECT_FALSE(IsStableOn(c, 0.5, Support::OnDisk(e), Support::OnDisk(f), box));
  // Level with the centre on both sides: marginal, never stable.
  const Obstacle g = Disk(Polar(5, 3, 1, 0), 0.5, 5), h = Disk(Polar(5, 3, 1, kPi), 0.5, 6);
  EXPECT_FALSE(IsStableOn(c, 0.5, Support::OnDisk(g), Support::OnDisk(h), box));
  // One just below, one level: stable.
  const Obstacle k = Disk(Polar(5, 3, 1, -1e-6), 0.5, 7);
  EXPECT_TRUE(IsStableOn(c, 0.5, Support::OnDisk(k), Support::OnDisk(h), box));
}

TEST(StabilityTest, AWallAndADisk) {
  const Container box = Walls(10);
  const Vec3 c = At(0.5, 1.2);  // touching the left wall
  const Obstacle right_below = Disk(Polar(0.5, 1.2, 1, -0.4), 0.5, 1);
  const Obstacle left_below = Disk(Polar(0.5, 1.2, 1, kPi + 0.4), 0.5, 2);
  EXPECT_TRUE(IsStableOn(c, 0.5, Support::LeftWall(), Support::OnDisk(right_below), box));
  EXPECT_FALSE(IsStableOn(c, 0.5, Support::LeftWall(), Support::OnDisk(left_below), box));
  const Vec3 d = At(9.5, 1.2);  // touching the right wall
  const Obstacle below_left = Disk(Polar(9.5, 1.2, 1, kPi + 0.4), 0.5, 3);
  EXPECT_TRUE(IsStableOn(d, 0.5, Support::OnDisk(below_left), Support::RightWall(), box));
}

TEST(StabilityTest, FloorAloneAndMissingSupports) {
  const Container box = Walls(10);
  const Obstacle a{5, 0.5, 0.5, 1};
  EXPECT_TRUE(IsStableOn(At(3, 0.5), 0.5, Support::Floor(), Support{}, box));
  EXPECT_FALSE(IsStableOn(At(5, 1.5), 0.5, Support::OnDisk(a), Support{}, box));
}

TEST(StabilityTest, ContactPointsAndThePeriodicImage) {
  const Container box = Periodic(6);
  const Vec3 c = At(0.3, 1.3);
  // Disks at x = 5.8 (image -0.2) and 0.8, both 0.5 below-ish: stable.
  const Obstacle a{5.8, 0.5, 0.5, 1}, b{0.8, 0.5, 0.5, 2};
  const Vec3 pa = ContactPoint(c, 0.5, Support::OnDisk(a), box);
  EXPECT_NEAR((pa - At(0.05, 0.9)).norm(), 0, kExact);
  EXPECT_TRUE(IsStableOn(c, 0.5, Support::OnDisk(a), Support::OnDisk(b), box));
  EXPECT_TRUE(IsStableOnContactPoints(At(0, 0), At(-1, -1), At(1, -1)));
  EXPECT_FALSE(IsStableOnContactPoints(At(0, 0), At(-1, 1), At(1, 1)));
  EXPECT_FALSE(IsStableOnContactPoints(At(0, 0), At(-1, -1), At(-0.5, -2)));
  EXPECT_TRUE(IsStableOnContactPoints(At(0, 0), At(0, -1), At(1, -1)));  // one end on the vertical
}

// ---- Properties on random configurations -----------------------------------

struct Config {
  Container box;
  std::vector<Vec3> pos;
  std::vector<double> radius;

  int size() const { return static_cast<int>(pos.size()); }
  Obstacle Of(int j) const { return {pos[j].x(), pos[j].z(), radius[j], j}; }
  std::vector<Obstacle> All() const {
    std::vector<Obstacle> v;
    for (int j = 0; j < static_cast<int>(pos.size()); ++j) v.push_back(Of(j));
    return v;
  }
  // The deepest overlap of disk i at c with anything (positive: overlap).
  double Overlap(int i, const Vec3& c) const {
    const double r = radius[i];
    double worst = r - c.z();
    if (box.has_side_walls()) worst = std::max({worst, r - c.x(), c.x() - (box.width - r)});
    for (int j = 0; j < static_cast<int>(pos.size()); ++j)
      if (j != i) worst = std::max(worst, -Gap(c, r, Of(j), box));
    return worst;
  }
  // The deepest overlap of disk i anywhere on the way down from c by `travel`
  // (exact: the point of the segment nearest each body).
  double OverlapAlongFall(int i, const Vec3& c, double travel) const {
    const double r = radius[i];
    double worst = r - (c.z() - travel);
    if (box.has_side_walls()) worst = std::max({worst, r - c.x(), c.x() - (box.width - r)});
    for (int j = 0; j < size(); ++j) {
      if (j == i) continue;
      const Vec3 nearest = At(c.x(), std::clamp(pos[j].z(), c.z() - travel, c.z()));
      worst = std::max(worst, -Gap(nearest, r, Of(j), box));
    }
    return worst;
  }
  // The same along the arc of radius big_r around sp from angle theta0 turned
  // by sigma * phi (exact: on a circle the nearest point to a body is where
  // the circle points at it, if the arc holds it, else an end).
  double OverlapAlongArc(int i, const Vec3& sp, double big_r, double theta0, double sigma,
                         double phi) const {
    const double r = radius[i];
    const auto swept = [&](double theta) {
      double t = std::fmod(sigma * (theta - theta0), 2 * kPi);
      return (t < 0 ? t + 2 * kPi : t) <= phi;
    };
    const Vec3 a = Polar(sp.x(), sp.z(), big_r, theta0);
    const Vec3 b = Polar(sp.x(), sp.z(), big_r, theta0 + sigma * phi);
    const double low = swept(-kPi / 2) ? sp.z() - big_r : std::min(a.z(), b.z());
    double worst = r - low;
    if (box.has_side_walls()) {
      const double left = swept(kPi) ? sp.x() - big_r : std::min(a.x(), b.x());
      const double right = swept(0) ? sp.x() + big_r : std::max(a.x(), b.x());
      worst = std::max({worst, r - left, right - (box.width - r)});
    }
    for (int j = 0; j < size(); ++j) {
      if (j == i) continue;
      Vec3 d = pos[j] - sp;
      if (box.periodic_x()) d.x() = Container::MinImage(d.x(), box.width);
      const double nearest = swept(std::atan2(d.z(), d.x()))
                                 ? std::abs(d.norm() - big_r)
                                 : std::min((sp + d - a).norm(), (sp + d - b).norm());
      worst = std::max(worst, r + radius[j] - nearest);
    }
    return worst;
  }
  double ContactGapOf(int i, const Vec3& c, const Contact& k) const {
    const double r = radius[i];
    switch (k.kind) {
      case ContactKind::kDisk:
        return Gap(c, r, Of(k.id), box);
      case ContactKind::kFloor:
        return c.z() - r;
      case ContactKind::kLeftWall:
        return c.x() - r;
      case ContactKind::kRightWall:
        return box.width - r - c.x();
      case ContactKind::kNone:
        break;
    }
    return 0;
  }
};

Config RandomConfig(const Container& box, int n, RandomStream& rng) {
  Config cfg{box, {}, {}};
  while (static_cast<int>(cfg.pos.size()) < n) {
    const double r = 0.3 + 0.35 * rng.Uniform();
    const Vec3 c = At(r + (box.width - 2 * r) * rng.Uniform(), r + 15 * rng.Uniform());
    cfg.pos.push_back(c);
    cfg.radius.push_back(r);
    if (cfg.Overlap(cfg.size() - 1, c) > 0) cfg.pos.pop_back(), cfg.radius.pop_back();
  }
  return cfg;
}

class ContactPropertyTest : public ::testing::TestWithParam<Container> {};

// A chain of moves in the spirit of the deposition (fall; on a disk contact
// roll on it, mostly downhill, sometimes uphill; on a roll's contact take
// either body as the support), so that moves often start touching several
// bodies. After each move: no overlap beyond 1e-9 anywhere along the path, the
// reported contact at gap 0 within 1e-9, the support still touched.
TEST_P(ContactPropertyTest, ChainsOfFallsAndRollsNeverOverlap) {
  const Container box = GetParam();
  RandomStream rng(17, StreamId::kPseudodynamics, 0, box.periodic_x());
  Config cfg = RandomConfig(box, 40, rng);
  const int n = cfg.size();
  std::vector<int> support(n, -1);
  std::vector<Obstacle> obs;
  int falls = 0, rolls = 0, disk_hits = 0, touching_starts = 0, losses = 0, boundary_hits = 0;
  for (int move = 0; move < 6000; ++move) {
    const int i = static_cast<int>(rng.Below(n));
    const double r = cfg.radius[i];
    const Vec3 c = cfg.pos[i];
    const double delta = rng.Uniform() < 0.5 ? 0.01 : 1.5 * rng.Uniform();
    obs = cfg.All();
    if (support[i] >= 0 && std::abs(Gap(c, r, cfg.Of(support[i]), box)) > kBudget) support[i] = -1;
    Vec3 to;
    Contact contact;
    if (support[i] < 0) {
      const FallResult f = FallContact({c, r, i}, delta, obs, box);
      ++falls;
      ASSERT_GE(f.travel, 0.0);
      ASSERT_LE(f.travel, delta);
      if (f.contact.kind == ContactKind::kNone) {
        ASSERT_EQ(f.travel, delta);
      }
      ASSERT_LE(cfg.OverlapAlongFall(i, c, f.travel), std::max(kBudget, cfg.Overlap(i, c)))
          << "move " << move;
      if (f.contact.kind == ContactKind::kDisk && f.travel > 0) {
        ASSERT_GE(ContactGap(f.center, r, obs[f.contact.id], box), 0.0);  // never negative
      }
      to = f.center;
      contact = f.contact;
      touching_starts += f.contact.kind != ContactKind::kNone && f.travel == 0;
      if (f.contact.kind == ContactKind::kDisk) support[i] = f.contact.id;
    } else {
      const Obstacle s = cfg.Of(support[i]);
      std::optional<RollDirection> dir = DescendingDirection(c, s, box);
      if (!dir || rng.Uniform() < 0.2)
        dir = rng.Uniform() < 0.5 ? RollDirection::kClockwise : RollDirection::kCounterClockwise;
      const RollResult roll = RollContact({c, r, i}, s, *dir, delta, obs, box);
      ++rolls;
      const double big_r = r + s.r;
      ASSERT_GE(roll.angle, 0.0);
      ASSERT_LE(roll.angle, std::min(kPi, delta / big_r) + 1e-15);
      ASSERT_LE(std::abs(Gap(roll.center, r, s, box)), kBudget) << "left the support";
      // The whole arc, from the start to the reported angle.
      const Vec3 sp = At(NearestImageX(s.x, c.x(), box), s.z);
      const double theta0 = std::atan2(c.z() - sp.z(), c.x() - sp.x());
      const double sigma = *dir == RollDirection::kCounterClockwise ? 1 : -1;
      ASSERT_LE(cfg.OverlapAlongArc(i, sp, big_r, theta0, sigma, roll.angle),
                std::max(kBudget, cfg.Overlap(i, c)))
          << "move " << move;
      const Vec3 end = Polar(sp.x(), sp.z(), big_r, theta0 + sigma * roll.angle);
      ASSERT_LE((end - roll.center).norm(), kBudget);
      if (c.z() >= sp.z()) {
        ASSERT_GE(end.z() - sp.z(), -kBudget);  // never below the support's centre
      }
      if (roll.contact.kind == ContactKind::kNone && !roll.lost_support) {
        ASSERT_EQ(roll.angle, std::min(kPi, delta / big_r));
      }
      if (roll.lost_support) {
        ASSERT_EQ(roll.contact.kind, ContactKind::kNone);
        ASSERT_EQ(roll.center.z(), c.z() < s.z ? c.z() : s.z);  // level, unless below already
        support[i] = -1;
        ++losses;
      }
      if (roll.contact.kind == ContactKind::kDisk && rng.Uniform() < 0.5)
        support[i] = roll.contact.id;
      to = roll.center;
      contact = roll.contact;
      touching_starts += roll.contact.kind != ContactKind::kNone && roll.angle == 0;
    }
    ASSERT_LE(cfg.Overlap(i, to), std::max(kBudget, cfg.Overlap(i, c))) << "move " << move;
    if (contact.kind != ContactKind::kNone) {
      ASSERT_LE(std::abs(cfg.ContactGapOf(i, to, contact)), kBudget) << "move " << move;
    }
    disk_hits += contact.kind == ContactKind::kDisk;
    boundary_hits += contact.kind != ContactKind::kNone && contact.kind != ContactKind::kDisk;
    if (box.periodic_x()) to.x() = Container::WrapNear(to.x(), box.width);
    cfg.pos[i] = to;
  }
  // The chain did exercise every kind of event.
  EXPECT_GT(falls, 500);
  EXPECT_GT(rolls, 500);
  EXPECT_GT(disk_hits, 200);
  EXPECT_GT(touching_starts, 100);
  EXPECT_GT(losses, 10);
  EXPECT_GT(boundary_hits, 100);
  for (int i = 0; i < n; ++i) EXPECT_LE(cfg.Overlap(i, cfg.pos[i]), kBudget);
}

// Independent rolls from random contacts on random supports, with long arcs:
// the hit, if any, is the first one along the arc (nothing overlapped on the
// way), at gap 0.
TEST_P(ContactPropertyTest, RandomRollsStopAtTheFirstContact) {
  const Container box = GetParam();
  RandomStream rng(29, StreamId::kPseudodynamics, 1, box.periodic_x());
  const Config cfg = RandomConfig(box, 40, rng);
  const std::vector<Obstacle> obs = cfg.All();
  int tried = 0, hits = 0;
  for (int k = 0; k < 20000 && tried < 2000; ++k) {
    const int i = static_cast<int>(rng.Below(cfg.size()));
    const int j = static_cast<int>(rng.Below(cfg.size()));
    if (i == j) continue;
    const Obstacle s = cfg.Of(j);
    const double r = cfg.radius[i], big_r = r + s.r;
    const double theta0 = kPi * rng.Uniform();
    const Vec3 c = Polar(s.x, s.z, big_r, theta0);
    Config moved = cfg;
    moved.pos[i] = c;
    if (moved.Overlap(i, c) > 0) continue;
    ++tried;
    const RollDirection dir =
        rng.Uniform() < 0.5 ? RollDirection::kClockwise : RollDirection::kCounterClockwise;
    const double delta = 4 * rng.Uniform();
    const RollResult roll = RollContact({c, r, i}, s, dir, delta, obs, box);
    const double sigma = dir == RollDirection::kCounterClockwise ? 1 : -1;
    ASSERT_LE(moved.OverlapAlongArc(i, At(s.x, s.z), big_r, theta0, sigma, roll.angle), kBudget)
        << k;
    if (roll.contact.kind != ContactKind::kNone) {
      ++hits;
      ASSERT_LE(std::abs(moved.ContactGapOf(i, roll.center, roll.contact)), kBudget) << k;
    } else if (!roll.lost_support) {
      ASSERT_EQ(roll.angle, std::min(kPi, delta / big_r));
    }
  }
  EXPECT_GT(tried, 1000);
  EXPECT_GT(hits, 300);
}

INSTANTIATE_TEST_SUITE_P(Containers, ContactPropertyTest,
                         ::testing::Values(Walls(8.0), Periodic(8.0)),
                         [](const ::testing::TestParamInfo<Container>& p) {
                           return std::string(p.param.periodic_x() ? "periodic" : "walls");
                         });

}  // namespace
}  // namespace tapsim::sim::pseudodynamics
