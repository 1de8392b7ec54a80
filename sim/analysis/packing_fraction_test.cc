#include "sim/analysis/packing_fraction.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "sim/testing/uniform.h"

namespace tapsim::sim {
namespace {

using std::numbers::pi;

constexpr double kR = 0.5;  // monodisperse radius, in d

// Tolerances: absolute (for r = 0.5) unless said otherwise.
constexpr double kExact = 1e-12;        // closed forms, exact packings, fine references
constexpr double kTight = 1e-14;        // DiskRectangleArea against closed forms
constexpr double kHighCount = 1e-9;     // against the midpoint sum over 10^6 columns
constexpr double kSplitSum = 1e-13;     // relative to the ball: SphereBoxVolume additivity
constexpr double kReference3d = 1e-12;  // relative to the ball: vs ReferenceSphereBox

const double kDiskArea = pi * kR * kR;
const double kBallVolume = 4.0 / 3.0 * pi * kR * kR * kR;
const double kRowSpacing = std::sqrt(3.0) / 2;  // triangular lattice, touching disks

// ---- Numerical references, by methods other than the code under test ----

using ::tapsim::testing::Uniform;

// Integral of f over [a, b], split at the `cuts` that fall inside. Each piece
// goes through t = ta + L (3u^2 - 2u^3), which turns sqrt behaviour at its ends
// into analytic behaviour, then composite Simpson with `intervals` intervals.
double Integrate(const std::function<double(double)>& f, double a, double b,
                 std::vector<double> cuts, int intervals = 2000) {
  std::erase_if(cuts, [&](double t) { return t <= a || t >= b; });
  cuts.push_back(a);
  cuts.push_back(b);
  std::sort(cuts.begin(), cuts.end());
  double total = 0;
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double ta = cuts[k], length = cuts[k + 1] - cuts[k];
    const auto g = [&](double u) {
      return f(ta + length * u * u * (3 - 2 * u)) * length * 6 * u * (1 - u);
    };
    const double h = 1.0 / intervals;
    double sum = g(0) + g(1);
    for (int i = 1; i < intervals; ++i) sum += (i % 2 ? 4 : 2) * g(i * h);
    total += sum * h / 3;
  }
  return total;
}

double HalfChord(double r, double offset) {
  return std::sqrt(std::max(0.0, r * r - offset * offset));
}

// Length of the chord of half-length s about cz that lies in [z0, z1].
double ClippedChord(double cz, double s, double z0, double z1) {
  return std::max(0.0, std::min(z1, cz + s) - std::max(z0, cz - s));
}

// Disk-rectangle area as the integral over x of the clipped vertical chord,
// split where the chord's clipping changes.
double ReferenceDiskRectangle(double cx, double cz, double r, double x0, double x1, double z0,
                              double z1) {
  const double a = std::max(x0, cx - r), b = std::min(x1, cx + r);
  if (b <= a) return 0;
  std::vector<double> cuts;
  for (double z : {z0, z1}) {
    if (std::abs(z - cz) >= r) continue;
    cuts.push_back(cx - HalfChord(r, z - cz));
    cuts.push_back(cx + HalfChord(r, z - cz));
  }
  return Integrate([&](double x) { return ClippedChord(cz, HalfChord(r, x - cx), z0, z1); }, a, b,
                   cuts, 20000);
}

// The same area as a plain midpoint sum over `columns` columns (no splitting).
double MidpointDiskRectangle(double cx, double cz, double r, double x0, double x1, double z0,
                             double z1, int columns) {
  const double a = std::max(x0, cx - r), b = std::min(x1, cx + r);
  if (b <= a) return 0;
  const double h = (b - a) / columns;
  double sum = 0;
  for (int i = 0; i < columns; ++i) {
    sum += ClippedChord(cz, HalfChord(r, a + (i + 0.5) * h - cx), z0, z1);
  }
  return sum * h;
}

// Sphere-box volume integrated over x (the implementation integrates over z)
// of the y-z cross-sections (DiskRectangleArea, checked on its own below), split where a
// cross-section circle touches a y or z edge line or passes through a corner of the box's
// y-z face.
double ReferenceSphereBox(const Vec3& c, double r, const Vec3& lo, const Vec3& hi) {
  const double a = std::max(lo.x(), c.x() - r), b = std::min(hi.x(), c.x() + r);
  if (b <= a) return 0;
  std::vector<double> distances;
  for (double dy : {lo.y() - c.y(), hi.y() - c.y()}) {
    distances.push_back(std::abs(dy));
    for (double dz : {lo.z() - c.z(), hi.z() - c.z()}) {
      distances.push_back(std::abs(dz));
      distances.push_back(std::hypot(dy, dz));
    }
  }
  std::vector<double> cuts;
  for (double d : distances) {
    if (d >= r) continue;
    cuts.push_back(c.x() - HalfChord(r, d));
    cuts.push_back(c.x() + HalfChord(r, d));
  }
  const auto area = [&](double x) {
    return DiskRectangleArea(c.y(), c.z(), HalfChord(r, x - c.x()), lo.y(), hi.y(), lo.z(), hi.z());
  };
  return Integrate(area, a, b, cuts, 4000);
}

// ---- Hand-built beds ----

Bed MakeBed(int dim, double width, double depth, Boundary boundary) {
  Bed bed;
  bed.container.dim = dim;
  bed.container.width = width;
  bed.container.depth = depth;
  bed.container.boundary = boundary;
  return bed;
}

void Add(Bed& bed, double x, double y, double z, double r = kR) {
  bed.pos.emplace_back(x, y, z);
  bed.radius.push_back(r);
}

// Disks of diameter 1 on a square lattice filling a walled box of `columns` width.
Bed SquareLattice(int columns, int rows) {
  Bed bed = MakeBed(2, columns, 0, Boundary::kWalls);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) Add(bed, 0.5 + i, 0, 0.5 + j);
  }
  return bed;
}

