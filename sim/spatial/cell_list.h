// Broad phase: a sparse cell list. Only occupied cells exist; they are found
// through a hash map from cell coordinates and linked to their occupied
// neighbours, so memory and time follow the number of particles, never the
// height of the (mostly empty) space an expanded bed spans.
//
// Cells hold copies of the particle coordinates, so a neighbour scan reads
// contiguous memory. Cells are at least `cell_size` wide in every direction:
// every particle within `cell_size` of any point of a cell lies in that cell
// or one of its 3^dim - 1 neighbours. Periodic axes wrap; the scan hands out
// each neighbour at its image nearest the queried cell.
//
//   CellList cells(bed.container, /*cell_size=*/1.03);
//   cells.Rebuild(bed.pos);
//   cells.ForEachNeighborOf(i, [&](int j, double x, double y, double z) {
//     ...;  return true;  // false stops the scan
//   });
//
// Not thread-safe for writes; concurrent const scans are fine.
#ifndef TAPSIM_SIM_SPATIAL_CELL_LIST_H_
#define TAPSIM_SIM_SPATIAL_CELL_LIST_H_

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "sim/bed.h"
#include "sim/geometry/container.h"

namespace tapsim::sim {

class CellList {
 public:
  struct Entry {
    double x, y, z;
    int32_t id;
  };

  // REQUIRES: cell_size > 0, container.width >= cell_size is not required
  // (a narrow box has a single column).
  CellList(const Container& container, double cell_size);

  // Replaces the contents with particles 0..pos.size()-1 at `pos`.
  void Rebuild(const std::vector<Vec3>& pos);
  // Appends particle id = size() at `p`; returns its id.
  int Insert(const Vec3& p);
  int size() const { return static_cast<int>(where_.size()); }
  // Moves particle `id` (already present) to `p`: in place when it stays in
  // its cell, otherwise it changes cell.
  void Move(int id, const Vec3& p);

  // Calls f(j, x, y, z) for every particle j (including `id` itself) in the
  // cells around particle `id`'s cell, with (x, y, z) the image of j nearest
  // that cell. f returns false to stop; ForEach returns false if it stopped.
  template <class F>
  bool ForEachNeighborOf(int id, F&& f) const;

  // Same, around the cell that contains point p (p need not be a particle).
  template <class F>
  bool ForEachNear(const Vec3& p, F&& f) const;

  // Every unordered pair (i < j) whose minimum-image centre distance is below
  // `range`. REQUIRES: range <= cell_size.
  std::vector<std::pair<int, int>> PairsWithin(double range) const;

  int occupied_cells() const { return static_cast<int>(slots_.size()) - free_slots_; }
  // Bytes held by the structure (for benchmarks of the expanded-bed case).
  size_t MemoryBytes() const;

 private:
  static constexpr int kInline = 8;
  struct Slot {
    int32_t ix = 0, iy = 0, iz = 0;
    int32_t count = 0;
    std::array<Entry, kInline> entries{};
    std::vector<Entry> overflow;  // entries past kInline (soft or tiny particles)
    const Entry& at(int k) const { return k < kInline ? entries[k] : overflow[k - kInline]; }
    Entry& at(int k) { return k < kInline ? entries[k] : overflow[k - kInline]; }
  };
  struct Link {
    int32_t slot = -1;   // -1: that neighbour cell is empty
    int8_t kx = 0, ky = 0;  // image shift in units of the period
  };
  struct Where {
    int32_t slot = -1, index = -1;
  };

  std::array<int32_t, 3> CellOf(const Vec3& p) const;
  static uint64_t Key(int32_t ix, int32_t iy, int32_t iz);
  int32_t SlotFor(const std::array<int32_t, 3>& c);  // finds or creates (and links)
  void LinkSlot(int32_t s);
  void Add(int id, const Vec3& p, int32_t s);
  void RemoveFromSlot(int id);
  template <class F>
  bool ScanAround(int32_t s, F&& f) const;
  // Drops empty slots once they outnumber the occupied ones, so a bed that
  // falls through tall empty space does not leave a trail of cells behind.
  void CompactIfSparse();

  Container container_;
  double cell_size_;
  int nx_, ny_, dirs_;
  double inv_cx_, inv_cy_, inv_cz_;
  std::vector<Slot> slots_;
  std::vector<Link> links_;  // dirs_ per slot
  std::vector<Where> where_;
  absl::flat_hash_map<uint64_t, int32_t> index_;
  int free_slots_ = 0;  // slots with no particle (kept linked until compaction)
};

template <class F>
bool CellList::ScanAround(int32_t s, F&& f) const {
  const Link* links = &links_[static_cast<size_t>(s) * dirs_];
  const double wx = container_.width, wy = container_.depth;
  for (int d = 0; d < dirs_; ++d) {
    const Link& l = links[d];
    if (l.slot < 0) continue;
    const Slot& slot = slots_[l.slot];
    const double sx = l.kx * wx, sy = l.ky * wy;
    for (int k = 0; k < slot.count; ++k) {
      const Entry& e = slot.at(k);
      if (!f(static_cast<int>(e.id), e.x + sx, e.y + sy, e.z)) return false;
    }
  }
  return true;
}

template <class F>
bool CellList::ForEachNeighborOf(int id, F&& f) const {
  return ScanAround(where_[id].slot, std::forward<F>(f));
}

template <class F>
bool CellList::ForEachNear(const Vec3& p, F&& f) const {
  const auto c = CellOf(p);
  // The cell of p may be empty: scan its neighbours by lookup.
  const int dy_lo = container_.dim == 3 ? -1 : 0, dy_hi = container_.dim == 3 ? 1 : 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = dy_lo; dy <= dy_hi; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        int ix = c[0] + dx, iy = c[1] + dy;
        int kx = 0, ky = 0;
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
        auto it = index_.find(Key(ix, iy, c[2] + dz));
        if (it == index_.end()) continue;
        const Slot& slot = slots_[it->second];
        const double sx = kx * container_.width, sy = ky * container_.depth;
        for (int k = 0; k < slot.count; ++k) {
          const Entry& e = slot.at(k);
          if (!f(static_cast<int>(e.id), e.x + sx, e.y + sy, e.z)) return false;
        }
      }
    }
  }
  return true;
}

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SPATIAL_CELL_LIST_H_
