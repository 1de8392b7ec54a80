#include "sim/models/pseudodynamics/contact_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tapsim::sim::pseudodynamics {
namespace {

constexpr double kPi = std::numbers::pi;

bool Skipped(int32_t id, int32_t self) { return self >= 0 && id == self; }

// The path of a rolling centre: the circle of radius R around the support's
// centre p_s, from u0 = c - p_s, turned in direction sigma (+1 counter-
// clockwise) by at most phi_max <= pi.
//
// Every body the centre can meet is a region {u : u.e > a} of that circle,
// for a unit vector e from p_s and a signed distance a: for a disk q of
// contact distance R_q at distance D from p_s along e, |u - D e| < R_q on the
// circle |u| = R reads u.e > a = (R^2 - R_q^2 + D^2) / (2 D) (the radical line
// of the two circles); for the floor and the walls the region beyond the line
// the centre may not cross. The path meets such a region where the chord at
// distance a crosses it: u = a e -+ h perp(e), h = sqrt(R^2 - a^2), perp(e) =
// e turned by +90 degrees; moving in direction sigma it enters at
// a e - sigma h perp(e).
struct ArcPath {
  double ux, uz, u_norm;  // u0 and |u0|
  double big_r;           // R = r + r_s
  double sigma;           // +1 counter-clockwise, -1 clockwise
  double cos_max;         // cos(phi_max)

  struct Entry {
    double phi;     // angle turned when the centre enters the region
    double xr, zr;  // the entry point, relative to p_s
    bool at_start;  // phi == 0 because the mover already touches the body
  };

  // The entry into {u : u.e > a} within [0, phi_max], if any. `touching`: the
  // mover is in contact with the body now (or overlaps it); `approaching`: its
  // motion at the start goes into the body.
  std::optional<Entry> Enter(double ex, double ez, double a, bool touching,
                             bool approaching) const {
    if (a >= big_r) return std::nullopt;  // the path never enters
    if (touching) {
      if (approaching) return Entry{0, ux, uz, true};
      // It leaves the body; it could come back only after going round the
      // outside arc, of angle 2 pi - 2 acos(a / R): at least pi unless a < 0.
      if (a >= 0) return std::nullopt;
    }
    if (a <= -big_r) return std::nullopt;  // the body covers the support: not a hard-disk state
    const double h = std::sqrt((big_r - a) * (big_r + a));
    const double xr = a * ex + sigma * h * ez;
    const double zr = a * ez - sigma * h * ex;
    // Within [0, phi_max] (phi_max <= pi): on the forward half-turn, and no
    // farther round than phi_max.
    const double cross = sigma * (ux * zr - uz * xr);
    const double dot = ux * xr + uz * zr;
    if (cross < 0 || dot < cos_max * u_norm * big_r) return std::nullopt;
    return Entry{std::atan2(std::max(0.0, cross), dot), xr, zr, false};
  }
};

}  // namespace

double ContactGap(const Vec3& c, double r, const Obstacle& q, const Container& container) {
  const double dx = c.x() - NearestImageX(q.x, c.x(), container);
  const double dz = c.z() - q.z;
  return std::sqrt(dx * dx + dz * dz) - (r + q.r);
}

// ---- Falls ------------------------------------------------------------------

// MODELS.md, Model B, "No support": the centre moves on the vertical line
// c - t e_z. Obstacle q at horizontal offset dx and height dz below the mover
// is met at the smaller root of (dz - t)^2 + dx^2 = (r + r_q)^2,
// t = dz - sqrt((R - |dx|)(R + |dx|)) (the factored form keeps the grazing
// case |dx| ~ R accurate); the floor at t = c.z - r.
FallResult FallContact(const Mover& mover, double delta, std::span<const Obstacle> obstacles,
                       const Container& container) {
  const Vec3& c = mover.center;
  const double r = mover.radius;
  FallResult out;
  out.center = c;

  double limit = delta;  // no hit beyond this travel counts
  int best = -1;         // index of the nearest disk so far
  double best_t = 0, best_h = 0;
  for (int k = 0; k < static_cast<int>(obstacles.size()); ++k) {
    const Obstacle& q = obstacles[k];
    if (Skipped(q.id, mover.id)) continue;
    const double big_r = r + q.r;
    const double dz = c.z() - q.z;
    // Only a disk whose centre is below the mover's can be met (a level one
    // only grazes it: see kTangentTolerance); t >= dz - R.
    if (dz <= kTangentTolerance * big_r || dz - big_r > limit) continue;
    const double dx = c.x() - NearestImageX(q.x, c.x(), container);
    const double adx = std::abs(dx);
    if (adx >= big_r) continue;  // the vertical path passes beside q
    const double touch = big_r + kTouchTolerance;
    if (dx * dx + dz * dz <= touch * touch) {  // already in contact, and falling into it
      best = k, best_t = 0, limit = 0;
      break;
    }
    const double h = std::sqrt((big_r - adx) * (big_r + adx));
    const double t = std::max(0.0, dz - h);
    if (t <= limit && (best < 0 || t < best_t)) best = k, best_t = t, best_h = h, limit = t;
  }

  // The floor, which wins a tie.
  const double t_floor = c.z() - r;
  if (t_floor <= kTouchTolerance) {
    out.contact = {ContactKind::kFloor, -1};
    return out;  // touching: no travel
  }
  if (t_floor <= limit) {
    out.travel = t_floor;
    out.center.z() = r;
    out.contact = {ContactKind::kFloor, -1};
    return out;
  }
  if (best < 0) {
    out.travel = delta;
    out.center.z() = c.z() - delta;
    return out;
  }

  const Obstacle& q = obstacles[best];
  out.contact = {ContactKind::kDisk, q.id};
  if (best_t == 0) return out;  // touching: no travel
  // Rest at the contact height itself rather than at c.z - t (one rounding
  // instead of two), within the allowed travel, then move up by a few ulps if
  // rounding left the gap negative.
  double z = std::clamp(q.z + best_h, c.z() - delta, c.z());
  out.center.z() = z;
  double step = std::nextafter(z, HUGE_VAL) - z;
  for (int i = 0; i < 64 && z < c.z() && ContactGap(out.center, r, q, container) < 0; ++i) {
    z = std::min(c.z(), z + step);
    out.center.z() = z;
    step *= 2;
  }
  out.travel = c.z() - z;
  return out;
}