double TriangularRowHeight(int j) { return 0.5 + j * kRowSpacing; }

// Touching disks in rows sqrt(3)/2 apart, odd rows shifted by 1/2; periodic x.
Bed TriangularLattice(int columns, int rows) {
  Bed bed = MakeBed(2, columns, 0, Boundary::kPeriodic);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) {
      Add(bed, Container::Wrap(0.5 + i + 0.5 * (j % 2), columns), 0, TriangularRowHeight(j));
    }
  }
  return bed;
}

// Spheres of diameter 1 on a simple cubic lattice, periodic n x n cross-section.
Bed SimpleCubicLattice(int n, int layers) {
  Bed bed = MakeBed(3, n, n, Boundary::kPeriodic);
  for (int k = 0; k < layers; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) Add(bed, 0.5 + i, 0.5 + j, 0.5 + k);
    }
  }
  return bed;
}

// ---- DiskBandArea and SphereSlabVolume ----

TEST(DiskBandAreaTest, KnownValues) {
  const double cz = 1.3;
  EXPECT_NEAR(DiskBandArea(cz, kR, -5, 5), kDiskArea, kExact);
  EXPECT_NEAR(DiskBandArea(cz, kR, cz, 5), kDiskArea / 2, kExact);
  EXPECT_NEAR(DiskBandArea(cz, kR, -5, cz), kDiskArea / 2, kExact);
  // Band |z - cz| <= r/2: two triangles of half-angle 60 degrees plus sectors.
  EXPECT_NEAR(DiskBandArea(cz, kR, cz - kR / 2, cz + kR / 2),
              kR * kR * (std::sqrt(3.0) / 2 + pi / 3), kExact);
  // Segment above z = cz + r/2: central angle 2 pi / 3, area r^2 (t - sin t) / 2.
  EXPECT_NEAR(DiskBandArea(cz, kR, cz + kR / 2, 9),
              kR * kR * (2 * pi / 3 - std::sin(2 * pi / 3)) / 2, kExact);
  EXPECT_EQ(DiskBandArea(cz, kR, cz + kR, cz + 2), 0.0);
  EXPECT_EQ(DiskBandArea(cz, kR, 2, 1), 0.0);
}

TEST(DiskBandAreaTest, MatchesNumericIntegration) {
  Uniform uniform(11);
  for (int trial = 0; trial < 50; ++trial) {
    const double cz = uniform(0, 2), r = uniform(0.2, 1);
    const double z0 = uniform(cz - 1.2 * r, cz + r), z1 = z0 + uniform(0.01, 2 * r);
    const double a = std::max(z0, cz - r), b = std::min(z1, cz + r);
    const double numeric =
        b > a ? Integrate([&](double z) { return 2 * HalfChord(r, z - cz); }, a, b, {}) : 0;
    EXPECT_NEAR(DiskBandArea(cz, r, z0, z1), numeric, kExact) << "trial " << trial;
  }
}

