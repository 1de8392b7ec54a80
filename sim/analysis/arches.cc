#include "sim/analysis/arches.h"

#include <limits>
#include <numeric>
#include <utility>

namespace tapsim::sim {
namespace {

// Union-find over particle indices; the root of a set is its smallest member.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }

  int Find(int i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];  // path halving
      i = parent_[i];
    }
    return i;
  }
  void Unite(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace

// MODELS.md "Supports and arches", rules 2-3: join every mutually stable pair
// (j supports i and i supports j), then the arches are the connected
// components of two or more particles.
ArchStats FindArches(const Supports& supports) {
  const int n = supports.size();
  DisjointSets sets(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < supports.slots(); ++k) {
      const int j = supports.of[i][k];
      // Each mutual pair is seen from its smaller member.
      if (j > i && j < n && supports.HasSupport(j, i)) sets.Unite(i, j);
    }
  }

  std::vector<int> members(n, 0);
  for (int i = 0; i < n; ++i) ++members[sets.Find(i)];

  ArchStats stats;
  stats.arch_of.assign(n, -1);
  std::vector<int> index(n, -1);  // per root: its arch index
  for (int i = 0; i < n; ++i) {
    const int root = sets.Find(i);
    if (members[root] < 2) continue;
    if (index[root] < 0) {  // i is the arch's smallest member: number it now
      index[root] = stats.arches++;
      ++stats.size_counts[members[root]];
    }
    stats.arch_of[i] = index[root];
    ++stats.particles_in_arches;
  }
  stats.mean_arch_size = MeanArchSize(stats.size_counts);
  return stats;
}

double MeanArchSize(const std::map<int, int64_t>& n) {
  double second = 0, first = 0;  // sum s^2 n(s), sum s n(s)
  for (const auto& [s, count] : n) {
    if (s < 2) continue;
    second += static_cast<double>(s) * s * count;
    first += static_cast<double>(s) * count;
  }
  return first > 0 ? second / first : std::numeric_limits<double>::quiet_NaN();
}

Supports WithoutHighMutualLinks(const Bed& bed, const Supports& supports, double max_height) {
  Supports out = supports;
  const int n = supports.size();
  const int slots = supports.slots();
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < slots; ++k) {
      const int j = supports.of[i][k];
      // Each pair once, from its lower member (ties: the smaller index).
      if (!IsParticleId(j) || j >= n || j == i || !supports.HasSupport(j, i)) continue;
      const Vec3 d = bed.container.Separation(bed.pos[i], bed.pos[j]);
      const bool i_lower = d.z() > 0 || (d.z() == 0 && i < j);
      if (!i_lower) continue;
      const double dist = d.norm();
      const double height = dist > 0 ? bed.radius[i] * d.z() / dist : 0.0;
      if (height > max_height) out.of[i][k] = kNone;
    }
  }
  return out;
}

}  // namespace tapsim::sim
