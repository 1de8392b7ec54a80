#include "sim/spatial/cell_list.h"

#include <algorithm>
#include <cmath>

namespace tapsim::sim {
namespace {
// Inline entries per cell: enough for hard particles in cells about one
// diameter wide; a crowded cell (soft or small particles) spills over.
constexpr int kInline2D = 4, kInline3D = 6;
}  // namespace

CellList::CellList(const Container& container, double cell_size)
    : container_(container), cell_size_(cell_size) {
  nx_ = std::max(1, static_cast<int>(std::floor(container.width / cell_size)));
  ny_ = container.dim == 3 ? std::max(1, static_cast<int>(std::floor(container.depth / cell_size)))
                           : 1;
  dirs_ = container.dim == 3 ? 27 : 9;
  inline_ = container.dim == 3 ? kInline3D : kInline2D;
  inv_cx_ = nx_ / container.width;
  inv_cy_ = container.dim == 3 ? ny_ / container.depth : 0.0;
  inv_cz_ = 1.0 / cell_size;
}

uint64_t CellList::Key(int32_t ix, int32_t iy, int32_t iz) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(iz)) << 32) |
         (static_cast<uint64_t>(static_cast<uint16_t>(iy)) << 16) |
         static_cast<uint64_t>(static_cast<uint16_t>(ix));
}

std::array<int32_t, 3> CellList::CellOf(const Vec3& p) const {
  double x = p.x(), y = p.y();
  if (container_.periodic_x()) x = Container::Wrap(x, container_.width);
  if (container_.periodic_y()) y = Container::Wrap(y, container_.depth);
  const int ix = std::clamp(static_cast<int>(std::floor(x * inv_cx_)), 0, nx_ - 1);
  const int iy =
      container_.dim == 3 ? std::clamp(static_cast<int>(std::floor(y * inv_cy_)), 0, ny_ - 1) : 0;
  // Heights are bounded in practice; the clamp keeps the key well defined anyway.
  const double zc = std::clamp(std::floor(p.z() * inv_cz_), -2.0e9, 2.0e9);
  return {ix, iy, static_cast<int32_t>(zc)};
}

// Inlined into Move, its hot caller: returned through the stack, the array's
// three 4-byte stores read back as one 8-byte load stall the store buffer,
// which cost model B's deposition a tenth of its time.
[[gnu::always_inline]] inline std::array<int32_t, 3> CellList::CellOfNear(
    const Vec3& p, const std::array<int32_t, 3>& c) const {
  // Most moves stay in their cell; their cell index is that of the old one
  // plus or minus one, found without floor() where possible.
  const auto axis = [](double v, double inv, int32_t i) {
    const double u = v * inv;
    return u >= i && u < i + 1 ? i : static_cast<int32_t>(std::floor(u));
  };
  double x = p.x(), y = p.y();
  if (container_.periodic_x()) x = Container::WrapNear(x, container_.width);
  if (container_.periodic_y()) y = Container::WrapNear(y, container_.depth);
  const int ix = std::clamp(axis(x, inv_cx_, c[0]), 0, nx_ - 1);
  const int iy = container_.dim == 3 ? std::clamp(axis(y, inv_cy_, c[1]), 0, ny_ - 1) : 0;
  const double uz = p.z() * inv_cz_;
  const int32_t iz = uz >= c[2] && uz < c[2] + 1 ? c[2] : CellOf(p)[2];
  return {ix, iy, iz};
}

void CellList::Rebuild(const std::vector<Vec3>& pos) {
  count_.clear();
  cell_.clear();
  entries_.clear();
  overflow_.clear();
  links_.clear();
  index_.clear();
  free_slots_ = 0;
  where_.assign(pos.size(), Where{});
  for (size_t i = 0; i < pos.size(); ++i) {
    Add(static_cast<int>(i), pos[i], SlotFor(CellOf(pos[i])));
  }
}

int CellList::Insert(const Vec3& p) {
  const int id = static_cast<int>(where_.size());
  where_.push_back(Where{});
  Add(id, p, SlotFor(CellOf(p)));
  return id;
}

int32_t CellList::SlotFor(const std::array<int32_t, 3>& c) {
  auto [it, inserted] = index_.try_emplace(Key(c[0], c[1], c[2]), 0);
  if (!inserted) return it->second;
  const int32_t s = static_cast<int32_t>(count_.size());
  it->second = s;
  count_.push_back(0);
  cell_.push_back(c);
  entries_.resize(entries_.size() + inline_);
  overflow_.emplace_back();
  links_.resize(links_.size() + dirs_, 0);
  ++free_slots_;  // empty until Add
  LinkSlot(s);
  return s;
}