TEST(SphereSlabVolumeTest, KnownValues) {
  const double cz = 0.7;
  EXPECT_NEAR(SphereSlabVolume(cz, kR, -5, 5), kBallVolume, kExact);
  EXPECT_NEAR(SphereSlabVolume(cz, kR, cz, 5), kBallVolume / 2, kExact);
  // Cap of height t: pi t^2 (3r - t) / 3.
  const double t = 0.2;
  EXPECT_NEAR(SphereSlabVolume(cz, kR, cz + kR - t, 9), pi * t * t * (3 * kR - t) / 3, kExact);
  EXPECT_NEAR(SphereSlabVolume(cz, kR, cz - kR / 2, cz + kR / 2), 11.0 / 12.0 * pi * kR * kR * kR,
              kExact);
  EXPECT_EQ(SphereSlabVolume(cz, kR, cz - 3, cz - kR), 0.0);
  EXPECT_EQ(SphereSlabVolume(cz, kR, 1, 1), 0.0);
}

TEST(SphereSlabVolumeTest, MatchesNumericIntegration) {
  Uniform uniform(12);
  for (int trial = 0; trial < 50; ++trial) {
    const double cz = uniform(0, 2), r = uniform(0.2, 1);
    const double z0 = uniform(cz - 1.2 * r, cz + r), z1 = z0 + uniform(0.01, 2 * r);
    const double a = std::max(z0, cz - r), b = std::min(z1, cz + r);
    const auto section = [&](double z) { return pi * std::pow(HalfChord(r, z - cz), 2); };
    const double numeric = b > a ? Integrate(section, a, b, {}) : 0;
    EXPECT_NEAR(SphereSlabVolume(cz, r, z0, z1), numeric, kExact) << "trial " << trial;
  }
}

// ---- DiskRectangleArea ----

TEST(DiskRectangleAreaTest, WholeDiskAndNoDisk) {
  const double cx = 1.2, cz = 0.8;
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, -3, 3, -3, 3), kDiskArea, kTight);
  // The bounding square itself: all four sides tangent.
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx - kR, cx + kR, cz - kR, cz + kR), kDiskArea, kTight);
  // Touching a side, or beyond a side.
  EXPECT_EQ(DiskRectangleArea(cx, cz, kR, cx + kR, cx + 2, -3, 3), 0.0);
  EXPECT_EQ(DiskRectangleArea(cx, cz, kR, -3, 3, cz - 2, cz - 1), 0.0);
  // Inside the bounding square but outside the disk: the corner region.
  EXPECT_EQ(DiskRectangleArea(cx, cz, kR, cx + 0.75 * kR, cx + kR, cz + 0.75 * kR, cz + kR), 0.0);
  // Touching at one point: the rectangle's corner lies on the circle.
  const double s = kR / std::sqrt(2.0);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx + s, cx + 3, cz + s, cz + 3), 0.0, kTight);
  EXPECT_EQ(DiskRectangleArea(cx, cz, kR, cx, cx, -3, 3), 0.0);  // zero width
  EXPECT_EQ(DiskRectangleArea(cx, cz, 0.0, -3, 3, -3, 3), 0.0);  // no disk
}

TEST(DiskRectangleAreaTest, HalfPlanesQuartersAndSegments) {
  const double cx = -0.4, cz = 2.1, big = 10;
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx, big, -big, big), kDiskArea / 2, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, -big, big, -big, cz), kDiskArea / 2, kTight);
  // Centre at each of the four corners of a large rectangle.
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx, big, cz, big), kDiskArea / 4, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, -big, cx, cz, big), kDiskArea / 4, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx, big, -big, cz), kDiskArea / 4, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, -big, cx, -big, cz), kDiskArea / 4, kTight);
  // Segments beyond a chord at r/2 (central angle 2 pi / 3), whole and halved.
  const double segment = kR * kR * (2 * pi / 3 - std::sin(2 * pi / 3)) / 2;
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx + kR / 2, big, -big, big), segment, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, -big, big, -big, cz - kR / 2), segment, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx, big, cz + kR / 2, big), segment / 2, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, -big, cx, -big, cz - kR / 2), segment / 2, kTight);
}

