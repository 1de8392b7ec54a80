#include "sim/sweep/statistics.h"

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

double Mean(const std::vector<double>& x) {
  double sum = 0;
  for (double v : x) sum += v;
  return sum / x.size();
}

// Lee, Wilkinson & Needs (2011), eq. 14: blocks of `length` values are longer
// than the correlation length that the ratio of errors implies.
bool OnPlateau(double length, double n, double err, double err0) {
  if (err0 == 0) return true;  // a constant series: nothing is correlated
  const double r = err / err0;
  return length * length * length > 2 * n * r * r * r * r;
}

}  // namespace

Estimate BlockAverage(const std::vector<double>& series) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> x;
  x.reserve(series.size());
  for (double v : series) {
    if (!std::isnan(v)) x.push_back(v);
  }
  Estimate e;
  e.n = static_cast<int>(x.size());
  e.blocks = e.n;
  if (x.empty()) {
    e.mean = e.err = kNaN;
    return e;
  }
  e.mean = Mean(x);
  if (e.n < kMinSamplesForError) {
    e.err = kNaN;
    return e;
  }
  const double n = e.n;
  const double err0 = NaiveError(x, e.mean);
  e.err = err0;
  e.converged = OnPlateau(1, n, err0, err0);
  double length = 1;
  while (x.size() / 2 >= static_cast<size_t>(kMinBlocks)) {
    std::vector<double> half(x.size() / 2);
    for (size_t i = 0; i < half.size(); ++i) half[i] = 0.5 * (x[2 * i] + x[2 * i + 1]);
    x.swap(half);
    length *= 2;
    const double err = NaiveError(x, Mean(x));
    if (err > e.err) {
      e.err = err;
      e.blocks = static_cast<int>(x.size());
    }
    e.converged = e.converged || OnPlateau(length, n, err, err0);
  }
  return e;
}

}  // namespace tapsim::sim
