// A measured mean with its standard error: a plain record, header-only, so
// that code which stores or sends estimates (server/store/, wire/) needs no
// physics.
#ifndef TAPSIM_SIM_SWEEP_ESTIMATE_H_
#define TAPSIM_SIM_SWEEP_ESTIMATE_H_

namespace tapsim::sim {

struct Estimate {
  double mean = 0;
  double err = 0;  // standard error of the mean
  int n = 0;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_ESTIMATE_H_