TEST(DiskRectangleAreaTest, RectangleInsideDiskAndCornerInside) {
  const double cx = 0.3, cz = 0.6;
  // A rectangle inside the disk is its own area.
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx - 0.1, cx + 0.2, cz - 0.3, cz + 0.1), 0.12, kTight);
  // Quadrant beyond the inner corner (b, b), b = r/2: the integral of
  // sqrt(r^2 - x^2) - b over b <= x <= c = sqrt(r^2 - b^2), whose primitive of
  // sqrt(r^2 - x^2) is (x sqrt(r^2 - x^2) + r^2 asin(x / r)) / 2.
  const double b = kR / 2, c = HalfChord(kR, b);
  const double primitive_c = 0.5 * (c * HalfChord(kR, c) + kR * kR * std::asin(c / kR));
  const double primitive_b = 0.5 * (b * HalfChord(kR, b) + kR * kR * std::asin(b / kR));
  const double exact = primitive_c - primitive_b - b * (c - b);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx + b, 5, cz + b, 5), exact, kTight);
  // Corners of the rectangle on the circle at 45 degrees: square plus 4 segments.
  const double s = kR / std::sqrt(2.0);
  const double square = 4 * s * s, quarter_segment = (kDiskArea - square) / 4;
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx - s, cx + s, cz - s, cz + s), square, kTight);
  EXPECT_NEAR(DiskRectangleArea(cx, cz, kR, cx - s, cx + s, cz - s, 9), square + quarter_segment,
              kTight);
}

TEST(DiskRectangleAreaTest, PartitionsOfThePlaneSumToTheDisk) {
  Uniform uniform(21);
  for (int trial = 0; trial < 200; ++trial) {
    const double cx = uniform(-1, 1), cz = uniform(-1, 1), big = 10;
    const double px = uniform(cx - 0.6, cx + 0.6), pz = uniform(cz - 0.6, cz + 0.6);
    const double x_mid[4] = {-big, px, px + uniform(0, 0.6), big};
    const double z_mid[4] = {-big, pz, pz + uniform(0, 0.6), big};
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        sum += DiskRectangleArea(cx, cz, kR, x_mid[i], x_mid[i + 1], z_mid[j], z_mid[j + 1]);
      }
    }
    EXPECT_NEAR(sum, kDiskArea, kTight) << "trial " << trial;
  }
}

TEST(DiskRectangleAreaTest, RandomRectanglesMatchNumericalReferences) {
  Uniform uniform(22);
  for (int trial = 0; trial < 40; ++trial) {
    const double cx = uniform(-1, 1), cz = uniform(-1, 1), r = kR;
    const double x0 = uniform(cx - 0.7, cx + 0.5), x1 = x0 + uniform(0.02, 1.2);
    const double z0 = uniform(cz - 0.7, cz + 0.5), z1 = z0 + uniform(0.02, 1.2);
    const double area = DiskRectangleArea(cx, cz, r, x0, x1, z0, z1);
    EXPECT_NEAR(area, ReferenceDiskRectangle(cx, cz, r, x0, x1, z0, z1), kExact)
        << "trial " << trial;
    if (trial < 10) {
      EXPECT_NEAR(area, MidpointDiskRectangle(cx, cz, r, x0, x1, z0, z1, 1000000), kHighCount)
          << "trial " << trial;
    }
  }
}

// ---- SphereBoxVolume ----

