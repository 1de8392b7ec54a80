#include "sim/bed.h"

#include <algorithm>
#include <numbers>

namespace tapsim::sim {

double Bed::ParticleMeasure(int i) const {
  const double r = radius[i];
  return dim() == 2 ? std::numbers::pi * r * r : 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

double Bed::CenterOfMassHeight() const {
  if (pos.empty()) return 0.0;
  double sum_m = 0, sum_mz = 0;
  for (int i = 0; i < size(); ++i) {
    const double m = ParticleMeasure(i);
    sum_m += m;
    sum_mz += m * pos[i].z();
  }
  return sum_mz / sum_m;
}

double Bed::HighestTop() const {
  double top = 0.0;
  for (int i = 0; i < size(); ++i) top = std::max(top, pos[i].z() + radius[i]);
  return top;
}

}  // namespace tapsim::sim