// ---- Rolls ------------------------------------------------------------------

std::optional<RollDirection> DescendingDirection(const Vec3& center, const Obstacle& support,
                                                 const Container& container) {
  // d(z)/d(phi) = sigma (x_c - x_s): the centre goes down clockwise on the
  // right of the support, counter-clockwise on its left.
  const double dx = center.x() - NearestImageX(support.x, center.x(), container);
  if (std::abs(dx) <= kTouchTolerance) return std::nullopt;
  return dx > 0 ? RollDirection::kClockwise : RollDirection::kCounterClockwise;
}

// MODELS.md, Model B, "One support": the centre turns around the support's
// centre on the circle of radius R = r + r_s, by at most delta / R. Each body
// it may meet is a region of that circle (ArcPath); the first entry along the
// direction of rotation is the contact. If the support's centre is above the
// floor line z = r, the centre comes level with it before it can reach the
// floor: that is the loss of support, at angle theta0 (clockwise) or
// pi - theta0 (counter-clockwise) from the start angle theta0. Otherwise the
// floor comes first and no loss is possible.
RollResult RollContact(const Mover& mover, const Obstacle& support, RollDirection direction,
                       double delta, std::span<const Obstacle> obstacles,
                       const Container& container) {
  const Vec3& c = mover.center;
  const double r = mover.radius;
  const double sx = NearestImageX(support.x, c.x(), container), sz = support.z;
  RollResult out;
  out.center = c;

  ArcPath path;
  path.ux = c.x() - sx;
  path.uz = c.z() - sz;
  path.u_norm = std::sqrt(path.ux * path.ux + path.uz * path.uz);
  path.big_r = r + support.r;
  path.sigma = direction == RollDirection::kCounterClockwise ? 1.0 : -1.0;
  if (path.uz < 0) {  // already below the support's centre
    out.lost_support = true;
    return out;
  }
  const double phi_max = std::min(kPi, delta / path.big_r);
  const double cos_max = std::cos(phi_max), sin_max = std::sin(phi_max);
  path.cos_max = cos_max;
  const double reach = phi_max * path.big_r;  // the arc bounds the distance moved
  // The velocity at the start, d c / d phi = sigma perp(u0).
  const double vx = -path.sigma * path.uz, vz = path.sigma * path.ux;
  const double approach = kTangentTolerance * path.u_norm;  // times |direction to the body|

  bool hit = false;
  ArcPath::Entry best{phi_max, 0, 0, false};
  // Ties go to the body offered first.
  auto offer = [&](const std::optional<ArcPath::Entry>& e, Contact contact) {
    if (!e || (hit && e->phi >= best.phi)) return;
    hit = true;
    best = *e;
    out.contact = contact;
  };

  // Disks.
  for (const Obstacle& q : obstacles) {
    if (Skipped(q.id, mover.id) || Skipped(q.id, support.id)) continue;
    const double qx = NearestImageX(q.x, c.x(), container);
    const double dqx = qx - c.x(), dqz = q.z - c.z();
    const double big_rq = r + q.r;
    const double far = big_rq + reach + kTouchTolerance;
    const double dist2 = dqx * dqx + dqz * dqz;
    if (dist2 >= far * far) continue;  // out of reach of this arc
    double ex = qx - sx, ez = q.z - sz;
    const double d = std::sqrt(ex * ex + ez * ez);
    if (d <= kTouchTolerance) continue;  // the support itself, under another id
    ex /= d, ez /= d;
    const double dist = std::sqrt(dist2);
    const bool touching = dist - big_rq <= kTouchTolerance;
    const bool approaching = vx * dqx + vz * dqz > approach * dist;
    const double a = ((path.big_r - big_rq) * (path.big_r + big_rq) + d * d) / (2 * d);
    offer(path.Enter(ex, ez, a, touching, approaching), {ContactKind::kDisk, q.id});
  }

  // The floor (only if it can come before the loss of support), then the loss.
  const bool floor_first = sz <= r;
  const double gap_floor = c.z() - r;
  if (floor_first && gap_floor < reach + kTouchTolerance) {
    offer(path.Enter(0, -1, sz - r, gap_floor <= kTouchTolerance, -vz > approach),
          {ContactKind::kFloor, -1});
  }
  // Walls.
  const double w = container.width;
  if (container.has_side_walls()) {
    const double gap_l = c.x() - r, gap_r = w - r - c.x();
    if (gap_l < reach + kTouchTolerance) {
      offer(path.Enter(-1, 0, sx - r, gap_l <= kTouchTolerance, -vx > approach),
            {ContactKind::kLeftWall, -1});
    }
    if (gap_r < reach + kTouchTolerance) {
      offer(path.Enter(1, 0, w - r - sx, gap_r <= kTouchTolerance, vx > approach),
            {ContactKind::kRightWall, -1});
    }
  }

  if (!floor_first) {
    // Where the full arc ends: below the support's centre means the loss
    // comes first (the arc is at most pi, so it crosses level height once).
    const double end_z = path.sigma * sin_max * path.ux + cos_max * path.uz;
    if (end_z < 0) {
      const double theta0 = std::atan2(path.uz, path.ux);  // in [0, pi]
      // (Clamped: the two tests of the same crossing may differ by rounding.)
      const double phi_loss = std::min(phi_max, path.sigma < 0 ? theta0 : kPi - theta0);
      if (!hit || best.phi > phi_loss) {
        out.contact = {};
        out.lost_support = true;
        out.angle = phi_loss;
        out.center.x() = sx + (path.sigma < 0 ? path.big_r : -path.big_r);
        out.center.z() = sz;
        return out;
      }
    }
  }

  if (hit) {
    out.angle = std::min(best.phi, phi_max);
    if (best.at_start) return out;
    out.center.x() = sx + best.xr;
    out.center.z() = sz + best.zr;
    // On a line, exactly on it.
    if (out.contact.kind == ContactKind::kFloor) out.center.z() = r;
    if (out.contact.kind == ContactKind::kLeftWall) out.center.x() = r;
    if (out.contact.kind == ContactKind::kRightWall) out.center.x() = w - r;
    return out;
  }

  // No contact: turn u0 by sigma phi_max, back onto the circle of radius R
  // (so the contact with the support stays exact move after move).
  out.angle = phi_max;
  if (phi_max <= 0) return out;
  const double s = path.sigma * sin_max, k = path.big_r / path.u_norm;
  out.center.x() = sx + k * (cos_max * path.ux - s * path.uz);
  out.center.z() = sz + k * (s * path.ux + cos_max * path.uz);
  return out;
}