TEST(SphereBoxVolumeTest, WholeSphereAndOctants) {
  const Vec3 c(0.3, -0.2, 1.1);
  const Vec3 big(5, 5, 5);
  EXPECT_NEAR(SphereBoxVolume(c, kR, c - big, c + big), kBallVolume, kExact);
  EXPECT_NEAR(SphereBoxVolume(c, kR, c - Vec3(kR, kR, kR), c + Vec3(kR, kR, kR)), kBallVolume,
              kExact);
  // Centre at a corner (each of the 8 octants), on a face, on an edge.
  for (int octant = 0; octant < 8; ++octant) {
    Vec3 lo = c, hi = c;
    for (int axis = 0; axis < 3; ++axis) {
      if (octant & (1 << axis)) {
        hi[axis] += 5;
      } else {
        lo[axis] -= 5;
      }
    }
    EXPECT_NEAR(SphereBoxVolume(c, kR, lo, hi), kBallVolume / 8, kExact) << octant;
  }
  EXPECT_NEAR(SphereBoxVolume(c, kR, c - big, Vec3(c.x(), 9, 9)), kBallVolume / 2, kExact);
  EXPECT_NEAR(SphereBoxVolume(c, kR, c - big, Vec3(9, c.y(), 9)), kBallVolume / 2, kExact);
  EXPECT_NEAR(SphereBoxVolume(c, kR, c - big, Vec3(9, 9, c.z())), kBallVolume / 2, kExact);
  EXPECT_NEAR(SphereBoxVolume(c, kR, c - big, Vec3(c.x(), c.y(), 9)), kBallVolume / 4, kExact);
  EXPECT_NEAR(SphereBoxVolume(c, kR, Vec3(c.x(), -9, c.z()), c + big), kBallVolume / 4, kExact);
  EXPECT_EQ(SphereBoxVolume(c, kR, c + Vec3(kR, -1, -1), c + Vec3(2, 1, 1)), 0.0);
  // Inside the bounding box but outside the ball, around one of its corners.
  const Vec3 corner = c + Vec3(0.7, 0.7, 0.7) * kR;
  EXPECT_EQ(SphereBoxVolume(c, kR, corner, c + big), 0.0);
}

TEST(SphereBoxVolumeTest, FullCrossSectionIsASlab) {
  Uniform uniform(31);
  const Vec3 c(1.0, 2.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double z0 = uniform(c.z() - 0.7, c.z() + 0.5), z1 = z0 + uniform(0.01, 1.2);
    const Vec3 lo(c.x() - kR - uniform(0, 1), c.y() - kR, z0);
    const Vec3 hi(c.x() + kR, c.y() + kR + uniform(0, 1), z1);
    EXPECT_NEAR(SphereBoxVolume(c, kR, lo, hi), SphereSlabVolume(c.z(), kR, z0, z1), kExact);
  }
  // A box narrower than the sphere, but only over a polar cap whose widest
  // cross-section fits inside it.
  EXPECT_NEAR(SphereBoxVolume(c, kR, c + Vec3(-0.3, -0.3, 0.45), c + Vec3(0.3, 0.3, 1)),
              SphereSlabVolume(c.z(), kR, c.z() + 0.45, c.z() + 1), kExact);
}

TEST(SphereBoxVolumeTest, SplittingABoxConservesVolume) {
  Uniform uniform(32);
  for (int trial = 0; trial < 60; ++trial) {
    const Vec3 c(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    Vec3 lo, hi;
    for (int axis = 0; axis < 3; ++axis) {
      lo[axis] = uniform(c[axis] - 0.7, c[axis] + 0.3);
      hi[axis] = lo[axis] + uniform(0.1, 1.2);
    }
    const int axis = trial % 3;
    const double cut = uniform(lo[axis], hi[axis]);
    Vec3 left_hi = hi, right_lo = lo;
    left_hi[axis] = cut;
    right_lo[axis] = cut;
    const double whole = SphereBoxVolume(c, kR, lo, hi);
    const double parts = SphereBoxVolume(c, kR, lo, left_hi) + SphereBoxVolume(c, kR, right_lo, hi);
    EXPECT_NEAR(whole, parts, kSplitSum * kBallVolume) << "trial " << trial;
  }
}

TEST(SphereBoxVolumeTest, TwentySevenCellsSumToTheBall) {
  Uniform uniform(33);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec3 c(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    double planes[3][4];
    for (int axis = 0; axis < 3; ++axis) {
      const double p = uniform(c[axis] - 0.6, c[axis] + 0.4);
      const double q = p + uniform(0, 0.6);
      planes[axis][0] = -10;
      planes[axis][1] = p;
      planes[axis][2] = q;
      planes[axis][3] = 10;
    }
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        for (int k = 0; k < 3; ++k) {
          const Vec3 lo(planes[0][i], planes[1][j], planes[2][k]);
          const Vec3 hi(planes[0][i + 1], planes[1][j + 1], planes[2][k + 1]);
          sum += SphereBoxVolume(c, kR, lo, hi);
        }
      }
    }
    EXPECT_NEAR(sum, kBallVolume, kSplitSum * kBallVolume) << "trial " << trial;
  }
}

