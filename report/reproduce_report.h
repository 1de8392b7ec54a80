// The paper reproduced: from the results of the sweeps `tapsim reproduce`
// ran (one per model of the paper), the seven figures drawn as the paper
// draws them and the table of every number the paper quotes, each with our
// value, its error and a verdict. Pure: no files, no clocks, no server
// (reproduce_writer.h writes what this computes).
//
// Verdict rules, by the tolerance kind of paper_values.json (report.md
// states them too):
//   absolute          agree when |ours - paper| <= tolerance + 2 sigma(ours)
//   range             agree when every value lies in [low - 2 sigma, high + 2 sigma]
//   ordering          agree when the named model lies above the other(s) at
//                     every compared epsilon (D's measured epsilon is
//                     interpolated onto the others')
//   positive          agree when ours - 2 sigma > 0
//   same-point        agree when the two grid points are at most
//                     tolerance_points apart
//   different-point   agree when they are different grid points
// A row whose model was not run (reproduce --only) is n/a.
#ifndef TAPSIM_REPORT_REPRODUCE_REPORT_H_
#define TAPSIM_REPORT_REPRODUCE_REPORT_H_

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "report/paper_values.h"
#include "report/plot.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::report {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// How many standard errors of ours an absolute or range verdict allows
// beside the paper's tolerance.
inline constexpr double kVerdictSigmas = 2;
// How many combined standard errors both ends of phi(epsilon) must stand
// above its minimum for the "minimum, then a rise" shape
// (reproduce/check-shape.awk uses the same 3).
inline constexpr double kShapeSigmas = 3;

// One intensity point of a model's sweep, as the report needs it.
struct ReproducePoint {
  double epsilon = kNaN, epsilon_err = 0;  // set, or measured (model D)
  double gamma = kNaN;                     // model D
  // The expansion A: set (models A-C), or for model D the mean and the
  // standard deviation of the measured A over the averaging taps.
  double expansion = kNaN, expansion_sd = 0;
  double phi = kNaN, phi_err = 0, phi_half = kNaN, phi_half_err = 0;
  double arches = kNaN, arches_err = 0, mean_arch_size = kNaN, mean_arch_size_err = 0;
};

// Where a model's numbers come from.
struct RunProvenance {
  std::string run;  // "runs/12"
  std::string spec_hash, code_version, state;
  int64_t seed = 0;
  double wall_seconds = kNaN;  // finish - start; NaN while unfinished
};

// One model of the paper ("A", "B", "C2", "C3", "D") as it was run.
struct ModelResult {
  std::string model, preset;
  sim::SweepSpec spec;  // the run's spec: the bed for captions, D's contact law for e_n
  std::vector<ReproducePoint> points;  // by increasing epsilon (D: by Gamma)
  RunProvenance run;
  std::vector<std::string> figures;  // "fig2", ...
};

struct ReproduceInput {
  std::string name, scale, created, code_version, server;
  std::vector<ModelResult> models;
};

// A row of the quoted-numbers table. paper, ours and error are display
// strings; why says how ours was computed and, for disagree, by how much.
struct QuotedRow {
  std::string id, figure, what, paper, ours, error, verdict, why;
};

struct ReportFigure {
  std::string id;       // "fig1"
  std::string caption;  // the paper's caption, then our model(s) and size(s)
  Figure figure;
};

// ---- The maths (exposed for tests) -------------------------------------------

// Index of the smallest (largest) finite value; -1 when there is none.
int MinimumIndex(const std::vector<double>& y);
int MaximumIndex(const std::vector<double>& y);

// y = slope x through the origin by least squares; err is the slope's
// standard error from the residuals (NaN with fewer than 2 points).
struct SlopeFit {
  double slope = kNaN, err = kNaN;
  int points = 0;
};
SlopeFit FitSlopeThroughOrigin(const std::vector<double>& x, const std::vector<double>& y);

// phi(epsilon) falls to a minimum inside the range and rises again: both
// ends above the minimum by more than kShapeSigmas combined errors.
struct ShapeCheck {
  int minimum = -1;  // index of the smallest y
  bool interior = false, falls = false, rises = false;
  bool ok() const { return interior && falls && rises; }
};
ShapeCheck CheckMinimumThenRise(const std::vector<double>& y, const std::vector<double>& err);

// "agree" when |ours - paper| <= tolerance + kVerdictSigmas * sigma,
// "disagree" otherwise, "n/a" when ours is not finite.
std::string AbsoluteVerdict(double ours, double sigma, double paper, double tolerance);

// Linear interpolation of (x, y) (x increasing) at `at`; NaN outside [x0, xn].
double Interpolate(const std::vector<double>& x, const std::vector<double>& y, double at);

// Model D's e_n from a head-on two-disk collision with the contact law of
// `spec` (sim/models/granular_dynamics/restitution.h).
absl::StatusOr<double> ModelDRestitution(const sim::SweepSpec& spec);

// ---- The report --------------------------------------------------------------

// The model named `model` ("B"), or nullptr when it was not run.
const ModelResult* FindModel(const ReproduceInput& input, const std::string& model);

// Every quoted entry of `paper`, in its order, with ours and a verdict.
std::vector<QuotedRow> QuotedRows(const PaperValues& paper, const ReproduceInput& input);

// Each figure of `paper` whose models were run (at least one series), as
// the paper draws it: its axes, series and markers; fig1 with the paper's
// fit and ours.
std::vector<ReportFigure> ReportFigures(const PaperValues& paper, const ReproduceInput& input);

// "500 disks, W = 13.4 d, walls": a model's bed, for captions.
std::string DescribeBed(const sim::SweepSpec& spec);

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_REPRODUCE_REPORT_H_
