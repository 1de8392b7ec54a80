// Means and standard errors of correlated time series (successive taps are
// correlated: a bed remembers its last state).
#ifndef TAPSIM_SIM_SWEEP_STATISTICS_H_
#define TAPSIM_SIM_SWEEP_STATISTICS_H_

#include <vector>

#include "sim/sweep/estimate.h"

namespace tapsim::sim {

// The fewest blocks a blocking level may keep to count.
inline constexpr int kMinBlocks = 8;
// The fewest measured values an error bar rests on: fewer, and the error is
// NaN ("n/a"), never a number that overstates the precision.
inline constexpr int kMinSamplesForError = kMinBlocks;

// Mean and standard error by blocking (Flyvbjerg & Petersen, J. Chem. Phys.
// 91, 461 (1989)): the series is averaged in pairs again and again; at each
// level k (blocks of 2^k values) the naive error of the block means is
// computed, and the estimate is the largest over the levels that keep at
// least kMinBlocks blocks; `blocks` is that level's number of blocks. For an
// uncorrelated series this is the naive error; a correlated one gets the
// plateau that accounts for its correlation time.
//
// The plateau test: the errors have reached Flyvbjerg and Petersen's plateau
// once some level's block length B = 2^k exceeds the correlation length the
// errors themselves imply, B^3 > 2 n (err_k / err_0)^4 (the criterion of Lee,
// Wilkinson & Needs, Phys. Rev. B 84, 115104 (2011), eq. 14). No level with
// kMinBlocks blocks passing it: `converged` is false.
//
// NaN values are skipped; none left gives mean and error NaN; fewer than
// kMinSamplesForError left gives the mean and an error of NaN.
Estimate BlockAverage(const std::vector<double>& series);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_STATISTICS_H_