TEST(SphereBoxVolumeTest, RandomBoxesMatchNumericalReference) {
  Uniform uniform(34);
  for (int trial = 0; trial < 40; ++trial) {
    const Vec3 c(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    const double r = uniform(0.3, 0.7);
    Vec3 lo, hi;
    for (int axis = 0; axis < 3; ++axis) {
      lo[axis] = uniform(c[axis] - 1.4 * r, c[axis] + r);
      hi[axis] = lo[axis] + uniform(0.05, 2.4 * r);
    }
    const double volume = 4.0 / 3.0 * pi * r * r * r;
    EXPECT_NEAR(SphereBoxVolume(c, r, lo, hi), ReferenceSphereBox(c, r, lo, hi),
                kReference3d * volume)
        << "trial " << trial;
  }
}

// ---- BedHeight ----

TEST(BedHeightTest, HighestAndRobustTops) {
  Bed bed = MakeBed(2, 3.0, 0, Boundary::kWalls);
  for (double z : {0.5, 2.0, 1.5, 1.0, 2.5}) Add(bed, 1.0, 0, z);  // tops z + 0.5
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kHighestTop), 3.0);
  // n = floor(W) = 3: mean of the tops 3.0, 2.5, 2.0.
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kRobustTop), 2.5);
  bed.container.width = 4.9;  // n = 4
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kRobustTop), 2.25);
  bed.container.width = 0.5;  // n = max(1, 0) = 1
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kRobustTop), 3.0);
  bed.container.width = 20;  // n capped at the 5 particles
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kRobustTop), 2.0);
}

TEST(BedHeightTest, RobustTopCountsTheCrossSectionIn3d) {
  Bed bed = MakeBed(3, 2.0, 1.5, Boundary::kPeriodic);  // n = floor(3.0) = 3
  for (double z : {4.5, 0.5, 3.5, 1.5, 2.5}) Add(bed, 0.5, 0.5, z, 0.5);
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kHighestTop), 5.0);
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kRobustTop), 4.0);
  bed.container.width = 3.3;  // 3.3 * 10 counts 33 even if the product rounds low
  bed.container.depth = 10;
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kRobustTop), 3.0);  // capped at 5
  // Radii count: a big low particle can be the top.
  Add(bed, 1, 1, 1.0, 4.5);
  EXPECT_DOUBLE_EQ(BedHeight(bed, HeightRule::kHighestTop), 5.5);
}

// ---- Hand-built packings ----

TEST(PackingTest, SquareLatticeIsPiOverFour) {
  const Bed bed = SquareLattice(6, 8);  // h = 8, window [2, 6] ends in gaps
  const PackingMeasure m = MeasurePacking(bed, HeightRule::kHighestTop);
  EXPECT_DOUBLE_EQ(m.height, 8.0);
  EXPECT_NEAR(m.phi, pi / 4, kExact);
  // x in [1.5, 4.5] cuts two columns through their centres.
  EXPECT_NEAR(m.phi_half, pi / 4, kExact);
  // Band ends on row centre lines: two half rows and three full ones.
  EXPECT_NEAR(PhiInBand(bed, 2.5, 6.5), pi / 4, kExact);
  EXPECT_NEAR(PhiInBox(bed, 1.0, 5.0, 0, 0, 2.5, 6.5), pi / 4, kExact);
}

TEST(PackingTest, TriangularLatticeIsTheDensestPacking) {
  const Bed bed = TriangularLattice(8, 12);
  const double densest = pi / (2 * std::sqrt(3.0));
  // Any band of a whole number of row spacings away from the ends of the
  // stack holds exactly one disk per column per spacing.
  for (double start : {0.0, 0.3, 0.5}) {
    const double z0 = TriangularRowHeight(2) + start, z1 = z0 + 5 * kRowSpacing;
    EXPECT_NEAR(PhiInBand(bed, z0, z1), densest, kExact) << start;
    // Any box of whole-number width likewise, wherever it sits in x.
    EXPECT_NEAR(PhiInBox(bed, 2.0, 6.0, 0, 0, z0, z1), densest, kExact) << start;
    EXPECT_NEAR(PhiInBox(bed, 1.3, 4.3, 0, 0, z0, z1), densest, kExact) << start;
  }
}

