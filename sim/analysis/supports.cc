#include "sim/analysis/supports.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim/spatial/cell_list.h"

namespace tapsim::sim {
namespace {

// A body touching a particle, and the contact point relative to its centre.
struct Touch {
  int id;
  Vec3 p;
};

double Cross2(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

bool Finite(const Vec3& v) { return v.allFinite(); }

absl::Status ValidateContainer(const Container& c) {
  if (c.dim != 2 && c.dim != 3) return absl::InvalidArgumentError("container: dim must be 2 or 3");
  if (!(std::isfinite(c.width) && c.width > 0)) {
    return absl::InvalidArgumentError("container: width must be positive and finite");
  }
  if (c.dim == 3 && !(std::isfinite(c.depth) && c.depth > 0)) {
    return absl::InvalidArgumentError("container: depth must be positive and finite in 3D");
  }
  return absl::OkStatus();
}

absl::Status ValidateInput(const Bed& bed, const GeometricOptions& opt) {
  if (!(std::isfinite(opt.contact_tolerance) && opt.contact_tolerance >= 0)) {
    return absl::InvalidArgumentError("contact_tolerance must be finite and >= 0");
  }
  if (absl::Status s = ValidateContainer(bed.container); !s.ok()) return s;
  if (bed.pos.size() != bed.radius.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("bed: ", bed.pos.size(), " positions but ", bed.radius.size(), " radii"));
  }
  for (int i = 0; i < bed.size(); ++i) {
    if (!(std::isfinite(bed.radius[i]) && bed.radius[i] > 0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("bed: radius of particle ", i, " must be positive and finite"));
    }
    if (!Finite(bed.pos[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("bed: position of particle ", i, " is not finite"));
    }
    if (bed.dim() == 2 && bed.pos[i].y() != 0) {
      return absl::InvalidArgumentError(absl::StrCat("bed: 2D particle ", i, " has y != 0"));
    }
  }
  return absl::OkStatus();
}

// The bodies touching each particle, and the particles on the floor.
// `tol` and `range` in d; REQUIRES: periodic periods > 2 range.
void FindTouches(const Bed& bed, double tol, double range, std::vector<std::vector<Touch>>& touch,
                 std::vector<bool>& on_floor) {
  const Container& c = bed.container;
  const int n = bed.size();
  touch.assign(n, {});
  on_floor.assign(n, false);
  // Broad phase. The reach is a hair above the range so that a pair exactly
  // at the range (PairsWithin is strict) is not lost; the gap decides below.
  const double reach = range * (1 + 1e-9);
  CellList cells(c, reach);
  cells.Rebuild(bed.pos);
  for (const auto& [i, j] : cells.PairsWithin(reach)) {
    const double ri = bed.radius[i], rj = bed.radius[j];
    const Vec3 s = c.Separation(bed.pos[i], bed.pos[j]);  // i -> j, minimum image
    if (s.norm() - ri - rj > tol) continue;
    const double fi = ri / (ri + rj);
    touch[i].push_back({j, s * fi});
    touch[j].push_back({i, -s * (1 - fi)});
  }
  for (int i = 0; i < n; ++i) {
    const Vec3& p = bed.pos[i];
    const double r = bed.radius[i];
    on_floor[i] = p.z() - r <= tol;
    if (!c.has_side_walls()) continue;
    if (p.x() - r <= tol) touch[i].push_back({kLeftWall, Vec3(-p.x(), 0, 0)});
    if (c.width - p.x() - r <= tol) touch[i].push_back({kRightWall, Vec3(c.width - p.x(), 0, 0)});
  }
}

// The lowest valid pair of `t` (see GeometricSupports), written left first.
// Returns false if no pair is valid.
bool ChoosePair(const std::vector<Touch>& t, double slack, std::array<int, kMaxSupports>& slots) {
  using Key = std::tuple<double, double, int, int>;  // higher z, lower z, ids
  bool found = false;
  Key best;
  size_t best_a = 0, best_b = 0;
  for (size_t a = 0; a < t.size(); ++a) {
    for (size_t b = a + 1; b < t.size(); ++b) {
      if (!SegmentBelowCentre(t[a].p, t[b].p, slack)) continue;
      const Key key{std::max(t[a].p.z(), t[b].p.z()), std::min(t[a].p.z(), t[b].p.z()),
                    std::min(t[a].id, t[b].id), std::max(t[a].id, t[b].id)};
      if (!found || key < best) {
        found = true;
        best = key;
        best_a = a;
        best_b = b;
      }
    }
  }
  if (!found) return false;
  const Touch& a = t[best_a];
  const Touch& b = t[best_b];
  const bool a_left = a.p.x() < b.p.x() || (a.p.x() == b.p.x() && a.id < b.id);
  slots = {a_left ? a.id : b.id, a_left ? b.id : a.id, kNone};
  return true;
}

// The lowest valid triple of `t` (see GeometricSupports), written by
// increasing id. Returns false if no triple is valid.
bool ChooseTriple(const std::vector<Touch>& t, double slack, std::array<int, kMaxSupports>& slots) {
  using Key = std::tuple<std::array<double, 3>, std::array<int, 3>>;  // z descending, ids ascending
  bool found = false;
  Key best;
  for (size_t a = 0; a < t.size(); ++a) {
    for (size_t b = a + 1; b < t.size(); ++b) {
      for (size_t c = b + 1; c < t.size(); ++c) {
        if (!TriangleBelowCentre(t[a].p, t[b].p, t[c].p, slack)) continue;
        std::array<double, 3> z{t[a].p.z(), t[b].p.z(), t[c].p.z()};
        std::sort(z.begin(), z.end(), std::greater<>());
        std::array<int, 3> ids{t[a].id, t[b].id, t[c].id};
        std::sort(ids.begin(), ids.end());
        const Key key{z, ids};
        if (!found || key < best) {
          found = true;
          best = key;
        }
      }
    }
  }
  if (!found) return false;
  const auto& ids = std::get<1>(best);
  slots = {ids[0], ids[1], ids[2]};
  return true;
}

}  // namespace

Supports Supports::Unsupported(int particles, int dim) {
  Supports s;
  s.dim = dim;
  s.of.assign(particles, {kNone, kNone, kNone});
  return s;
}

bool Supports::IsStable(int i) const {
  for (int k = 0; k < slots(); ++k) {
    if (of[i][k] == kNone) return false;
  }
  return true;
}

bool Supports::HasSupport(int i, int j) const {
  if (j == kNone) return false;
  for (int k = 0; k < slots(); ++k) {
    if (of[i][k] == j) return true;
  }
  return false;
}

void Supports::SetFloor(int i) {
  for (int k = 0; k < slots(); ++k) of[i][k] = kFloor;
}

void Supports::Clear(int i) { of[i] = {kNone, kNone, kNone}; }

absl::Status ValidateSupports(const Supports& s) {
  if (s.dim != 2 && s.dim != 3) return absl::InvalidArgumentError("supports: dim must be 2 or 3");
  const int n = s.size();
  for (int i = 0; i < n; ++i) {
    const auto& slot = s.of[i];
    const auto fault = [&](absl::string_view what) {
      return absl::InvalidArgumentError(absl::StrCat("supports of particle ", i, ": ", what));
    };
    for (int k = s.dim; k < kMaxSupports; ++k) {
      if (slot[k] != kNone) return fault("a slot past dim is filled");
    }
    int floors = 0;
    for (int k = 0; k < s.dim; ++k) {
      const int id = slot[k];
      if (id == kFloor) ++floors;
      if (id >= n || id < kRightWall) return fault(absl::StrCat("id ", id, " out of range"));
      if (id == i) return fault("supports itself");
      if (s.dim == 3 && (id == kLeftWall || id == kRightWall)) return fault("a wall in 3D");
      for (int m = 0; m < k; ++m) {
        if (id != kNone && id != kFloor && slot[m] == id) return fault("a body twice");
      }
    }
    if (floors != 0 && floors != s.dim) return fault("the floor must fill every slot");
  }
  return absl::OkStatus();
}

// Rule 1 in 2D: the vertical x = 0 (through the centre) meets the segment ab,
// and the crossing is below the centre.
bool SegmentBelowCentre(const Vec3& a, const Vec3& b, double slack) {
  const double lo = std::min(a.x(), b.x()), hi = std::max(a.x(), b.x());
  if (lo > slack || hi < -slack) return false;  // the vertical misses the segment
  double z;
  if (hi - lo <= slack) {
    z = std::max(a.z(), b.z());  // seen edge-on: its higher end
  } else {
    const double t = std::clamp(-a.x() / (b.x() - a.x()), 0.0, 1.0);
    z = a.z() + t * (b.z() - a.z());
  }
  return z < -slack;
}

// Rule 1 in 3D: the vertical through the centre (the origin of the horizontal
// projection) lies inside the projected triangle, and the triangle's height
// there (barycentric interpolation) is below the centre.
bool TriangleBelowCentre(const Vec3& a, const Vec3& b, const Vec3& c, double slack) {
  const Eigen::Vector2d pa(a.x(), a.y()), pb(b.x(), b.y()), pc(c.x(), c.y());
  const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return Cross2(u.x(), u.y(), v.x(), v.y());
  };
  const double area2 = cross(pb - pa, pc - pa);
  const double longest = std::max({(pb - pa).norm(), (pc - pb).norm(), (pa - pc).norm()});
  // Twice the area over the longest edge is the smallest altitude.
  if (!(std::abs(area2) > slack * longest)) return false;
  const double orient = area2 > 0 ? 1.0 : -1.0;
  const std::array<std::pair<const Eigen::Vector2d*, const Eigen::Vector2d*>, 3> edges{
      {{&pa, &pb}, {&pb, &pc}, {&pc, &pa}}};
  for (const auto& [p, q] : edges) {
    // Signed distance of the origin from the edge's line, positive inside.
    const double inside = orient * cross(*q - *p, -*p) / (*q - *p).norm();
    if (inside < -slack) return false;
  }
  const double la = cross(pc - pb, -pb) / area2;
  const double lb = cross(pa - pc, -pc) / area2;
  const double z = la * a.z() + lb * b.z() + (1 - la - lb) * c.z();
  return z < -slack;
}

// MODELS.md "Supports and arches", rules 1 and 5 (the geometric fallback):
// find the contacts within the tolerance (cell list, minimum images), then
// per particle the floor alone, else the lowest set of two (2D) or three (3D)
// contacts whose segment (triangle) passes below the centre.
absl::StatusOr<Supports> GeometricSupports(const Bed& bed, const GeometricOptions& opt) {
  if (absl::Status s = ValidateInput(bed, opt); !s.ok()) return s;
  const int n = bed.size();
  Supports out = Supports::Unsupported(n, bed.dim());
  if (n == 0) return out;

  double sum_r = 0, max_r = 0;
  for (double r : bed.radius) {
    sum_r += r;
    max_r = std::max(max_r, r);
  }
  const double mean_d = 2 * sum_r / n;
  const double tol = opt.contact_tolerance * mean_d;
  const double slack = kSupportTolerance * mean_d;
  const double range = 2 * max_r + tol;  // the largest centre distance of a contact
  const Container& c = bed.container;
  if ((c.periodic_x() && !(c.width > 2 * range)) || (c.periodic_y() && !(c.depth > 2 * range))) {
    return absl::InvalidArgumentError(
        absl::StrCat("container: a periodic period must exceed twice the contact range ", range,
                     " d, or a pair could touch at two images"));
  }

  std::vector<std::vector<Touch>> touch;
  std::vector<bool> on_floor;
  FindTouches(bed, tol, range, touch, on_floor);
  for (int i = 0; i < n; ++i) {
    if (on_floor[i]) {
      out.SetFloor(i);
    } else if (bed.dim() == 2) {
      ChoosePair(touch[i], slack, out.of[i]);
    } else {
      ChooseTriple(touch[i], slack, out.of[i]);
    }
  }
  return out;
}

}  // namespace tapsim::sim
