#include "sim/models/drop_and_roll/sphere_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "Eigen/Dense"

namespace tapsim::sim::drop_and_roll {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNever = std::numeric_limits<double>::infinity();
const Vec3 kUp(0, 0, 1);

// The path of a rolling centre: m + rho (cos t e1 + sin t e2) for t in
// [0, max_angle], e1 and e2 orthonormal, t = 0 the current centre.
struct Path {
  Vec3 m, e1, e2;
  double rho, max_angle;

  Vec3 At(double t) const { return m + rho * (std::cos(t) * e1 + std::sin(t) * e2); }

  // The first t in [0, max_angle] where the path enters {u : u . v > k}
  // (u = cos t e1 + sin t e2), or kNever. `touching`: the centre is on the
  // region's boundary now (within the caller's tolerance); it enters at once
  // if its motion goes inward, otherwise it can only come back after going
  // round the outside of the region.
  double Enter(const Vec3& v, double k, bool touching) const {
    const double a = e1.dot(v), b = e2.dot(v);
    if (touching && b > kTangentTolerance * v.norm()) return 0;
    const double rr = std::hypot(a, b);
    if (!(rr > 0) || k >= rr || k <= -rr) return kNever;
    const double phi = std::atan2(b, a), beta = std::acos(k / rr);
    double t;
    if (touching) {
      t = std::remainder(phi + beta, 2 * kPi) + 2 * kPi - 2 * beta;  // past the exit, round
    } else {
      t = phi - beta;
      t -= 2 * kPi * std::floor(t / (2 * kPi));
    }
    return t <= max_angle ? std::max(t, 0.0) : kNever;
  }
};

// The earliest event of a roll along `path`: the floor, then spheres (the
// first listed on a tie). Spheres with id `self` or in `skip` are ignored.
struct Earliest {
  double t = kNever;
  Hit hit;
};

Earliest FirstContact(const Path& path, const Ball& mover, std::span<const Ball> obstacles,
                      std::initializer_list<int32_t> skip, const Container& box) {
  Earliest e;
  const Vec3& c = mover.c;
  e.t = path.Enter(-kUp, (path.m.z() - mover.r) / path.rho, c.z() - mover.r <= kTouchTolerance);
  if (e.t < kNever) e.hit = {HitKind::kFloor, -1};
  for (const Ball& q : obstacles) {
    if (q.id == mover.id || std::find(skip.begin(), skip.end(), q.id) != skip.end()) continue;
    const Vec3 p = NearestImage(q.c, c, box);
    const double reach = mover.r + q.r;
    const Vec3 w = p - path.m;
    // Only spheres within reach of some point of the path can be met.
    if ((p - c).squaredNorm() > std::pow(reach + path.rho * path.max_angle + 1e-12, 2)) continue;
    const double k = (path.rho * path.rho + w.squaredNorm() - reach * reach) / (2 * path.rho);
    const double t = path.Enter(w, k, (p - c).norm() - reach <= kTouchTolerance);
    if (t < e.t) e = {t, {HitKind::kSphere, q.id}};
  }
  return e;
}

// n_1z - c12 n_2z for normals n_1, n_2: the load of support 1 times
// (1 - c12^2) when the weight is shared by both.
double Load(const Vec3& n1, const Vec3& n2) { return n1.z() - n1.dot(n2) * n2.z(); }

}  // namespace

namespace {
// The minimum image of a separation, by one compare when it is already the
// minimum image or one period off (the cell list hands out neighbours at the
// image nearest the mover's cell, so that is every call of a deposition).
double MinImageNear(double d, double period) {
  const double half = 0.5 * period;
  if (d >= -half && d <= half) return d;
  const double e = d > 0 ? d - period : d + period;
  return e >= -half && e <= half ? e : Container::MinImage(d, period);
}
}  // namespace

Vec3 NearestImage(const Vec3& p, const Vec3& ref, const Container& box) {
  Vec3 q = p;
  if (box.periodic_x()) q.x() = ref.x() + MinImageNear(p.x() - ref.x(), box.width);
  if (box.periodic_y()) q.y() = ref.y() + MinImageNear(p.y() - ref.y(), box.depth);
  return q;
}

