#include "sim/analysis/supports.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "sim/analysis/arches.h"
#include "sim/testing/uniform.h"

namespace tapsim::sim {
namespace {

using Slots = std::array<int, kMaxSupports>;

constexpr double kSlack = 1e-9;  // stability-test slack for unit-diameter cases, in d

Container Box2D(Boundary boundary, double width) {
  return Container{.dim = 2, .width = width, .boundary = boundary};
}

// Disks of radius r at the given (x, z).
Bed Disks(Boundary boundary, double width, const std::vector<std::pair<double, double>>& xz,
          double r = 0.5) {
  Bed bed;
  bed.container = Box2D(boundary, width);
  for (const auto& [x, z] : xz) {
    bed.pos.emplace_back(x, 0, z);
    bed.radius.push_back(r);
  }
  return bed;
}

Supports GeometricOrDie(const Bed& bed, const GeometricOptions& opt = {}) {
  absl::StatusOr<Supports> s = GeometricSupports(bed, opt);
  EXPECT_TRUE(s.ok()) << s.status();
  return s.ok() ? *std::move(s) : Supports::Unsupported(bed.size(), bed.dim());
}

// ---- The record ----

TEST(SupportsTest, RecordHelpers) {
  Supports s = Supports::Unsupported(3, 2);
  EXPECT_EQ(s.size(), 3);
  EXPECT_FALSE(s.IsStable(0));
  s.SetFloor(0);
  EXPECT_EQ(s.of[0], (Slots{kFloor, kFloor, kNone}));
  EXPECT_TRUE(s.IsStable(0));
  EXPECT_TRUE(s.OnFloor(0));
  EXPECT_TRUE(s.HasSupport(0, kFloor));
  s.of[1] = {0, kNone, kNone};  // one support of two: not stable yet
  EXPECT_FALSE(s.IsStable(1));
  EXPECT_TRUE(s.HasSupport(1, 0));
  EXPECT_FALSE(s.HasSupport(1, kNone));
  s.of[1][1] = kRightWall;
  EXPECT_TRUE(s.IsStable(1));
  EXPECT_TRUE(s.HasSupport(1, kRightWall));
  EXPECT_FALSE(s.HasSupport(1, 2));
  EXPECT_TRUE(ValidateSupports(s).ok()) << ValidateSupports(s);
  s.Clear(1);
  EXPECT_EQ(s.of[1], (Slots{kNone, kNone, kNone}));

  Supports t = Supports::Unsupported(1, 3);
  t.SetFloor(0);
  EXPECT_EQ(t.of[0], (Slots{kFloor, kFloor, kFloor}));
}

TEST(SupportsTest, ValidateRefusesBrokenRecords) {
  const auto bad = [](int dim, std::vector<Slots> of) {
    Supports s;
    s.dim = dim;
    s.of = std::move(of);
    return !ValidateSupports(s).ok();
  };
  EXPECT_TRUE(bad(4, {}));
  EXPECT_TRUE(bad(2, {{1, kNone, kNone}}));                         // no particle 1
  EXPECT_TRUE(bad(2, {{0, kNone, kNone}}));                         // itself
  EXPECT_TRUE(bad(2, {{kFloor, kNone, kNone}}));                    // floor not filling
  EXPECT_TRUE(bad(2, {{kNone, kNone, 0}, {kNone, kNone, kNone}}));  // slot past dim
  EXPECT_TRUE(bad(2, {{kNone, kNone, kNone}, {0, 0, kNone}}));      // a body twice
  EXPECT_TRUE(bad(3, {{kLeftWall, kNone, kNone}}));                 // no walls in 3D
  EXPECT_TRUE(bad(2, {{-7, kNone, kNone}}));                        // no such id
  EXPECT_FALSE(bad(3, {{kFloor, kFloor, kFloor}, {0, kNone, kNone}}));
}

// ---- The stability test ----

TEST(BelowCentreTest, Segment) {
  // Two contacts below on either side.
  EXPECT_TRUE(SegmentBelowCentre(Vec3(-0.3, 0, -0.4), Vec3(0.3, 0, -0.4), kSlack));
  // Both on one side: the vertical misses the segment.
  EXPECT_FALSE(SegmentBelowCentre(Vec3(-0.3, 0, -0.4), Vec3(-0.5, 0, 0), kSlack));
  // Horizontal through the centre (squeezed between two walls): not below.
  EXPECT_FALSE(SegmentBelowCentre(Vec3(-0.5, 0, 0), Vec3(0.5, 0, 0), kSlack));
  // Collinear through the centre (three disks in a line): marginal, not below.
  EXPECT_FALSE(SegmentBelowCentre(Vec3(-0.4, 0, 0.3), Vec3(0.4, 0, -0.3), kSlack));
  // Below and above on either side, passing below.
  EXPECT_TRUE(SegmentBelowCentre(Vec3(-0.3, 0, -0.4), Vec3(0.4, 0, 0.3), kSlack));
  // Contacts above.
  EXPECT_FALSE(SegmentBelowCentre(Vec3(-0.3, 0, 0.4), Vec3(0.3, 0, 0.4), kSlack));
  // A contact right below the centre with one at the side.
  EXPECT_TRUE(SegmentBelowCentre(Vec3(0, 0, -0.5), Vec3(0.5, 0, 0), kSlack));
  // Edge-on: bottom and top contacts count at the top.
  EXPECT_FALSE(SegmentBelowCentre(Vec3(0, 0, -0.5), Vec3(0, 0, 0.5), kSlack));
}

TEST(BelowCentreTest, Triangle) {
  const double s = std::sqrt(3.0) / 2;
  const Vec3 a(0.4, 0, -0.3), b(-0.2, 0.4 * s, -0.3), c(-0.2, -0.4 * s, -0.3);
  EXPECT_TRUE(TriangleBelowCentre(a, b, c, kSlack));
  EXPECT_TRUE(TriangleBelowCentre(c, b, a, kSlack));  // either orientation
  // The same triangle above the centre.
  const Vec3 up(0, 0, 0.6);
  EXPECT_FALSE(TriangleBelowCentre(a + up, b + up, c + up, kSlack));
  // Shifted sideways so that the vertical misses it.
  const Vec3 side(0.5, 0, 0);
  EXPECT_FALSE(TriangleBelowCentre(a + side, b + side, c + side, kSlack));
  // Edge-on from above (collinear projections).
  EXPECT_FALSE(
      TriangleBelowCentre(Vec3(-0.4, 0, -0.3), Vec3(0.4, 0, -0.3), Vec3(0, 0, -0.5), kSlack));
  // Tilted: one contact at the centre's height, the triangle still below there.
  EXPECT_TRUE(TriangleBelowCentre(Vec3(0.5, 0, 0), Vec3(-0.24, -0.3, -0.32),
                                  Vec3(-0.24, 0.3, -0.32), kSlack));
}

// ---- Geometric supports on hand-built packings ----

TEST(GeometricSupportsTest, FloorWithinTheTolerance) {
  // Resting, overlapping, within the tolerance, beyond it.
  const Supports s = GeometricOrDie(
      Disks(Boundary::kWalls, 10, {{1, 0.5}, {3, 0.49}, {5, 0.5 + 0.5e-6}, {7, 0.5 + 2e-6}}));
  EXPECT_TRUE(s.OnFloor(0));
  EXPECT_TRUE(s.OnFloor(1));
  EXPECT_TRUE(s.OnFloor(2));
  EXPECT_FALSE(s.IsStable(3));
  EXPECT_EQ(s.of[3], (Slots{kNone, kNone, kNone}));
}

TEST(GeometricSupportsTest, SideWallAndADisk) {
  // A leans on the wall and rests on B (A -> B = (0.8, -0.6)).
  const Supports left = GeometricOrDie(Disks(Boundary::kWalls, 5, {{0.5, 1.1}, {1.3, 0.5}}));
  EXPECT_EQ(left.of[0], (Slots{kLeftWall, 1, kNone}));
  const Supports right = GeometricOrDie(Disks(Boundary::kWalls, 5, {{4.5, 1.1}, {3.7, 0.5}}));
  EXPECT_EQ(right.of[0], (Slots{1, kRightWall, kNone}));
  // Soft walls (model D) are walls too.
  const Supports soft = GeometricOrDie(Disks(Boundary::kSoftWalls, 5, {{0.5, 1.1}, {1.3, 0.5}}));
  EXPECT_EQ(soft.of[0], (Slots{kLeftWall, 1, kNone}));
  // A periodic box has no wall: A has one contact and is unstable.
  const Supports periodic = GeometricOrDie(Disks(Boundary::kPeriodic, 5, {{0.5, 1.1}, {1.3, 0.5}}));
  EXPECT_FALSE(periodic.IsStable(0));
}

TEST(GeometricSupportsTest, WallAndAHorizontalNeighbourIsNoSupport) {
  // Both contact points at the centre's height: the segment passes through it.
  const Supports s = GeometricOrDie(Disks(Boundary::kWalls, 5, {{0.5, 2}, {1.5, 2}}));
  EXPECT_FALSE(s.IsStable(0));
}

TEST(GeometricSupportsTest, LowestContactsOfALatticeDisk) {
  // A triangular patch: disk 6 touches two disks below, two beside, two above;
  // its supports are the two below. Disk 5 touches one below-left, one below-right,
  // one beside and one above.
  const double h = std::sqrt(3.0) / 2, z1 = 0.5 + h, z2 = 0.5 + 2 * h;
  const Supports s = GeometricOrDie(Disks(Boundary::kWalls, 5,
                                          {{0.5, 0.5},
                                           {1.5, 0.5},
                                           {2.5, 0.5},
                                           {3.5, 0.5},
                                           {4.5, 0.5},
                                           {1, z1},
                                           {2, z1},
                                           {3, z1},
                                           {4, z1},
                                           {1.5, z2},
                                           {2.5, z2}}));
  EXPECT_EQ(s.of[5], (Slots{0, 1, kNone}));
  EXPECT_EQ(s.of[6], (Slots{1, 2, kNone}));
  EXPECT_EQ(s.of[9], (Slots{5, 6, kNone}));
}

TEST(GeometricSupportsTest, RightBelowAndBeside) {
  // A sits exactly on top of B and touches C beside it: the contact under the
  // centre and the side contact make a valid pair (listed first: smaller x).
  const Supports s =
      GeometricOrDie(Disks(Boundary::kWalls, 10, {{2, 1.5}, {2, 0.5}, {3, 1.5}, {3, 0.5}}));
  EXPECT_EQ(s.of[0], (Slots{1, 2, kNone}));
  // A disk balanced on a single disk is not stable.
  const Supports alone = GeometricOrDie(Disks(Boundary::kWalls, 10, {{2, 1.5}, {2, 0.5}}));
  EXPECT_FALSE(alone.IsStable(0));
}

TEST(GeometricSupportsTest, SmallDiskInAPocket) {
  // Polydisperse: r = 0.3 between two touching unit disks.
  Bed bed = Disks(Boundary::kWalls, 10, {{2, 0.5}, {3, 0.5}});
  bed.pos.emplace_back(2.5, 0, 0.5 + std::sqrt(0.8 * 0.8 - 0.25));
  bed.radius.push_back(0.3);
  EXPECT_EQ(GeometricOrDie(bed).of[2], (Slots{0, 1, kNone}));
}

TEST(GeometricSupportsTest, ToleranceOption) {
  // U1 and U2 of an arch, 1e-4 apart: in contact only with a wider tolerance.
  const std::vector<std::pair<double, double>> xz = {
      {2, 0.5}, {4.6 + 1e-4, 0.5}, {2.8, 1.1}, {3.8 + 1e-4, 1.1}};
  const Bed bed = Disks(Boundary::kWalls, 10, xz);
  EXPECT_FALSE(GeometricOrDie(bed).IsStable(2));
  const Supports wide = GeometricOrDie(bed, {.contact_tolerance = 1e-3});
  EXPECT_EQ(wide.of[2], (Slots{0, 3, kNone}));
  EXPECT_EQ(FindArches(wide).arches, 1);
}

Bed Spheres(double width, double depth, const std::vector<Vec3>& pos) {
  Bed bed;
  bed.container =
      Container{.dim = 3, .width = width, .depth = depth, .boundary = Boundary::kPeriodic};
  bed.pos = pos;
  bed.radius.assign(pos.size(), 0.5);
  return bed;
}

TEST(GeometricSupportsTest, SphereOnThreeTouchingSpheres) {
  // Three touching spheres on the floor, a fourth on top at sqrt(2/3) above
  // their plane, and a fifth touching the top one higher up (a contact that
  // must not be chosen: a lower triangle exists).
  const double rc = 1 / std::sqrt(3.0);  // circumradius of the unit triangle
  std::vector<Vec3> pos;
  for (int k = 0; k < 3; ++k) {
    const double angle = std::numbers::pi / 2 + k * 2 * std::numbers::pi / 3;
    pos.emplace_back(3 + rc * std::cos(angle), 3 + rc * std::sin(angle), 0.5);
  }
  const Vec3 top(3, 3, 0.5 + std::sqrt(2.0 / 3.0));
  pos.push_back(top);
  pos.push_back(top + Vec3(0.8, 0, 0.6));
  const Supports s = GeometricOrDie(Spheres(6, 6, pos));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.of[i], (Slots{kFloor, kFloor, kFloor}));
  EXPECT_EQ(s.of[3], (Slots{0, 1, 2}));
  EXPECT_FALSE(s.IsStable(4));  // one contact only
}

TEST(GeometricSupportsTest, SphereInAGrooveIsUnstable) {
  // Two supports are not enough in 3D.
  const Supports s = GeometricOrDie(
      Spheres(6, 6, {Vec3(2.5, 3, 0.5), Vec3(3.5, 3, 0.5), Vec3(3, 3, 0.5 + std::sqrt(0.75))}));
  EXPECT_FALSE(s.IsStable(2));
}

TEST(GeometricSupportsTest, SphereAcrossThePeriodicCorner) {
  // The pyramid of SphereOnThreeTouchingSpheres moved to the corner x = y = 0.
  const double rc = 1 / std::sqrt(3.0), w = 6;
  std::vector<Vec3> pos;
  for (int k = 0; k < 3; ++k) {
    const double angle = std::numbers::pi / 2 + k * 2 * std::numbers::pi / 3;
    pos.emplace_back(Container::Wrap(rc * std::cos(angle), w),
                     Container::Wrap(rc * std::sin(angle), w), 0.5);
  }
  pos.emplace_back(0, 0, 0.5 + std::sqrt(2.0 / 3.0));
  EXPECT_EQ(GeometricOrDie(Spheres(w, w, pos)).of[3], (Slots{0, 1, 2}));
}

TEST(GeometricSupportsTest, EmptyBed) {
  Bed bed;
  const Supports s = GeometricOrDie(bed);
  EXPECT_EQ(s.size(), 0);
  EXPECT_EQ(s.dim, 2);
}

TEST(GeometricSupportsTest, RefusesBadInput) {
  const Bed good = Disks(Boundary::kWalls, 10, {{1, 0.5}, {2, 0.5}});
  ASSERT_TRUE(GeometricSupports(good).ok());
  const auto refused = [](const Bed& bed, const GeometricOptions& opt = {}) {
    return GeometricSupports(bed, opt).status().code() == absl::StatusCode::kInvalidArgument;
  };
  EXPECT_TRUE(refused(good, {.contact_tolerance = -1e-6}));
  EXPECT_TRUE(refused(good, {.contact_tolerance = std::numeric_limits<double>::quiet_NaN()}));
  EXPECT_TRUE(refused(good, {.contact_tolerance = std::numeric_limits<double>::infinity()}));
  Bed b = good;
  b.radius.pop_back();
  EXPECT_TRUE(refused(b));  // sizes differ
  b = good;
  b.radius[1] = 0;
  EXPECT_TRUE(refused(b));
  b = good;
  b.radius[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(refused(b));
  b = good;
  b.pos[1].z() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(refused(b));
  b = good;
  b.pos[1].y() = 0.25;  // 2D beds have y = 0
  EXPECT_TRUE(refused(b));
  b = good;
  b.container.dim = 1;
  EXPECT_TRUE(refused(b));
  b = good;
  b.container.width = 0;
  EXPECT_TRUE(refused(b));
  b = Spheres(6, 6, {Vec3(1, 1, 0.5)});
  b.container.depth = -1;
  EXPECT_TRUE(refused(b));
  // A periodic period of at most twice the contact range (1 + tolerance).
  EXPECT_TRUE(refused(Disks(Boundary::kPeriodic, 2, {{1, 0.5}})));
  EXPECT_FALSE(refused(Disks(Boundary::kPeriodic, 2.01, {{1, 0.5}})));
  EXPECT_TRUE(refused(Spheres(6, 1.5, {Vec3(1, 1, 0.5)})));
}

// ---- Random dense packings: every support is a contact, every stable
// ---- particle's segment passes below its centre, and the rule is complete.

using ::tapsim::testing::Uniform;

// Adds disk (x, z, r) to `bed` (wrapping x in a periodic box).
void Place(Bed& bed, double x, double z, double r) {
  if (bed.container.periodic_x()) x = Container::Wrap(x, bed.container.width);
  bed.pos.emplace_back(x, 0, z);
  bed.radius.push_back(r);
}

// A random dense 2D packing with exact contacts: disks of radius in
// [0.4, 0.6] placed one by one at the lowest position, within 1 d of a random
// abscissa, where each touches two bodies (disks, floor, walls) or the floor,
// and overlaps nothing.
Bed PocketDeposit(Boundary boundary, double width, int n, uint64_t seed) {
  Bed bed;
  bed.container = Box2D(boundary, width);
  const bool walls = bed.container.has_side_walls();
  Uniform u(seed);
  // A spot with no pocket within reach (rare) draws a new abscissa.
  for (int attempt = 0; bed.size() < n && attempt < 10 * n; ++attempt) {
    const double r = u(0.4, 0.6);
    const double xt = walls ? u(r, width - r) : u(0, width);
    // Nearby disks, at their image nearest xt.
    std::vector<Vec3> near;
    std::vector<double> near_r;
    for (int j = 0; j < bed.size(); ++j) {
      double dx = bed.pos[j].x() - xt;
      if (!walls) dx = Container::MinImage(dx, width);
      if (std::abs(dx) < 1 + r + bed.radius[j] + 1e-9) {
        near.emplace_back(xt + dx, 0, bed.pos[j].z());
        near_r.push_back(bed.radius[j]);
      }
    }
    std::vector<std::pair<double, double>> cand = {{xt, r}};  // on the floor
    if (walls) cand.insert(cand.end(), {{r, r}, {width - r, r}});
    for (size_t j = 0; j < near.size(); ++j) {
      const double rr = r + near_r[j], xj = near[j].x(), zj = near[j].z();
      if (const double h2 = rr * rr - (r - zj) * (r - zj); h2 >= 0) {  // floor and j
        cand.insert(cand.end(), {{xj - std::sqrt(h2), r}, {xj + std::sqrt(h2), r}});
      }
      for (const double xw : {r, width - r}) {  // a wall and j
        if (const double h2 = rr * rr - (xw - xj) * (xw - xj); walls && h2 >= 0) {
          cand.insert(cand.end(), {{xw, zj - std::sqrt(h2)}, {xw, zj + std::sqrt(h2)}});
        }
      }
      for (size_t m = j + 1; m < near.size(); ++m) {  // j and m
        const double rm = r + near_r[m];
        const double dx = near[m].x() - xj, dz = near[m].z() - zj, d = std::hypot(dx, dz);
        if (d == 0 || d > rr + rm || d < std::abs(rr - rm)) continue;
        const double a = (rr * rr - rm * rm + d * d) / (2 * d);
        const double h = std::sqrt(std::max(0.0, rr * rr - a * a));
        const double bx = xj + a * dx / d, bz = zj + a * dz / d;
        cand.insert(cand.end(),
                    {{bx - h * dz / d, bz + h * dx / d}, {bx + h * dz / d, bz - h * dx / d}});
      }
    }
    std::optional<std::pair<double, double>> best;
    for (const auto& [x, z] : cand) {
      if (z < r - 1e-12 || std::abs(x - xt) > 1) continue;
      if (walls && (x < r - 1e-12 || x > width - r + 1e-12)) continue;
      bool free = true;
      for (size_t j = 0; j < near.size() && free; ++j) {
        free = std::hypot(x - near[j].x(), z - near[j].z()) >= r + near_r[j] - 1e-9;
      }
      if (free && (!best || std::make_pair(z, x) < std::make_pair(best->second, best->first))) {
        best = {x, z};
      }
    }
    if (best) Place(bed, best->first, best->second, r);
  }
  return bed;
}

// A triangular lattice of unit disks, rows on the floor and up, with each site
// filled with probability `fill`. `width` a whole number: in a periodic box
// the lattice wraps; with walls the even rows touch both walls.
Bed LatticeWithVacancies(Boundary boundary, int width, int rows, double fill, uint64_t seed) {
  Bed bed;
  bed.container = Box2D(boundary, width);
  Uniform u(seed);
  const bool walls = bed.container.has_side_walls();
  for (int row = 0; row < rows; ++row) {
    const int sites = walls && row % 2 ? width - 1 : width;
    for (int m = 0; m < sites; ++m) {
      if (u(0, 1) < fill)
        Place(bed, 0.5 * (row % 2) + 0.5 + m, 0.5 + row * std::sqrt(3.0) / 2, 0.5);
    }
  }
  return bed;
}

// A contact found by brute force, with the unit direction towards it.
struct Contact {
  int id;
  Vec3 u;
};

std::vector<Contact> BruteContacts(const Bed& bed, int i, double tol) {
  std::vector<Contact> out;
  const Vec3& p = bed.pos[i];
  const double r = bed.radius[i];
  for (int j = 0; j < bed.size(); ++j) {
    const Vec3 s = bed.container.Separation(p, bed.pos[j]);
    if (j != i && s.norm() - r - bed.radius[j] <= tol) out.push_back({j, s.normalized()});
  }
  if (bed.container.has_side_walls()) {
    if (p.x() - r <= tol) out.push_back({kLeftWall, Vec3(-1, 0, 0)});
    if (bed.container.width - p.x() - r <= tol) out.push_back({kRightWall, Vec3(1, 0, 0)});
  }
  return out;
}

// Angle of a contact direction from the downward vertical, in [0, pi].
double FromBelow(const Vec3& u) { return std::atan2(std::abs(u.x()), -u.z()); }

// Checks the properties of the geometric supports of a 2D bed of unit-scale
// disks; returns the number of stable particles off the floor.
int CheckRandomPacking(const Bed& bed) {
  double mean_d = 0;
  for (double r : bed.radius) mean_d += 2 * r / bed.size();
  const double tol = kContactTolerance * mean_d;
  const Supports s = GeometricOrDie(bed);
  EXPECT_TRUE(ValidateSupports(s).ok()) << ValidateSupports(s);
  int stable_off_floor = 0;
  for (int i = 0; i < bed.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "particle " << i);
    const bool floor = bed.pos[i].z() - bed.radius[i] <= tol;
    EXPECT_EQ(s.OnFloor(i), floor);
    if (floor) continue;
    const std::vector<Contact> contacts = BruteContacts(bed, i, tol);
    const auto find = [&](int id) -> const Contact* {
      for (const Contact& c : contacts) {
        if (c.id == id) return &c;
      }
      return nullptr;
    };
    // Soundness: every support is a contact, and a stable particle's two
    // contacts lie on either side with an angle below pi between them
    // (through the bottom): the segment passes below the centre.
    for (int k = 0; k < 2; ++k) {
      if (s.of[i][k] != kNone) {
        EXPECT_NE(find(s.of[i][k]), nullptr) << "support " << s.of[i][k];
      }
    }
    if (s.IsStable(i)) {
      ++stable_off_floor;
      const Contact* a = find(s.of[i][0]);
      const Contact* b = find(s.of[i][1]);
      if (a == nullptr || b == nullptr) continue;
      EXPECT_LT(a->u.x(), 0);
      EXPECT_GT(b->u.x(), 0);
      EXPECT_LT(FromBelow(a->u) + FromBelow(b->u), std::numbers::pi);
    }
    // Completeness: the lowest contacts on each side, when they make a valid
    // pair (not marginal), are the supports; when they do not, none is.
    const Contact *left = nullptr, *right = nullptr;
    for (const Contact& c : contacts) {
      const Contact*& side = c.u.x() < 0 ? left : right;
      if (side == nullptr || c.u.z() < side->u.z()) side = &c;
    }
    const double angle =
        left && right ? FromBelow(left->u) + FromBelow(right->u) : 2 * std::numbers::pi;
    if (angle < std::numbers::pi - 1e-6) {
      EXPECT_EQ(s.of[i], (Slots{left->id, right->id, kNone}));
    } else if (angle > std::numbers::pi + 1e-6) {
      EXPECT_FALSE(s.IsStable(i));
    }
  }

  // The arches of these supports: members of one arch are joined by mutual
  // pairs, every mutual pair shares an arch, and the counts agree.
  const ArchStats a = FindArches(s);
  std::set<int> seen;
  int64_t members = 0;
  for (const auto& [size, count] : a.size_counts) members += size * count;
  EXPECT_EQ(members, a.particles_in_arches);
  for (int i = 0; i < bed.size(); ++i) {
    bool mutual = false;
    for (int k = 0; k < 2; ++k) {
      const int j = s.of[i][k];
      if (j < 0 || !s.HasSupport(j, i)) continue;
      mutual = true;
      EXPECT_EQ(a.arch_of[i], a.arch_of[j]);
    }
    EXPECT_EQ(mutual, a.arch_of[i] >= 0) << i;
    if (a.arch_of[i] >= 0 && seen.insert(a.arch_of[i]).second) {
      EXPECT_EQ(a.arch_of[i], static_cast<int>(seen.size()) - 1);  // numbered by first member
    }
  }
  EXPECT_EQ(static_cast<int>(seen.size()), a.arches);
  return stable_off_floor;
}

TEST(GeometricSupportsPropertyTest, RandomPocketDepositWithWalls) {
  const Bed bed = PocketDeposit(Boundary::kWalls, 10, 150, 20240611);
  ASSERT_EQ(bed.size(), 150);
  EXPECT_GT(CheckRandomPacking(bed), 120);
}

TEST(GeometricSupportsPropertyTest, RandomPocketDepositPeriodic) {
  const Bed bed = PocketDeposit(Boundary::kPeriodic, 9.3, 150, 7);
  ASSERT_EQ(bed.size(), 150);
  EXPECT_GT(CheckRandomPacking(bed), 120);
}

TEST(GeometricSupportsPropertyTest, LatticeWithVacancies) {
  for (const Boundary boundary : {Boundary::kWalls, Boundary::kPeriodic}) {
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(::testing::Message() << BoundaryName(boundary) << " seed " << seed);
      const Bed bed = LatticeWithVacancies(boundary, 12, 12, 0.75, seed);
      EXPECT_GT(CheckRandomPacking(bed), 60);
      EXPECT_GT(FindArches(GeometricOrDie(bed)).arches, 0);
    }
  }
}

}  // namespace
}  // namespace tapsim::sim