// ---- Stability --------------------------------------------------------------

Vec3 ContactPoint(const Vec3& c, double r, const Support& s, const Container& container) {
  Vec3 p = c;
  switch (s.kind) {
    case ContactKind::kDisk: {
      const double k = r / (r + s.disk.r);
      p.x() += k * (NearestImageX(s.disk.x, c.x(), container) - c.x());
      p.z() += k * (s.disk.z - c.z());
      break;
    }
    case ContactKind::kFloor:
      p.z() -= r;
      break;
    case ContactKind::kLeftWall:
      p.x() -= r;
      break;
    case ContactKind::kRightWall:
      p.x() += r;
      break;
    case ContactKind::kNone:
      break;
  }
  return p;
}

// MODELS.md, "Supports and arches", 1, as sim/analysis/supports.cc's
// SegmentBelowCentre: in coordinates relative to c, the vertical x = 0 meets
// the segment (within the slack sideways) at height z, interpolated along
// it; the pair is stable when z < -slack.
bool IsStableOnContactPoints(const Vec3& c, const Vec3& p, const Vec3& q) {
  // The analysis's rule, so that what a deposition records passes its checks.
  return SegmentBelowCentre(p - c, q - c, kStabilitySlack);
}

bool IsStableOn(const Vec3& c, double r, const Support& a, const Support& b,
                const Container& container) {
  if (a.kind == ContactKind::kFloor || b.kind == ContactKind::kFloor) return true;
  if (a.kind == ContactKind::kNone || b.kind == ContactKind::kNone) return false;
  return IsStableOnContactPoints(c, ContactPoint(c, r, a, container),
                                 ContactPoint(c, r, b, container));
}

}  // namespace tapsim::sim::pseudodynamics