double Gap(const Vec3& c, double r, const Ball& q, const Container& box) {
  return (NearestImage(q.c, c, box) - c).norm() - (r + q.r);
}

MoveResult Fall(const Ball& mover, double delta, std::span<const Ball> obstacles,
                const Container& box) {
  const Vec3& c = mover.c;
  MoveResult res;
  double best = kNever;
  double floor_t = c.z() - mover.r;
  if (floor_t <= kTouchTolerance) floor_t = 0;
  if (floor_t <= delta) {
    best = floor_t;
    res.hit = {HitKind::kFloor, -1};
  }
  for (const Ball& q : obstacles) {
    if (q.id == mover.id) continue;
    const Vec3 p = NearestImage(q.c, c, box);
    const double reach = mover.r + q.r;
    const double dx = p.x() - c.x(), dy = p.y() - c.y(), dz = c.z() - p.z();
    const double h2 = dx * dx + dy * dy;
    if (h2 >= reach * reach || dz <= kTangentTolerance * reach) continue;
    double t = dz - std::sqrt(reach * reach - h2);
    if (std::sqrt(h2 + dz * dz) - reach <= kTouchTolerance) t = 0;  // touching, and below
    if (t < 0) continue;  // an overlap: never deepened, not repaired
    if (t <= delta && t < best) {
      best = t;
      res.hit = {HitKind::kSphere, q.id};
    }
  }
  if (res.hit.kind == HitKind::kNone) best = delta;
  res.travel = best;
  res.center = c;
  if (res.hit.kind == HitKind::kFloor) {
    res.center.z() = mover.r;
  } else if (best > 0) {
    res.center.z() = c.z() - best;
  }
  return res;
}

MoveResult RollOnOne(const Ball& mover, const Ball& s, double azimuth, double delta,
                     std::span<const Ball> obstacles, const Container& box) {
  const Vec3 ps = NearestImage(s.c, mover.c, box);
  const Vec3 u0 = mover.c - ps;
  MoveResult res;
  res.center = mover.c;
  if (u0.z() <= 0) {
    res.lost_support = true;
    return res;
  }
  const double big_r = mover.r + s.r;
  const double hn = std::hypot(u0.x(), u0.y());
  const Vec3 a = hn > kTouchTolerance ? Vec3(u0.x() / hn, u0.y() / hn, 0)
                                      : Vec3(std::cos(azimuth), std::sin(azimuth), 0);
  const double alpha0 = std::atan2(hn, u0.z());  // from the vertical, in [0, pi/2)
  const double level = 0.5 * kPi - alpha0;
  Path path{ps, std::sin(alpha0) * a + std::cos(alpha0) * kUp,
            std::cos(alpha0) * a - std::sin(alpha0) * kUp, big_r,
            std::min(delta / big_r, level)};
  const Earliest e = FirstContact(path, mover, obstacles, {s.id}, box);
  double t = path.max_angle;
  if (e.t <= t) {
    t = e.t;
    res.hit = e.hit;
  } else if (level <= delta / big_r) {
    res.lost_support = true;
  }
  if (t > 0) res.center = res.lost_support ? Vec3(ps + big_r * a) : path.At(t);
  if (res.hit.kind == HitKind::kFloor) res.center.z() = mover.r;
  res.travel = t * big_r;
  return res;
}

GrooveMotion ChooseGrooveMotion(const Ball& mover, const Ball& s1, const Ball& s2,
                                const Container& box) {
  const Vec3 n1 = (mover.c - NearestImage(s1.c, mover.c, box)).normalized();
  const Vec3 n2 = (mover.c - NearestImage(s2.c, mover.c, box)).normalized();
  const double l1 = Load(n1, n2), l2 = Load(n2, n1);
  if (l1 >= -kLoadTolerance && l2 >= -kLoadTolerance) return GrooveMotion::kGroove;
  return l1 < l2 ? GrooveMotion::kReleaseFirst : GrooveMotion::kReleaseSecond;
}

