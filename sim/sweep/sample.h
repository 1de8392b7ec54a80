// What a sweep emits: one Sample per measured tap, one PointSummary per
// intensity point.
#ifndef TAPSIM_SIM_SWEEP_SAMPLE_H_
#define TAPSIM_SIM_SWEEP_SAMPLE_H_

#include <cstdint>
#include <map>
#include <string>

#include "sim/sweep/estimate.h"

namespace tapsim::sim {

struct Sample {
  int point = 0;
  int64_t tap = 0;       // 1-based within the point, equilibration taps included
  double epsilon = 0;    // set (A-C) or measured (D)
  double expansion = 0;  // A of this tap
  double phi = 0, phi_half = 0;
  double bed_height = 0, cm_height = 0;                  // in d
  // NaN: model has no arches. in_arches is the fraction of particles in arches.
  double arches = 0, mean_arch_size = 0, in_arches = 0;
  int64_t deposition_sweeps = 0;                         // model C
  bool capped = false;
};

struct PointSummary {
  int point = 0;
  Estimate epsilon;      // err 0 where epsilon was set, not measured
  double expansion = 0;  // A set (A-C); NaN for model D (see epsilon)
  double gamma = 0;      // NaN for models A-C
  Estimate phi, phi_half, arches, mean_arch_size, in_arches;
  int samples = 0;
  int capped_taps = 0;  // measured taps whose deposition hit the sweep cap
  // The arch size distribution n(s): size s (particles) -> arches of that
  // size counted over the measured taps. Empty for models without arches.
  std::map<int, int64_t> arch_sizes;
  // The bed at the end of the point's last tap, as extended XYZ
  // (sim/analysis/packing_xyz.h), with arch and support columns for models
  // that record supports. Filled by TaskRun; empty where a summary was
  // rebuilt from stored values (the store keeps packings apart: they are
  // large, and results never carry them).
  std::string final_packing;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_SAMPLE_H_
