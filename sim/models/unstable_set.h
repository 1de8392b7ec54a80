// The set of particles a deposition still has to move (models A and B): O(1)
// insert, erase and access by position, so a uniformly random member is
// at(rng % size()). Membership order depends only on the sequence of calls,
// so a seeded deposition stays deterministic.
#ifndef TAPSIM_SIM_MODELS_UNSTABLE_SET_H_
#define TAPSIM_SIM_MODELS_UNSTABLE_SET_H_

#include <vector>

namespace tapsim::sim {

class UnstableSet {
 public:
  // For particles 0..n-1, none in the set.
  explicit UnstableSet(int n) : where_(n, -1) { items_.reserve(n); }
  bool empty() const { return items_.empty(); }
  int size() const { return static_cast<int>(items_.size()); }
  // REQUIRES: 0 <= k < size().
  int at(int k) const { return items_[k]; }
  bool contains(int i) const { return where_[i] >= 0; }
  // No-op if i is already in (Insert) or not in (Erase) the set.
  void Insert(int i) {
    if (where_[i] >= 0) return;
    where_[i] = static_cast<int>(items_.size());
    items_.push_back(i);
  }
  void Erase(int i) {
    const int k = where_[i];
    if (k < 0) return;
    const int last = items_.back();
    items_[k] = last;
    where_[last] = k;
    items_.pop_back();
    where_[i] = -1;
  }

 private:
  std::vector<int> items_;
  std::vector<int> where_;  // position in items_, or -1
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_UNSTABLE_SET_H_