MoveResult RollInGroove(const Ball& mover, const Ball& s1, const Ball& s2, bool flip,
                        double delta, std::span<const Ball> obstacles, const Container& box) {
  const Vec3& c = mover.c;
  const Vec3 p1 = NearestImage(s1.c, c, box), p2 = NearestImage(s2.c, c, box);
  const double r1 = mover.r + s1.r, r2 = mover.r + s2.r;
  const Vec3 axis = p2 - p1;
  const double len = axis.norm();
  const Vec3 n = axis / len;
  const double x0 = (r1 * r1 - r2 * r2 + len * len) / (2 * len);
  const double rho = std::sqrt(std::max(0.0, r1 * r1 - x0 * x0));
  MoveResult res;
  res.center = c;
  const Vec3 d = c - p1;
  const Vec3 perp = d - d.dot(n) * n;
  const Vec3 n1 = (c - p1) / r1, n2 = (c - p2) / r2;
  const double l1 = Load(n1, n2), l2 = Load(n2, n1);
  if (!(rho > 0) || perp.norm() == 0) {
    res.released = l1 < l2 ? 0 : 1;
    return res;
  }
  const Vec3 e1 = perp.normalized();
  Vec3 e2 = n.cross(e1);
  if (e2.z() > 0) e2 = -e2;
  if (std::abs(e2.z()) <= kTangentTolerance) {
    if (e1.z() < 0) {  // the lowest point: nothing holds it here
      res.released = l1 < l2 ? 0 : 1;
      return res;
    }
    if (flip) e2 = -e2;  // the top: either way is down
  }
  // The lowest point of the circle, where z(t) ~ cos t e1z + sin t e2z is least.
  const double bottom = std::atan2(-e2.z(), -e1.z());
  Path path{p1 + x0 * n, e1, e2, rho, std::min(delta / rho, std::max(0.0, bottom))};
  Earliest e = FirstContact(path, mover, obstacles, {s1.id, s2.id}, box);
  // Where a support's load reaches zero: linear in u_z along the circle.
  const double c12 = (x0 * (x0 - len) + rho * rho) / (r1 * r2);
  const double nz = n.z();
  const double t1 = path.Enter(-rho * (1 / r1 - c12 / r2) * kUp,
                               nz * (x0 / r1 - c12 * (x0 - len) / r2), l1 <= kLoadTolerance);
  const double t2 = path.Enter(-rho * (1 / r2 - c12 / r1) * kUp,
                               nz * ((x0 - len) / r2 - c12 * x0 / r1), l2 <= kLoadTolerance);
  double t = path.max_angle;
  if (e.t <= t && e.t <= t1 && e.t <= t2) {
    t = e.t;
    res.hit = e.hit;
  } else if (t1 <= t && t1 <= t2) {
    t = t1;
    res.released = 0;
  } else if (t2 <= t) {
    t = t2;
    res.released = 1;
  }
  if (t > 0) res.center = path.At(t);
  if (res.hit.kind == HitKind::kFloor) res.center.z() = mover.r;
  res.travel = t * rho;
  if (res.hit.kind == HitKind::kNone && res.released < 0 && t >= bottom) {
    const Vec3 m1 = (res.center - p1) / r1, m2 = (res.center - p2) / r2;
    res.released = Load(m1, m2) < Load(m2, m1) ? 0 : 1;
  }
  return res;
}

Vec3 ContactOffset(const Vec3& c, double r, const Ball& q, const Container& box) {
  return (NearestImage(q.c, c, box) - c) * (r / (r + q.r));
}

bool IsStableOnThree(const Vec3& c, double r, const std::array<Ball, 3>& s, const Container& box) {
  return TriangleBelowCentre(ContactOffset(c, r, s[0], box), ContactOffset(c, r, s[1], box),
                             ContactOffset(c, r, s[2], box), kStabilitySlack);
}

int SupportToDrop(const Vec3& c, double r, const std::array<Ball, 3>& s, int candidates,
                  const Container& box) {
  Eigen::Matrix3d normals;
  for (int k = 0; k < 3; ++k) normals.col(k) = -ContactOffset(c, r, s[k], box).normalized();
  int best = 0;
  if (std::abs(normals.determinant()) < 1e-12) {
    for (int k = 1; k < candidates; ++k) {
      if (-normals(2, k) > -normals(2, best)) best = k;
    }
    return best;
  }
  const Vec3 load = normals.partialPivLu().solve(kUp);
  for (int k = 1; k < candidates; ++k) {
    if (load[k] < load[best]) best = k;
  }
  return best;
}

}  // namespace tapsim::sim::drop_and_roll