// Links slot s with every existing neighbour, both ways.
void CellList::LinkSlot(int32_t s) {
  auto pack = [](int32_t slot, int kx, int ky) {
    return static_cast<Link>(slot + 1) | (static_cast<Link>(kx + 1) << kSlotBits) |
           (static_cast<Link>(ky + 1) << (kSlotBits + 2));
  };
  ForEachNeighborCell(cell_[s], [&](int d, const std::array<int32_t, 3>& n, int kx, int ky) {
    auto it = index_.find(Key(n[0], n[1], n[2]));
    if (it == index_.end()) return;
    const int32_t t = it->second;
    links_[static_cast<size_t>(s) * dirs_ + d] = pack(t, kx, ky);
    // Seen from t, s lies in the opposite direction at the opposite shift.
    links_[static_cast<size_t>(t) * dirs_ + (dirs_ - 1 - d)] = pack(s, -kx, -ky);
  });
}

void CellList::Add(int id, const Vec3& p, int32_t s) {
  const int k = count_[s];
  if (k == 0) --free_slots_;
  const Entry e{p.x(), p.y(), p.z(), id};
  if (k < inline_) {
    entries_[static_cast<size_t>(s) * inline_ + k] = e;
  } else {
    overflow_[s].push_back(e);
  }
  where_[id] = Where{s, k};
  ++count_[s];
}

void CellList::RemoveFromSlot(int id) {
  const Where w = where_[id];
  const int last = count_[w.slot] - 1;
  if (w.index != last) {
    At(w.slot, w.index) = At(w.slot, last);
    where_[At(w.slot, w.index).id].index = w.index;
  }
  if (last >= inline_) overflow_[w.slot].pop_back();
  if (--count_[w.slot] == 0) ++free_slots_;
  where_[id] = Where{};
}

void CellList::Move(int id, const Vec3& p) {
  const Where w = where_[id];
  const auto c = CellOfNear(p, cell_[w.slot]);
  const auto& old = cell_[w.slot];
  if (old[0] == c[0] && old[1] == c[1] && old[2] == c[2]) {
    Entry& e = At(w.slot, w.index);
    e.x = p.x();
    e.y = p.y();
    e.z = p.z();
    return;
  }
  RemoveFromSlot(id);
  Add(id, p, SlotFor(c));
  CompactIfSparse();
}

void CellList::CompactIfSparse() {
  if (free_slots_ <= std::max(64, 2 * occupied_cells())) return;
  std::vector<Vec3> pos(where_.size());
  for (size_t s = 0; s < count_.size(); ++s) {
    for (int k = 0; k < count_[s]; ++k) {
      const Entry& e = At(static_cast<int32_t>(s), k);
      pos[e.id] = Vec3(e.x, e.y, e.z);
    }
  }
  Rebuild(pos);
}

std::vector<std::pair<int, int>> CellList::PairsWithin(double range) const {
  std::vector<std::pair<int, int>> pairs;
  const double r2 = range * range;
  for (size_t s = 0; s < count_.size(); ++s) {
    for (int k = 0; k < count_[s]; ++k) {
      const Entry& a = At(static_cast<int32_t>(s), k);
      ScanAround(static_cast<int32_t>(s), dirs_, [&](int j, double x, double y, double z) {
        if (j <= a.id) return true;
        const double dx = x - a.x, dy = y - a.y, dz = z - a.z;
        if (dx * dx + dy * dy + dz * dz < r2) pairs.emplace_back(a.id, j);
        return true;
      });
    }
  }
  // A narrow periodic box shows one particle at two images: keep one pair.
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

size_t CellList::MemoryBytes() const {
  size_t bytes = count_.capacity() * sizeof(int32_t) + cell_.capacity() * sizeof(cell_[0]) +
                 entries_.capacity() * sizeof(Entry) + overflow_.capacity() * sizeof(overflow_[0]) +
                 links_.capacity() * sizeof(Link) + where_.capacity() * sizeof(Where) +
                 index_.capacity() * (sizeof(uint64_t) + sizeof(int32_t) + 1);
  for (const auto& o : overflow_) bytes += o.capacity() * sizeof(Entry);
  return bytes;
}

}  // namespace tapsim::sim
