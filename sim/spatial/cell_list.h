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
  // The cell edge along z, and the row (z index) of particle `id`'s cell:
  // its cell spans heights [row * cell_size(), (row + 1) * cell_size()), to
  // rounding.
  double cell_size() const { return cell_size_; }
  int32_t RowOf(int id) const { return cell_[where_[id].slot][2]; }
  // Whether a particle of row `row`, lowered straight down to height z (x, y
  // and the particles' order unchanged), stays in its cell: Move would then
  // only update the list's copy of its coordinates. A caller that reads
  // heights elsewhere may skip that Move (the list's copy of z goes stale
  // within the row; cells, scans and their order stay those of an updated
  // list, and a compaction keeps every particle in its cell).
  bool InRowFalling(int32_t row, double z) const { return z * inv_cz_ >= row; }
  // Moves particle `id` (already present) to `p`: in place when it stays in
  // its cell, otherwise it changes cell.
  void Move(int id, const Vec3& p);

  // Calls f(j, x, y, z) for every particle j (including `id` itself) in the
  // cells around particle `id`'s cell, with (x, y, z) the image of j nearest
  // that cell. f returns false to stop; ForEach returns false if it stopped.
  template <class F>
  bool ForEachNeighborOf(int id, F&& f) const;

  // Same, over the cells of the rows at and below particle `id`'s cell only
  // (dz <= 0): every particle whose centre lies below any point of the cell
  // and within cell_size of it. What a vertical fall can meet.
  template <class F>
  bool ForEachLowerNeighborOf(int id, F&& f) const;

  // Same, around the cell that contains point p (p need not be a particle).
  template <class F>
  bool ForEachNear(const Vec3& p, F&& f) const;

  // Every unordered pair (i < j) whose minimum-image centre distance is below
  // `range`. REQUIRES: range <= cell_size.
  std::vector<std::pair<int, int>> PairsWithin(double range) const;

  int occupied_cells() const { return static_cast<int>(count_.size()) - free_slots_; }
  // Bytes held by the structure (for benchmarks of the expanded-bed case).
  size_t MemoryBytes() const;

 private:
  // Slots are stored column-wise, so a scan touches little memory: the
  // counts are one small array, the first few entries of each slot sit in
  // one flat array, and the rare extra entries of a crowded cell live
  // outside.
  struct Where {
    int32_t slot = -1, index = -1;
  };
  // A link packs the neighbour's slot + 1 (0: no such cell) in the low 28
  // bits and its periodic image shift + 1 in x and y in the top four.
  using Link = uint32_t;
  static constexpr int kSlotBits = 28;

  const Entry& At(int32_t s, int k) const {
    return k < inline_ ? entries_[static_cast<size_t>(s) * inline_ + k] : overflow_[s][k - inline_];
  }
  Entry& At(int32_t s, int k) {
    return k < inline_ ? entries_[static_cast<size_t>(s) * inline_ + k] : overflow_[s][k - inline_];
  }

  std::array<int32_t, 3> CellOf(const Vec3& p) const;
  // CellOf(p) for a point known to be near cell c (the same result).
  std::array<int32_t, 3> CellOfNear(const Vec3& p, const std::array<int32_t, 3>& c) const;
  static uint64_t Key(int32_t ix, int32_t iy, int32_t iz);
  int32_t SlotFor(const std::array<int32_t, 3>& c);  // finds or creates (and links)
  void LinkSlot(int32_t s);
  // Calls g(direction index, neighbour cell, image shift x, shift y) for the
  // 3^dim cells around c (c itself included) that lie inside the box.
  // Direction d = (dz+1)*9 + (dy+1)*3 + (dx+1) in 3D, (dz+1)*3 + (dx+1) in
  // 2D; the opposite direction is dirs_-1-d.
  template <class G>
  void ForEachNeighborCell(const std::array<int32_t, 3>& c, G&& g) const;
  void Add(int id, const Vec3& p, int32_t s);
  void RemoveFromSlot(int id);
  template <class F>
  bool ScanSlot(int32_t s, double sx, double sy, F&& f) const;
  // Scans the neighbour cells of slot s in directions [0, dirs) (all of
  // them for dirs_, the rows at and below for 2 dirs_ / 3).
  template <class F>
  bool ScanAround(int32_t s, int dirs, F&& f) const;
  // Drops empty slots once they outnumber the occupied ones, so a bed that
  // falls through tall empty space does not leave a trail of cells behind.
  void CompactIfSparse();

  Container container_;
  double cell_size_;
  int nx_, ny_, dirs_, inline_;
  double inv_cx_, inv_cy_, inv_cz_;
  std::vector<int32_t> count_;                // per slot
  std::vector<std::array<int32_t, 3>> cell_;  // per slot: its cell
  std::vector<Entry> entries_;                // inline_ per slot
  std::vector<std::vector<Entry>> overflow_;  // per slot: entries past inline_
  std::vector<Link> links_;                   // dirs_ per slot
  std::vector<Where> where_;                  // per particle
  absl::flat_hash_map<uint64_t, int32_t> index_;
  int free_slots_ = 0;  // slots with no particle (kept linked until compaction)
};

