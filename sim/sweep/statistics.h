// Means and standard errors of correlated time series (successive taps are
// correlated: a bed remembers its last state).
#ifndef TAPSIM_SIM_SWEEP_STATISTICS_H_
#define TAPSIM_SIM_SWEEP_STATISTICS_H_

#include <vector>

#include "sim/sweep/estimate.h"

namespace tapsim::sim {

// Mean and standard error by blocking (Flyvbjerg & Petersen, J. Chem. Phys.
// 91, 461 (1989)): the series is averaged in pairs again and again; at each
// level the naive error of the block means is computed, and the estimate is
// the largest over the levels that keep at least kMinBlocks blocks. For an
// uncorrelated series this is the naive error; a correlated one gets the
// plateau that accounts for its correlation time. Fewer than kMinBlocks
// values: the naive error. NaN values are skipped; none left gives NaN.
Estimate BlockAverage(const std::vector<double>& series);

inline constexpr int kMinBlocks = 8;

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_STATISTICS_H_
