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

#include <cstdint>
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

// The least expansion A a sample of model D (which measures it) may report:
// A is the bed's highest centre of mass during the tap over its height at
// rest, which a bed that compacts without lifting leaves a little below 1.
inline constexpr double kMinMeasuredExpansion = 0.5;

// OK if `s` could have been measured by a task of `spec` covering `points`:
// its point is one of them, its tap one the spec measures (IsMeasuredTap),
// and every observable in its physical range (phi and phi_half finite in
// [0, 1]; heights finite in [0, kMaxHeightPerParticle * particles]; epsilon
// the point's and expansion finite and >= 1 where the spec sets them, NaN
// or finite for model D, which measures them (epsilon >= 0, A >=
// kMinMeasuredExpansion);
// arches NaN or a whole number in [0, particles / 2], the mean arch size NaN
// or in [0, particles], in_arches NaN or in [0, 1];
// deposition sweeps >= 0).
absl::Status CheckSample(const sim::SweepSpec& spec, absl::Span<const int> points,
                         const sim::Sample& s);

// Whether the spec measures a sample at `tap` of a point: the every-th taps
// of the averaging window, as sim::TaskRun takes them.
bool IsMeasuredTap(const sim::SweepSpec& spec, int64_t tap);

// What the server recounts of one point from the samples it stored.
struct StoredPoint {
  // sim::Summarize over the point's measured samples (n(s) empty: samples
  // do not carry it).
  sim::PointSummary summary;
  // Arches found over those samples (each sample's count summed): the total
  // of an honest n(s). Zero for a model without arches.
  int64_t arches = 0;
};

// The point's StoredPoint from `stored` (its samples by tap; samples of
// other points and unmeasured taps are ignored).
StoredPoint RecountPoint(const sim::SweepSpec& spec, int point,
                         const std::vector<sim::Sample>& stored);

// OK if the worker's summary `sent` is the one of the point's stored samples
// (`mine`, from RecountPoint): every sample of the point stored, the same
// sample counts, means and errors within kSummaryTolerance (NaN only
// against NaN), and an arch size distribution n(s) that those samples
// have: sizes in [2, particles], counts >= 0, as many arches in all as the
// samples found, no more particles in them than the samples had, none for
// a model without arches.
absl::Status CheckSummary(const sim::SweepSpec& spec, const sim::PointSummary& sent,
                          const StoredPoint& mine);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_RESULT_CHECKS_H_
