#include "sim/models/granular_dynamics/history_supports.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace tapsim::sim::granular_dynamics {
namespace {

// The analysis id of a DEM contact partner.
int AnalysisId(int32_t dem_id) {
  switch (dem_id) {
    case DemWall::kLeftWall:
      return sim::kLeftWall;
    case DemWall::kRightWall:
      return sim::kRightWall;
    case DemWall::kFloor:
      return sim::kFloor;
    default:
      return dem_id;
  }
}

}  // namespace

std::array<int, kMaxSupports> EarliestSupportPair(const std::vector<SupportCandidate>& contacts,
                                                  double slack) {
  std::array<int, kMaxSupports> slots = {kNone, kNone, kNone};
  for (const SupportCandidate& c : contacts) {
    if (c.id == sim::kFloor) return {sim::kFloor, sim::kFloor, kNone};
  }
  // Key of a pair: (later step, earlier step, min id, max id), smaller first.
  bool found = false;
  std::tuple<int64_t, int64_t, int, int> best;
  const int n = static_cast<int>(contacts.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const SupportCandidate &p = contacts[a], &q = contacts[b];
      if (p.id == q.id || !SegmentBelowCentre(p.point, q.point, slack)) continue;
      const auto key = std::make_tuple(std::max(p.formed, q.formed), std::min(p.formed, q.formed),
                                       std::min(p.id, q.id), std::max(p.id, q.id));
      if (found && !(key < best)) continue;
      found = true;
      best = key;
      const bool p_first = p.formed < q.formed || (p.formed == q.formed && p.id < q.id);
      slots[0] = p_first ? p.id : q.id;
      slots[1] = p_first ? q.id : p.id;
    }
  }
  return slots;
}

std::vector<std::vector<SupportCandidate>> SupportCandidates(const DemEngine& dem) {
  std::vector<std::vector<SupportCandidate>> out(dem.size());
  const std::vector<double>&x = dem.x(), &z = dem.z(), &r = dem.radius();
  for (const DemContact& c : dem.Contacts()) {
    const int i = c.i;
    if (c.j >= 0) {
      const int j = c.j;
      const Vec3 d(x[j] - x[i], 0.0, z[j] - z[i]);  // from i to j
      const double share = r[i] / (r[i] + r[j]);
      out[i].push_back({j, share * d, c.formed_step});
      out[j].push_back({i, (share - 1.0) * d, c.formed_step});
      continue;
    }
    Vec3 point;
    switch (c.j) {
      case DemWall::kLeftWall:
        point = Vec3(-x[i], 0.0, 0.0);
        break;
      case DemWall::kRightWall:
        point = Vec3(dem.width() - x[i], 0.0, 0.0);
        break;
      default:
        point = Vec3(0.0, 0.0, dem.container_z() - z[i]);
        break;
    }
    out[i].push_back({AnalysisId(c.j), point, c.formed_step});
  }
  return out;
}

Supports HistorySupports(const DemEngine& dem) {
  Supports s = Supports::Unsupported(dem.size(), 2);
  double mean_diameter = 0.0;
  for (double r : dem.radius()) mean_diameter += 2.0 * r;
  if (dem.size() > 0) mean_diameter /= dem.size();
  const double slack = kSupportTolerance * mean_diameter;
  const std::vector<std::vector<SupportCandidate>> candidates = SupportCandidates(dem);
  for (int i = 0; i < dem.size(); ++i) {
    s.of[i] = EarliestSupportPair(candidates[i], slack);
    if (s.of[i][0] == sim::kFloor) s.SetFloor(i);
  }
  return s;
}

}  // namespace tapsim::sim::granular_dynamics
