// Checks of what a lease holder sends, against its run's spec, before the
// service core stores any of it: a worker's credentials prove which lease it
// holds, not that its numbers are sane. A bad value once stored is served
// to every reader of the run (tables, plots, watches), so each sample is
// range-checked, and a point's summary is recomputed from the samples the
// server stored and compared with the worker's.
//
//   TAPSIM_RETURN_IF_ERROR(CheckSample(spec, points, sample));
//   sim::PointSummary mine = RecomputeSummary(spec, point, stored);
//   TAPSIM_RETURN_IF_ERROR(CheckSummary(spec, sent, mine));
//
// Every refusal is INVALID_ARGUMENT naming the field, the allowed range and
// the sample's point and tap (or the summary's point).
#ifndef TAPSIM_SERVER_RESULT_CHECKS_H_
#define TAPSIM_SERVER_RESULT_CHECKS_H_

#include <vector>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "sim/sweep/sample.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::server {

// Relative tolerance between a worker's summary and the server's recomputed
// one (the same code on the same samples agrees exactly; the margin is for a
// worker built with another compiler).
inline constexpr double kSummaryTolerance = 1e-9;

// A bed of N particles stands at most about N diameters high, and an
// expansion (A <= 1e4 by the spec's rules) stretches it by A at most: a
// height above this many diameters per particle is no measurement.
inline constexpr double kMaxHeightPerParticle = 1e6;

// OK if `s` could have been measured by a task of `spec` covering `points`:
// its point is one of them, its tap in 1..equilibrate+average, and every
// observable in its physical range (phi and phi_half finite in [0, 1];
// heights finite in [0, kMaxHeightPerParticle * particles]; epsilon finite and >= 0 and expansion finite and
// >= 1, NaN allowed for model D, which measures them; the arch observables
// NaN or finite in [0, particles], in_arches in [0, 1]; deposition sweeps
// >= 0).
absl::Status CheckSample(const sim::SweepSpec& spec, absl::Span<const int> points,
                         const sim::Sample& s);

// Whether the spec measures a sample at `tap` of a point (the averaging
// window's every-th taps).
bool IsMeasuredTap(const sim::SweepSpec& spec, int64_t tap);

// The summary of `point` from its stored samples (by tap; unmeasured taps
// ignored), as the worker's sim::TaskRun made it, n(s) left empty.
sim::PointSummary RecomputeSummary(const sim::SweepSpec& spec, int point,
                                   const std::vector<sim::Sample>& stored);

// OK if the worker's summary `sent` is the one of the point's stored samples
// (`mine`, from RecomputeSummary): every sample of the point stored, the
// same sample counts, means and errors within kSummaryTolerance (NaN only
// against NaN), and an arch size distribution n(s) that the point's samples
// can have (sizes in [2, particles], counts >= 0, no more arches than the
// samples with arches can hold, none for a model without arches).
absl::Status CheckSummary(const sim::SweepSpec& spec, const sim::PointSummary& sent,
                          const sim::PointSummary& mine);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_RESULT_CHECKS_H_
