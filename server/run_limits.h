// RunLimits: how big a run the service accepts, set by the server's admin
// (ServiceOptions::limits; tapsim-server --max-points, --max-particles,
// --max-taps, --max-work). They sit on top of sim::Validate's own hard
// ceilings (sim/sweep/sweep_spec.h), which no server setting lifts, and are
// checked at submit, before anything is stored.
//
// The defaults are generous for the paper's Table I (sim/sweep/presets.cc: at
// most 2000 particles, 1100 taps per point, 10 points, 2.2e7 particle-taps),
// yet keep one request from holding gigabytes in the server or a worker: a
// spec with average = 1e8 would make a worker slot hold ~10 GB of samples.
//
//   TAPSIM_RETURN_IF_ERROR(CheckRunLimits(submitted.spec, options.limits));
#ifndef TAPSIM_SERVER_RUN_LIMITS_H_
#define TAPSIM_SERVER_RUN_LIMITS_H_

#include <cstdint>

#include "absl/status/status.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::server {

// Each limit: 0 means none (sim::Validate's ceilings still hold).
struct RunLimits {
  // Intensity points of one run (the tasks of an independent run).
  int64_t max_points = 10000;
  int64_t max_particles = 100000;
  // Taps at each point: equilibrate + average.
  int64_t max_taps = 1000000;
  // particles x (equilibrate + average) x points: the run's work, in
  // particle-taps (the paper's largest run, paper-B, is 2.2e7).
  int64_t max_work = 100000000000;  // 1e11

  // Every limit off.
  static RunLimits None() { return RunLimits{0, 0, 0, 0}; }
};

// OK if `spec` is within `limits`; otherwise INVALID_ARGUMENT whose message
// starts with the field, then gives the value, the limit and the server
// option that sets it ("intensities: 20000 points; this server takes at most
// 10000 per run (--max-points) ...").
// REQUIRES: sim::Validate(spec) is OK.
absl::Status CheckRunLimits(const sim::SweepSpec& spec, const RunLimits& limits);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_RUN_LIMITS_H_
