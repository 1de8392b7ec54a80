#include "sim/spatial/cell_list.h"

#include <algorithm>
#include <cmath>

namespace tapsim::sim {

CellList::CellList(const Container& container, double cell_size)
    : container_(container), cell_size_(cell_size) {
  nx_ = std::max(1, static_cast<int>(std::floor(container.width / cell_size)));
  ny_ = container.dim == 3 ? std::max(1, static_cast<int>(std::floor(container.depth / cell_size)))
                           : 1;
  dirs_ = container.dim == 3 ? 27 : 9;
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
  const int iy = container_.dim == 3
                     ? std::clamp(static_cast<int>(std::floor(y * inv_cy_)), 0, ny_ - 1)
                     : 0;
  // Heights are bounded in practice; clamp keeps the key well defined anyway.
  const double zc = std::clamp(std::floor(p.z() * inv_cz_), -2.0e9, 2.0e9);
  return {ix, iy, static_cast<int32_t>(zc)};
}

void CellList::Rebuild(const std::vector<Vec3>& pos) {
  slots_.clear();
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
  const int32_t s = static_cast<int32_t>(slots_.size());
  it->second = s;
  Slot slot;
  slot.ix = c[0];
  slot.iy = c[1];
  slot.iz = c[2];
  slots_.push_back(std::move(slot));
  links_.resize(links_.size() + dirs_);
  ++free_slots_;  // empty until Add
  LinkSlot(s);
  return s;
}

// Links slot s with every existing neighbour, both ways. Direction index
// d = (dz+1)*9 + (dy+1)*3 + (dx+1) in 3D and (dz+1)*3 + (dx+1) in 2D; the
// opposite direction is dirs_-1-d.
void CellList::LinkSlot(int32_t s) {
  const bool three_d = container_.dim == 3;
  const int dy_lo = three_d ? -1 : 0, dy_hi = three_d ? 1 : 0;
  int d = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = dy_lo; dy <= dy_hi; ++dy) {
      for (int dx = -1; dx <= 1; ++dx, ++d) {
        int ix = slots_[s].ix + dx, iy = slots_[s].iy + dy;
        int8_t kx = 0, ky = 0;
        if (container_.periodic_x()) {
          if (ix < 0) { ix += nx_; kx = -1; }
          if (ix >= nx_) { ix -= nx_; kx = 1; }
        } else if (ix < 0 || ix >= nx_) {
          continue;
        }
        if (container_.periodic_y()) {
          if (iy < 0) { iy += ny_; ky = -1; }
          if (iy >= ny_) { iy -= ny_; ky = 1; }
        }
        auto it = index_.find(Key(ix, iy, slots_[s].iz + dz));
        if (it == index_.end()) continue;
        const int32_t t = it->second;
        links_[static_cast<size_t>(s) * dirs_ + d] = Link{t, kx, ky};
        // Seen from t, s lies in the opposite direction at the opposite shift.
        links_[static_cast<size_t>(t) * dirs_ + (dirs_ - 1 - d)] =
            Link{s, static_cast<int8_t>(-kx), static_cast<int8_t>(-ky)};
      }
    }
  }
}

void CellList::Add(int id, const Vec3& p, int32_t s) {
  Slot& slot = slots_[s];
  if (slot.count == 0) --free_slots_;
  const Entry e{p.x(), p.y(), p.z(), id};
  if (slot.count < kInline) {
    slot.entries[slot.count] = e;
  } else {
    slot.overflow.push_back(e);
  }
  where_[id] = Where{s, slot.count};
  ++slot.count;
}

void CellList::RemoveFromSlot(int id) {
  const Where w = where_[id];
  Slot& slot = slots_[w.slot];
  const int last = slot.count - 1;
  if (w.index != last) {
    slot.at(w.index) = slot.at(last);
    where_[slot.at(w.index).id].index = w.index;
  }
  if (last >= kInline) slot.overflow.pop_back();
  --slot.count;
  if (slot.count == 0) ++free_slots_;
  where_[id] = Where{};
}

void CellList::Move(int id, const Vec3& p) {
  const Where w = where_[id];
  const auto c = CellOf(p);
  const Slot& slot = slots_[w.slot];
  if (slot.ix == c[0] && slot.iy == c[1] && slot.iz == c[2]) {
    Entry& e = slots_[w.slot].at(w.index);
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
  for (const Slot& slot : slots_) {
    for (int k = 0; k < slot.count; ++k) {
      const Entry& e = slot.at(k);
      pos[e.id] = Vec3(e.x, e.y, e.z);
    }
  }
  Rebuild(pos);
}

std::vector<std::pair<int, int>> CellList::PairsWithin(double range) const {
  std::vector<std::pair<int, int>> pairs;
  const double r2 = range * range;
  for (const Slot& slot : slots_) {
    for (int k = 0; k < slot.count; ++k) {
      const Entry& a = slot.at(k);
      ScanAround(where_[a.id].slot, [&](int j, double x, double y, double z) {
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
  size_t bytes = slots_.capacity() * sizeof(Slot) + links_.capacity() * sizeof(Link) +
                 where_.capacity() * sizeof(Where) +
                 index_.capacity() * (sizeof(uint64_t) + sizeof(int32_t) + 1);
  for (const Slot& s : slots_) bytes += s.overflow.capacity() * sizeof(Entry);
  return bytes;
}

}  // namespace tapsim::sim