template <class F>
bool CellList::ScanSlot(int32_t s, double sx, double sy, F&& f) const {
  const int n = count_[s];
  for (int k = 0; k < n; ++k) {
    const Entry& e = At(s, k);
    if (!f(static_cast<int>(e.id), e.x + sx, e.y + sy, e.z)) return false;
  }
  return true;
}

template <class F>
bool CellList::ScanAround(int32_t s, int dirs, F&& f) const {
  const Link* links = &links_[static_cast<size_t>(s) * dirs_];
  const double wx = container_.width, wy = container_.depth;
  for (int d = 0; d < dirs; ++d) {
    const Link l = links[d];
    if (l == 0) continue;
    const int32_t t = static_cast<int32_t>(l & ((1u << kSlotBits) - 1)) - 1;
    if (count_[t] == 0) continue;
    const int kx = static_cast<int>((l >> kSlotBits) & 3) - 1;
    const int ky = static_cast<int>(l >> (kSlotBits + 2)) - 1;
    if (!ScanSlot(t, kx * wx, ky * wy, f)) return false;
  }
  return true;
}

template <class F>
bool CellList::ForEachNeighborOf(int id, F&& f) const {
  return ScanAround(where_[id].slot, dirs_, std::forward<F>(f));
}

template <class F>
bool CellList::ForEachLowerNeighborOf(int id, F&& f) const {
  // Directions run dz-major from dz = -1: the first two thirds are dz <= 0.
  return ScanAround(where_[id].slot, 2 * dirs_ / 3, std::forward<F>(f));
}

template <class G>
void CellList::ForEachNeighborCell(const std::array<int32_t, 3>& c, G&& g) const {
  const int dy_lo = container_.dim == 3 ? -1 : 0, dy_hi = container_.dim == 3 ? 1 : 0;
  int d = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = dy_lo; dy <= dy_hi; ++dy) {
      for (int dx = -1; dx <= 1; ++dx, ++d) {
        int ix = c[0] + dx, iy = c[1] + dy, kx = 0, ky = 0;
        if (container_.periodic_x()) {
          kx = ix < 0 ? -1 : (ix >= nx_ ? 1 : 0);
          ix -= kx * nx_;
        } else if (ix < 0 || ix >= nx_) {
          continue;
        }
        if (container_.periodic_y()) {
          ky = iy < 0 ? -1 : (iy >= ny_ ? 1 : 0);
          iy -= ky * ny_;
        }
        g(d, std::array<int32_t, 3>{ix, iy, c[2] + dz}, kx, ky);
      }
    }
  }
}

template <class F>
bool CellList::ForEachNear(const Vec3& p, F&& f) const {
  // The cell of p may be empty (have no slot): find its neighbours by lookup.
  bool go_on = true;
  ForEachNeighborCell(CellOf(p), [&](int, const std::array<int32_t, 3>& n, int kx, int ky) {
    if (!go_on) return;
    auto it = index_.find(Key(n[0], n[1], n[2]));
    if (it != index_.end())
      go_on = ScanSlot(it->second, kx * container_.width, ky * container_.depth, f);
  });
  return go_on;
}

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SPATIAL_CELL_LIST_H_