TEST(PackingTest, SingleDiskCutByTheWindowEdge) {
  Bed bed = MakeBed(2, 4.0, 0, Boundary::kWalls);
  Add(bed, 2.0, 0, 1.0);
  EXPECT_NEAR(PhiInBand(bed, 1.0, 3.0), (kDiskArea / 2) / (4.0 * 2.0), kExact);
  const double segment = kR * kR * (2 * pi / 3 - std::sin(2 * pi / 3)) / 2;
  EXPECT_NEAR(PhiInBand(bed, 1.25, 3.0), segment / (4.0 * 1.75), kExact);
  EXPECT_NEAR(PhiInBox(bed, 2.0, 3.0, 0, 0, 1.0, 3.0), (kDiskArea / 4) / 2.0, kExact);
  // In 2D the y limits are ignored.
  EXPECT_EQ(PhiInBox(bed, 2.0, 3.0, 7, 8, 1.0, 3.0), PhiInBox(bed, 2.0, 3.0, 0, 0, 1.0, 3.0));
  // Centres never count: a disk centred outside still contributes its part.
  EXPECT_NEAR(PhiInBox(bed, 0.0, 4.0, 0, 0, 1.25, 2.0), segment / 3.0, kExact);
}

TEST(PackingTest, SimpleCubicLatticeIsPiOverSix) {
  const Bed bed = SimpleCubicLattice(6, 8);
  const PackingMeasure m = MeasurePacking(bed, HeightRule::kHighestTop);
  EXPECT_DOUBLE_EQ(m.height, 8.0);
  EXPECT_NEAR(m.phi, pi / 6, kExact);
  // [1.5, 4.5]^2 cuts spheres through their centres at faces and edges.
  EXPECT_NEAR(m.phi_half, pi / 6, kExact);
  EXPECT_NEAR(PhiInBand(bed, 2.5, 6.5), pi / 6, kExact);
  EXPECT_NEAR(PhiInBox(bed, 1.0, 4.0, 2.0, 5.0, 2.5, 6.5), pi / 6, kExact);
}

TEST(PackingTest, SingleSphereCutByTheWindowEdge) {
  Bed bed = MakeBed(3, 4.0, 4.0, Boundary::kPeriodic);
  Add(bed, 2.0, 2.0, 1.0);
  EXPECT_NEAR(PhiInBand(bed, 1.0, 3.0), (kBallVolume / 2) / (16.0 * 2.0), kExact);
  EXPECT_NEAR(PhiInBox(bed, 2.0, 3.0, 2.0, 3.0, 1.0, 3.0), (kBallVolume / 8) / 2.0, kExact);
  const double cap = pi * 0.25 * 0.25 * (3 * kR - 0.25) / 3;  // cap of height r/2
  EXPECT_NEAR(PhiInBox(bed, 2.25, 4.0, 0.0, 4.0, 0.0, 2.0), cap / (1.75 * 4.0 * 2.0), kExact);
}

TEST(PackingTest, LooseLatticesStayBelowClosePacking) {
  const double bound_2d = pi / (2 * std::sqrt(3.0)), bound_3d = pi / (3 * std::sqrt(2.0));
  for (int rows = 4; rows <= 16; ++rows) {
    for (HeightRule rule : {HeightRule::kHighestTop, HeightRule::kRobustTop}) {
      const PackingMeasure m = MeasurePacking(SquareLattice(6, rows), rule);
      EXPECT_LE(m.phi, bound_2d) << rows;
      EXPECT_LE(m.phi_half, bound_2d) << rows;
      EXPECT_GT(m.phi, 0.7) << rows;
    }
  }
  for (int layers = 4; layers <= 9; ++layers) {
    const PackingMeasure m = MeasurePacking(SimpleCubicLattice(4, layers), HeightRule::kHighestTop);
    EXPECT_LE(m.phi, bound_3d) << layers;
    EXPECT_LE(m.phi_half, bound_3d) << layers;
    EXPECT_GT(m.phi, 0.45) << layers;
  }
}

