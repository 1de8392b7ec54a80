// Packing fraction windows (MODELS.md, "Packing fraction").
//
// Every overlap is exact except SphereBoxVolume, which integrates the exact
// disk-rectangle area of the sphere's horizontal cross-sections over z. That
// integrand is smooth except at the heights z_k where the cross-section circle
// touches a box edge line (the area then changes like |z - z_k|^(3/2) on one
// side) or passes through a box corner (a higher derivative jumps); at the
// poles the cross-section radius behaves like sqrt(z - z_pole). Splitting at
// every z_k and substituting z = za + (zb - za) (3u^2 - 2u^3), which
// makes sqrt(z - za) and sqrt(zb - z) analytic in u, leaves an analytic
// integrand on each piece, so Gauss-Legendre converges geometrically.
#include "sim/analysis/packing_fraction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <vector>

namespace tapsim::sim {
namespace {

using std::numbers::pi;

// Order of the basic Gauss-Legendre rule of SphereBoxVolume.
constexpr int kGaussOrder = 20;
// Newton iterations for the Legendre roots (quadratic convergence from the
// asymptotic guess; 8 is several more than double precision needs).
constexpr int kNewtonIterations = 8;
// Quadrature error target of SphereBoxVolume, relative to the sphere's volume.
// Acceptance compares the rule on a piece with the sum of the rule over its
// halves and returns that sum, which is far more accurate than the estimate:
// errors are typically a few 1e-14 of the sphere's volume.
constexpr double kQuadratureTol = 1e-13;
// Below this (relative to the sphere's volume) a difference is roundoff, not
// quadrature error: bisecting further would only chase noise.
constexpr double kRoundoffFloor = 1e-16;
// Bisection depth limit per kink-free piece.
constexpr int kMaxBisections = 30;
// Kink heights closer than this (relative to r) are merged into one cut.
constexpr double kKinkMergeTol = 1e-15;
// Slack when counting the particles of the robust top, so that a cross
// section such as 3.3 * 10 = 32.999... still counts 33 particles.
constexpr double kCountSlack = 1e-9;

// ---- Exact 1D and 2D pieces (unit disk) ----

// Integral of 2 sqrt(1 - s^2) ds from 0 to t, t in [-1, 1].
double UnitChordPrimitive(double t) { return t * std::sqrt((1 - t) * (1 + t)) + std::asin(t); }

// Area of the upper half of the unit disk left of the line x = t, t in [-1, 1].
double HalfDiskLeftOf(double t) { return 0.5 * UnitChordPrimitive(t) + 0.25 * pi; }

// Area of the unit disk inside the quadrant {x <= a, z <= b}. A column at x has
// the chord |z| <= s(x) = sqrt(1 - x^2), clipped to z <= b; the clip is active
// exactly on |x| < c = sqrt(1 - b^2), the half-width of the chord at height b.
double UnitQuadrantArea(double a, double b) {
  a = std::clamp(a, -1.0, 1.0);
  b = std::clamp(b, -1.0, 1.0);
  const double c = std::sqrt((1 - b) * (1 + b));
  if (b >= 0) {
    // Lower half in full, plus the upper half clipped at z = b.
    const double upper = HalfDiskLeftOf(std::min(a, -c)) + b * (std::clamp(a, -c, c) + c) +
                         std::max(0.0, HalfDiskLeftOf(a) - HalfDiskLeftOf(c));
    return HalfDiskLeftOf(a) + upper;
  }
  // Only the columns |x| < c reach below z = b, each with length s(x) + b.
  if (a <= -c) return 0.0;
  const double right = std::min(a, c);
  return HalfDiskLeftOf(right) - HalfDiskLeftOf(-c) + b * (right + c);
}

// ---- Quadrature for SphereBoxVolume ----

// Nodes and weights of the kGaussOrder-point Gauss-Legendre rule on [0, 1].
struct GaussRule {
  std::array<double, kGaussOrder> node;
  std::array<double, kGaussOrder> weight;
};

GaussRule MakeGaussRule() {
  constexpr int n = kGaussOrder;
  GaussRule rule;
  for (int i = 0; i < n; ++i) {
    double t = std::cos(pi * (i + 0.75) / (n + 0.5));
    double derivative = 1;
    for (int iter = 0; iter < kNewtonIterations; ++iter) {
      double p_prev = 1, p = t;  // P_0, P_1, ... by the three-term recurrence
      for (int k = 2; k <= n; ++k) {
        const double p_next = ((2 * k - 1) * t * p - (k - 1) * p_prev) / k;
        p_prev = p;
        p = p_next;
      }
      derivative = n * (t * p - p_prev) / (t * t - 1);
      t -= p / derivative;
    }
    rule.node[i] = 0.5 * (1 - t);
    rule.weight[i] = 1.0 / ((1 - t * t) * derivative * derivative);
  }
  return rule;
}

const GaussRule& Rule() {
  static const GaussRule rule = MakeGaussRule();
  return rule;
}

using Integrand = std::function<double(double)>;

double GaussOn(const Integrand& f, double a, double b) {
  const GaussRule& rule = Rule();
  double sum = 0;
  for (int i = 0; i < kGaussOrder; ++i) {
    sum += rule.weight[i] * f(a + (b - a) * rule.node[i]);
  }
  return sum * (b - a);
}

// Adaptive bisection: `whole` is the rule on [a, b]; accept the two halves
// when they agree with it to `tol` (halved per level, never below `noise`).
double AdaptiveGauss(const Integrand& f, double a, double b, double whole, double tol, double noise,
                     int depth) {
  const double mid = 0.5 * (a + b);
  const double left = GaussOn(f, a, mid);
  const double right = GaussOn(f, mid, b);
  if (std::abs(left + right - whole) <= std::max(tol, noise) || depth >= kMaxBisections) {
    return left + right;
  }
  return AdaptiveGauss(f, a, mid, left, tol / 2, noise, depth + 1) +
         AdaptiveGauss(f, mid, b, right, tol / 2, noise, depth + 1);
}

// Integral of `area` over [za, zb] through z = za + L (3u^2 - 2u^3), u in [0, 1].
double IntegratePiece(const Integrand& area, double za, double zb, double tol, double noise) {
  const double length = zb - za;
  const Integrand f = [&](double u) {
    return area(za + length * u * u * (3 - 2 * u)) * length * 6 * u * (1 - u);
  };
  return AdaptiveGauss(f, 0, 1, GaussOn(f, 0, 1), tol, noise, 0);
}

// ---- Geometry of the sphere against the box ----

// Radius of the horizontal cross-section of a sphere of radius r at height
// offset dz from its centre (0 beyond the poles).
double CrossSectionRadius(double r, double dz) {
  return std::sqrt(std::max(0.0, (r - dz) * (r + dz)));
}

// True when the disk (cx, cy, rho) and the rectangle [x0, x1] x [y0, y1] share
// no area.
bool DiskMissesRectangle(double cx, double cy, double rho, double x0, double x1, double y0,
                         double y1) {
  const double dx = std::max({x0 - cx, 0.0, cx - x1});
  const double dy = std::max({y0 - cy, 0.0, cy - y1});
  return dx * dx + dy * dy >= rho * rho;
}

// True when the rectangle contains the disk.
bool RectangleContainsDisk(double cx, double cy, double rho, double x0, double x1, double y0,
                           double y1) {
  return x0 <= cx - rho && cx + rho <= x1 && y0 <= cy - rho && cy + rho <= y1;
}

// The cuts of [za, zb]: its ends and every height inside where the
// cross-section circle is tangent to a box edge line or passes through a box
// corner. Sorted, with near-duplicates merged.
std::vector<double> KinkHeights(const Vec3& c, double r, const Vec3& lo, const Vec3& hi, double za,
                                double zb) {
  const double dx[2] = {lo.x() - c.x(), hi.x() - c.x()};
  const double dy[2] = {lo.y() - c.y(), hi.y() - c.y()};
  std::vector<double> distances = {std::abs(dx[0]), std::abs(dx[1]), std::abs(dy[0]),
                                   std::abs(dy[1])};
  for (double ex : dx) {
    for (double ey : dy) distances.push_back(std::hypot(ex, ey));
  }
  std::vector<double> cuts = {za, zb};
  for (double d : distances) {
    if (d >= r) continue;
    const double half = CrossSectionRadius(r, d);
    for (double z : {c.z() - half, c.z() + half}) {
      if (za < z && z < zb) cuts.push_back(z);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  const double merge = kKinkMergeTol * r;
  cuts.erase(
      std::unique(cuts.begin(), cuts.end(), [merge](double a, double b) { return b - a <= merge; }),
      cuts.end());
  if (cuts.back() < zb) cuts.back() = zb;  // the merge may have dropped zb itself
  return cuts;
}

// ---- Bed helpers ----

double ParticleTop(const Bed& bed, int i) { return bed.pos[i].z() + bed.radius[i]; }

// n of the robust top: floor(W) in 2D, floor(W * D) in 3D, at least 1, at
// most the number of particles.
int RobustTopCount(const Bed& bed) {
  const Container& box = bed.container;
  const double area = box.dim == 2 ? box.width : box.width * box.depth;
  const double n = std::max(1.0, std::floor(area + kCountSlack));
  return static_cast<int>(std::min(n, static_cast<double>(bed.size())));
}

double RobustTop(const Bed& bed) {
  std::vector<double> tops(bed.size());
  for (int i = 0; i < bed.size(); ++i) tops[i] = ParticleTop(bed, i);
  const int n = RobustTopCount(bed);
  std::nth_element(tops.begin(), tops.begin() + (n - 1), tops.end(), std::greater<>());
  return std::accumulate(tops.begin(), tops.begin() + n, 0.0) / n;
}

// Offsets of the periodic images that can reach a window lying within one
// period of [0, period): none on a non-periodic axis.
std::vector<double> ImageShifts(bool periodic, double period) {
  if (!periodic) return {0.0};
  return {-period, 0.0, period};
}

// Area (2D) or volume (3D) of particle i and its periodic images inside the
// window [lo, hi] (y ignored in 2D).
double ParticleInBox(const Bed& bed, int i, const Vec3& lo, const Vec3& hi) {
  const Container& box = bed.container;
  const Vec3& p = bed.pos[i];
  const double r = bed.radius[i];
  const double x = box.periodic_x() ? Container::Wrap(p.x(), box.width) : p.x();
  const double y = box.periodic_y() ? Container::Wrap(p.y(), box.depth) : p.y();
  double sum = 0;
  for (double sx : ImageShifts(box.periodic_x(), box.width)) {
    if (box.dim == 2) {
      sum += DiskRectangleArea(x + sx, p.z(), r, lo.x(), hi.x(), lo.z(), hi.z());
      continue;
    }
    for (double sy : ImageShifts(box.periodic_y(), box.depth)) {
      sum += SphereBoxVolume(Vec3(x + sx, y + sy, p.z()), r, lo, hi);
    }
  }
  return sum;
}

}  // namespace

double BedHeight(const Bed& bed, HeightRule rule) {
  if (bed.size() == 0) return 0.0;
  if (rule == HeightRule::kRobustTop) return RobustTop(bed);
  double top = ParticleTop(bed, 0);
  for (int i = 1; i < bed.size(); ++i) top = std::max(top, ParticleTop(bed, i));
  return top;
}

double PhiInBand(const Bed& bed, double z0, double z1) {
  // The band spans the whole (periodic) cross-section, so each particle counts
  // in full whatever its images: no wrapping is needed.
  double covered = 0;
  for (int i = 0; i < bed.size(); ++i) {
    const double z = bed.pos[i].z(), r = bed.radius[i];
    covered += bed.dim() == 2 ? DiskBandArea(z, r, z0, z1) : SphereSlabVolume(z, r, z0, z1);
  }
  return covered / (bed.container.cross_section() * (z1 - z0));
}

double PhiInBox(const Bed& bed, double x0, double x1, double y0, double y1, double z0, double z1) {
  const Vec3 lo(x0, y0, z0), hi(x1, y1, z1);
  double covered = 0;
  for (int i = 0; i < bed.size(); ++i) covered += ParticleInBox(bed, i, lo, hi);
  const double base = bed.dim() == 2 ? (x1 - x0) : (x1 - x0) * (y1 - y0);
  return covered / (base * (z1 - z0));
}

PackingMeasure MeasurePacking(const Bed& bed, HeightRule rule) {
  PackingMeasure m;
  m.height = BedHeight(bed, rule);
  if (!(m.height > 0)) return m;  // no window to measure
  const Container& box = bed.container;
  const double z0 = m.height / 4, z1 = 3 * m.height / 4;
  m.phi = PhiInBand(bed, z0, z1);
  m.phi_half =
      PhiInBox(bed, box.width / 4, 3 * box.width / 4, box.depth / 4, 3 * box.depth / 4, z0, z1);
  return m;
}

double DiskRectangleArea(double cx, double cz, double r, double x0, double x1, double z0,
                         double z1) {
  if (!(r > 0) || x1 <= x0 || z1 <= z0) return 0.0;
  if (DiskMissesRectangle(cx, cz, r, x0, x1, z0, z1)) return 0.0;
  if (RectangleContainsDisk(cx, cz, r, x0, x1, z0, z1)) return pi * r * r;
  // Inclusion-exclusion over the quadrants {x <= a, z <= b} at the 4 corners.
  const double u0 = (x0 - cx) / r, u1 = (x1 - cx) / r;
  const double w0 = (z0 - cz) / r, w1 = (z1 - cz) / r;
  const double unit = UnitQuadrantArea(u1, w1) - UnitQuadrantArea(u0, w1) -
                      UnitQuadrantArea(u1, w0) + UnitQuadrantArea(u0, w0);
  return r * r * std::clamp(unit, 0.0, pi);  // roundoff must not leave [0, pi r^2]
}

double DiskBandArea(double cz, double r, double z0, double z1) {
  if (!(r > 0) || z1 <= z0) return 0.0;
  const double a = std::clamp((z0 - cz) / r, -1.0, 1.0);
  const double b = std::clamp((z1 - cz) / r, -1.0, 1.0);
  return r * r * (UnitChordPrimitive(b) - UnitChordPrimitive(a));
}

double SphereSlabVolume(double cz, double r, double z0, double z1) {
  if (!(r > 0) || z1 <= z0) return 0.0;
  const double a = std::clamp((z0 - cz) / r, -1.0, 1.0);
  const double b = std::clamp((z1 - cz) / r, -1.0, 1.0);
  // Integral of pi (1 - t^2) dt: the unit sphere's cross-sections.
  return pi * r * r * r * ((b - b * b * b / 3) - (a - a * a * a / 3));
}

double SphereBoxVolume(const Vec3& c, double r, const Vec3& lo, const Vec3& hi) {
  const double za = std::max(lo.z(), c.z() - r), zb = std::min(hi.z(), c.z() + r);
  if (!(r > 0) || zb <= za || hi.x() <= lo.x() || hi.y() <= lo.y()) return 0.0;
  if (DiskMissesRectangle(c.x(), c.y(), r, lo.x(), hi.x(), lo.y(), hi.y())) return 0.0;
  // The widest cross-section in [za, zb] is the one nearest the equator.
  const double widest = CrossSectionRadius(r, std::clamp(c.z(), za, zb) - c.z());
  if (RectangleContainsDisk(c.x(), c.y(), widest, lo.x(), hi.x(), lo.y(), hi.y())) {
    return SphereSlabVolume(c.z(), r, za, zb);
  }
  const Integrand area = [&](double z) {
    return DiskRectangleArea(c.x(), c.y(), CrossSectionRadius(r, z - c.z()), lo.x(), hi.x(), lo.y(),
                             hi.y());
  };
  const double volume = 4.0 / 3.0 * pi * r * r * r;
  const std::vector<double> cuts = KinkHeights(c, r, lo, hi, za, zb);
  double sum = 0;
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    sum += IntegratePiece(area, cuts[k], cuts[k + 1], kQuadratureTol * volume,
                          kRoundoffFloor * volume);
  }
  return sum;
}

}  // namespace tapsim::sim
