#include "sim/sweep/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tapsim::sim {
namespace {

double NaiveError(const std::vector<double>& x, double mean) {
  if (x.size() < 2) return 0.0;
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / (x.size() - 1) / x.size());
}

}  // namespace

Estimate BlockAverage(const std::vector<double>& series) {
  std::vector<double> x;
  x.reserve(series.size());
  for (double v : series) {
    if (!std::isnan(v)) x.push_back(v);
  }
  Estimate e;
  e.n = static_cast<int>(x.size());
  if (x.empty()) {
    e.mean = e.err = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  double sum = 0;
  for (double v : x) sum += v;
  e.mean = sum / x.size();
  e.err = NaiveError(x, e.mean);
  while (x.size() / 2 >= static_cast<size_t>(kMinBlocks)) {
    std::vector<double> half(x.size() / 2);
    for (size_t i = 0; i < half.size(); ++i) half[i] = 0.5 * (x[2 * i] + x[2 * i + 1]);
    x.swap(half);
    double m = 0;
    for (double v : x) m += v;
    e.err = std::max(e.err, NaiveError(x, m / x.size()));
  }
  return e;
}

}  // namespace tapsim::sim