// A perfect triangular stack is at the bound pi / (2 sqrt 3) only over whole
// row spacings P = sqrt(3)/2, and the window [h/4, 3h/4] never is one (its
// length is (1 + (rows - 1) P) / 2). Over the leftover part, shorter than P,
// the covered fraction of a horizontal line lies in [0, 1], so
// |phi - bound| <= P max(1 - bound, bound) / (h / 2). The exact average over a
// partial spacing can lie above the bound, and must not be clipped to it.
TEST(PackingTest, TriangularLatticeWindowIsWithinAPartialRowOfTheBound) {
  const double bound = pi / (2 * std::sqrt(3.0));
  for (int rows = 4; rows <= 16; ++rows) {
    const PackingMeasure m = MeasurePacking(TriangularLattice(6, rows), HeightRule::kHighestTop);
    const double slack = kRowSpacing * std::max(1 - bound, bound) / (m.height / 2);
    EXPECT_NEAR(m.phi, bound, slack) << rows;
    EXPECT_NEAR(m.phi_half, m.phi, kExact) << rows;  // the half width is 3 whole columns
  }
  const PackingMeasure five_rows = MeasurePacking(TriangularLattice(6, 5), HeightRule::kHighestTop);
  EXPECT_GT(five_rows.phi, bound);
  EXPECT_LT(five_rows.phi, bound + (1 - bound) * kRowSpacing / (five_rows.height / 2));
}

TEST(PackingTest, PeriodicImagesCountInTheBox) {
  Bed bed = MakeBed(2, 4.0, 0, Boundary::kPeriodic);
  Add(bed, 0.1, 0, 1.0);
  // The part of the disk left of x = 0 reappears in [3.6, 4).
  const double wrapped = DiskRectangleArea(0.1, 1.0, kR, -1.0, 0.0, 0, 2);
  EXPECT_GT(wrapped, 0.0);
  EXPECT_NEAR(PhiInBox(bed, 3.5, 4.0, 0, 0, 0, 2), wrapped / 1.0, kExact);
  EXPECT_NEAR(PhiInBox(bed, 0.0, 0.5, 0, 0, 0, 2),
              DiskRectangleArea(0.1, 1.0, kR, 0.0, 0.5, 0, 2) / 1.0, kExact);
  // A window over the whole period sees the whole disk, wherever the disk sits.
  for (double x : {0.1, 3.9, -0.2, 4.3, 2.0}) {
    bed.pos[0].x() = x;
    EXPECT_NEAR(PhiInBox(bed, 0.0, 4.0, 0, 0, 0, 2), kDiskArea / 8.0, kExact) << x;
  }
  // A disk at x = 3.9 fills the start of [0, 0.5] through its image at -0.1.
  bed.pos[0].x() = 3.9;
  EXPECT_NEAR(PhiInBox(bed, 0.0, 0.5, 0, 0, 0, 2),
              DiskRectangleArea(-0.1, 1.0, kR, 0.0, 0.5, 0, 2) / 1.0, kExact);
  // With walls there are no images.
  bed.container.boundary = Boundary::kWalls;
  EXPECT_EQ(PhiInBox(bed, 0.0, 0.5, 0, 0, 0, 2), 0.0);
}

TEST(PackingTest, PeriodicImagesCountInTheBox3d) {
  Bed bed = MakeBed(3, 4.0, 3.0, Boundary::kPeriodic);
  Add(bed, 0.1, 0.2, 1.0);  // straddles the corner of the periodic cell
  const double lo_z = 0, hi_z = 2, base = 0.5 * 0.5 * (hi_z - lo_z);
  // The part with x < 0 and y < 0 reappears in [3.6, 4) x [2.7, 3).
  const double wrapped = SphereBoxVolume(bed.pos[0], kR, Vec3(-1, -1, lo_z), Vec3(0, 0, hi_z));
  EXPECT_GT(wrapped, 0.0);
  EXPECT_NEAR(PhiInBox(bed, 3.5, 4.0, 2.5, 3.0, lo_z, hi_z), wrapped / base, kExact);
  EXPECT_NEAR(PhiInBox(bed, 0.0, 4.0, 0.0, 3.0, lo_z, hi_z), kBallVolume / (12.0 * 2.0), kExact);
}

TEST(PackingTest, EmptyBedHasNoHeight) {
  const Bed bed = MakeBed(2, 4.0, 0, Boundary::kWalls);
  const PackingMeasure m = MeasurePacking(bed, HeightRule::kRobustTop);
  EXPECT_EQ(m.height, 0.0);
  EXPECT_EQ(m.phi, 0.0);
}

}  // namespace
}  // namespace tapsim::sim
