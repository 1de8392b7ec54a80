// A measured mean with its standard error: a plain record, header-only, so
// that code which stores or sends estimates (server/store/, wire/) needs no
// physics.
#ifndef TAPSIM_SIM_SWEEP_ESTIMATE_H_
#define TAPSIM_SIM_SWEEP_ESTIMATE_H_

namespace tapsim::sim {

struct Estimate {
  double mean = 0;
  // Standard error of the mean; NaN where too few values measure it
  // (sim/sweep/statistics.h: kMinSamplesForError), 0 where the value was set.
  double err = 0;
  int n = 0;
  // Blocks of the blocking level whose error is reported (0: not known, as
  // in summaries stored before blocking was recorded, or a value set).
  int blocks = 0;
  // True once the blocking error has reached its plateau (the
  // Flyvbjerg-Petersen test in statistics.h); false: the error bar may still
  // be too small, the series is short for its correlation time.
  bool converged = false;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_ESTIMATE_H_
