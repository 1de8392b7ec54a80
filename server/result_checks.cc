#include "server/result_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "sim/sweep/task_run.h"
#include "util/format.h"
#include "util/status_macros.h"

namespace tapsim::server {
namespace {

// "samples[point 1, tap 7].phi: must be finite and in [0, 1], got 5".
absl::Status BadSample(const sim::Sample& s, absl::string_view field, absl::string_view what) {
  return absl::InvalidArgumentError(
      absl::StrCat("samples[point ", s.point, ", tap ", s.tap, "].", field, ": ", what));
}

// OK if v is finite and in [lo, hi] (hi may be infinite: v >= lo), or NaN
// where `nan_allowed`. The message is made only for a refusal: this runs for
// every sample stored.
absl::Status InRange(const sim::Sample& s, absl::string_view field, double v, double lo,
                     double hi, bool nan_allowed) {
  if (std::isnan(v) && nan_allowed) return absl::OkStatus();
  if (std::isfinite(v) && v >= lo && v <= hi) return absl::OkStatus();
  const std::string range = std::isinf(hi)
                                ? absl::StrCat(">= ", ShortestDouble(lo))
                                : absl::StrCat("in [", ShortestDouble(lo), ", ",
                                               ShortestDouble(hi), "]");
  return BadSample(s, field,
                   absl::StrCat("must be ", nan_allowed ? "NaN or " : "", "finite and ", range,
                                ", got ", ShortestDouble(v)));
}

absl::Status BadSummary(int point, absl::string_view field, absl::string_view what) {
  return absl::InvalidArgumentError(
      absl::StrCat("summary[point ", point, "].", field, ": ", what));
}

bool Close(double sent, double mine, double scale) {
  if (std::isnan(sent) || std::isnan(mine)) return std::isnan(sent) && std::isnan(mine);
  if (sent == mine) return true;
  const double tol = kSummaryTolerance * std::max({std::fabs(sent), std::fabs(mine), scale});
  return std::fabs(sent - mine) <= tol;
}

absl::Status CheckEstimate(int point, absl::string_view name, const sim::Estimate& sent,
                           const sim::Estimate& mine) {
  if (sent.n != mine.n) {
    return BadSummary(point, absl::StrCat(name, ".n"),
                      absl::StrCat(sent.n, " does not match the ", mine.n,
                                   " stored samples that measure it"));
  }
  // An error is compared on the scale of its mean too: two roundings of a
  // near-zero spread differ by far more than 1e-9 of themselves.
  const double scale = std::isfinite(mine.mean) ? std::fabs(mine.mean) : 0.0;
  if (!Close(sent.mean, mine.mean, 0.0) || !Close(sent.err, mine.err, scale)) {
    return BadSummary(point, name,
                      absl::StrCat(ShortestDouble(sent.mean), " +- ", ShortestDouble(sent.err),
                                   " does not match the stored samples, which give ",
                                   ShortestDouble(mine.mean), " +- ", ShortestDouble(mine.err)));
  }
  return absl::OkStatus();
}

// n(s) of one point, against the samples stored there: as many arches in
// all as they found, each of 2 to N particles, no more particles in arches
// than the samples that measured arches had.
absl::Status CheckArchSizes(const sim::SweepSpec& spec, const sim::PointSummary& sent,
                            const StoredPoint& mine) {
  const int64_t particles = std::max(spec.particles, 0);
  const int64_t max_in_arches = int64_t{mine.summary.arches.n} * particles;
  int64_t arches = 0, in_arches = 0;
  for (const auto& [size, count] : sent.arch_sizes) {
    if (size < 2 || size > particles) {
      return BadSummary(sent.point, "arch_sizes",
                        absl::StrCat("size ", size, " is not in [2, ", particles, "]"));
    }
    // Each bound is checked before the sums grow, so nothing overflows.
    if (count < 0 || count > mine.arches - arches || count > (max_in_arches - in_arches) / size) {
      return BadSummary(sent.point, "arch_sizes",
                        absl::StrCat("count ", count, " of size ", size,
                                     " is negative or more than the stored samples found"));
    }
    arches += count;
    in_arches += count * size;
  }
  if (arches != mine.arches) {
    return BadSummary(sent.point, "arch_sizes",
                      absl::StrCat("counts ", arches, " arches in all; the stored samples found ",
                                   mine.arches));
  }
  return absl::OkStatus();
}

}  // namespace

bool IsMeasuredTap(const sim::SweepSpec& spec, int64_t tap) {
  const int64_t into_average = tap - spec.equilibrate;
  return into_average > 0 && into_average % spec.every == 0 &&
         into_average / spec.every <= sim::SamplesPerPoint(spec);
}

absl::Status CheckSample(const sim::SweepSpec& spec, absl::Span<const int> points,
                         const sim::Sample& s) {
  if (std::find(points.begin(), points.end(), s.point) == points.end()) {
    return BadSample(s, "point", "not a point of the task");
  }
  if (!IsMeasuredTap(spec, s.tap)) {
    return BadSample(
        s, "tap",
        absl::StrCat("not a measured tap of the point: one of ", spec.equilibrate + spec.every,
                     ", ", spec.equilibrate + 2 * spec.every, ", ... ",
                     spec.equilibrate + int64_t{spec.every} * sim::SamplesPerPoint(spec)));
  }
  // Model D sets Gamma and measures epsilon and A; models A-C set them, and
  // a sample carries the point's epsilon as it is.
  const sim::PointIntensity at = sim::PointAt(spec, s.point);
  const bool measured = std::isnan(at.epsilon);
  if (!measured && s.epsilon != at.epsilon) {
    return BadSample(s, "epsilon",
                     absl::StrCat("must be the point's, ", ShortestDouble(at.epsilon), ", got ",
                                  ShortestDouble(s.epsilon)));
  }
  const double n = std::max(spec.particles, 0);
  const double inf = std::numeric_limits<double>::infinity();
  const double top = kMaxHeightPerParticle * std::max(n, 1.0);
  TAPSIM_RETURN_IF_ERROR(InRange(s, "phi", s.phi, 0, 1, false));
  TAPSIM_RETURN_IF_ERROR(InRange(s, "phi_half", s.phi_half, 0, 1, false));
  TAPSIM_RETURN_IF_ERROR(InRange(s, "bed_height", s.bed_height, 0, top, false));
  TAPSIM_RETURN_IF_ERROR(InRange(s, "cm_height", s.cm_height, 0, top, false));
  if (measured) {
    TAPSIM_RETURN_IF_ERROR(InRange(s, "epsilon", s.epsilon, 0, inf, true));
  }
  // A measured A is the bed's highest centre of mass over its rest height:
  // positive, but not always above 1.
  TAPSIM_RETURN_IF_ERROR(InRange(s, "expansion", s.expansion, measured ? kMinMeasuredExpansion : 1,
                                 inf, measured));
  // NaN: a model without arches (or, for the mean size, none found). An arch
  // holds two particles or more, and no particle is in two.
  TAPSIM_RETURN_IF_ERROR(InRange(s, "arches", s.arches, 0, std::floor(n / 2), true));
  if (std::isfinite(s.arches) && s.arches != std::floor(s.arches)) {
    return BadSample(s, "arches",
                     absl::StrCat("must be a whole number, got ", ShortestDouble(s.arches)));
  }
  TAPSIM_RETURN_IF_ERROR(InRange(s, "mean_arch_size", s.mean_arch_size, 0, n, true));
  TAPSIM_RETURN_IF_ERROR(InRange(s, "in_arches", s.in_arches, 0, 1, true));
  if (s.deposition_sweeps < 0) {
    return BadSample(s, "deposition_sweeps",
                     absl::StrCat("must be >= 0, got ", s.deposition_sweeps));
  }
  return absl::OkStatus();
}

StoredPoint RecountPoint(const sim::SweepSpec& spec, int point,
                         const std::vector<sim::Sample>& stored) {
  std::vector<sim::Sample> measured;
  measured.reserve(stored.size());
  StoredPoint out;
  for (const sim::Sample& s : stored) {
    if (s.point != point || !IsMeasuredTap(spec, s.tap)) continue;
    measured.push_back(s);
    // Stored samples passed CheckSample: NaN or a whole number.
    if (!std::isnan(s.arches)) out.arches += static_cast<int64_t>(s.arches);
  }
  out.summary = sim::Summarize(spec, point, measured);
  return out;
}

absl::Status CheckSummary(const sim::SweepSpec& spec, const sim::PointSummary& sent,
                          const StoredPoint& stored) {
  const sim::PointSummary& mine = stored.summary;
  const int p = sent.point;
  const int want = sim::SamplesPerPoint(spec);
  if (mine.samples != want) {
    return BadSummary(p, "samples",
                      absl::StrCat("the point measures ", want, " samples and ", mine.samples,
                                   " are stored; send every sample before the summary"));
  }
  if (sent.samples != mine.samples || sent.capped_taps != mine.capped_taps) {
    return BadSummary(p, "samples",
                      absl::StrCat(sent.samples, " samples (", sent.capped_taps,
                                   " capped) do not match the stored ", mine.samples, " (",
                                   mine.capped_taps, " capped)"));
  }
  if (!Close(sent.expansion, mine.expansion, 0.0) || !Close(sent.gamma, mine.gamma, 0.0)) {
    return BadSummary(p, "expansion", "expansion and gamma must be the point's");
  }
  TAPSIM_RETURN_IF_ERROR(CheckEstimate(p, "epsilon", sent.epsilon, mine.epsilon));
  TAPSIM_RETURN_IF_ERROR(CheckEstimate(p, "phi", sent.phi, mine.phi));
  TAPSIM_RETURN_IF_ERROR(CheckEstimate(p, "phi_half", sent.phi_half, mine.phi_half));
  TAPSIM_RETURN_IF_ERROR(CheckEstimate(p, "arches", sent.arches, mine.arches));
  TAPSIM_RETURN_IF_ERROR(
      CheckEstimate(p, "mean_arch_size", sent.mean_arch_size, mine.mean_arch_size));
  TAPSIM_RETURN_IF_ERROR(CheckEstimate(p, "in_arches", sent.in_arches, mine.in_arches));
  return CheckArchSizes(spec, sent, stored);
}

}  // namespace tapsim::server
