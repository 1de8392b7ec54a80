// Text forms of sweep results: the contract CSVs of DESIGN.md, a table for
// people, JSON for scripts, and the standard phi(epsilon) figure.
//
// CSV numbers are shortest round-trip decimals, so the same samples always
// give byte-identical files; a value a model does not have (arches of model
// C, gamma of models A-C) is an empty field in CSV and null in JSON.
#ifndef TAPSIM_REPORT_RESULTS_FORMAT_H_
#define TAPSIM_REPORT_RESULTS_FORMAT_H_

#include <string>
#include <vector>

#include "report/plot.h"
#include "proto/tapsim/v1/sweep.pb.h"
#include "sim/sweep/sample.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::report {

// The header rows of the two CSVs (further columns follow the contract's).
extern const char kSummaryCsvHeader[];
extern const char kSamplesCsvHeader[];

std::string SummaryCsv(const std::vector<sim::PointSummary>& points);
std::string SamplesCsv(const std::vector<sim::Sample>& samples);
// Aligned columns: point, epsilon, A, phi +- err, phi_half +- err, samples
// (and arches where the model has them).
// An error that too few taps carry reads "n/a"; "blocks" is that of phi's
// blocking error, with "?" where it has not converged (a note says so).
std::string SummaryTable(const sim::SweepSpec& spec, const std::vector<sim::PointSummary>& points);
// One line per point whose phi error is n/a (too few measured taps) or not
// converged, for stderr and the run's messages; empty when every error holds.
std::vector<std::string> PrecisionWarnings(const std::vector<sim::PointSummary>& points);
// {"spec": {...}, "points": [...], "samples": [...]} (samples only if given),
// on one line. "spec" is SpecJson's: the spec in protobuf's JSON mapping, so
// it reads back with `--spec` (after extracting it: `jq .spec`). Points and
// samples have the CSV columns as keys and null for missing values.
std::string ResultsJson(const tapsim::v1::SweepSpec& spec,
                        const std::vector<sim::PointSummary>& points,
                        const std::vector<sim::Sample>* samples);
// The same with wire::ToProto(spec) (label and tags empty).
std::string ResultsJson(const sim::SweepSpec& spec, const std::vector<sim::PointSummary>& points,
                        const std::vector<sim::Sample>* samples);
// tapsim.v1.SweepSpec in protobuf's JSON mapping, compact, every field present
// (lowerCamelCase names, enums by name, the seed as a string); what
// wire::SpecToJson writes, without the whitespace.
std::string SpecJson(const tapsim::v1::SweepSpec& spec);
std::string SpecJson(const sim::SweepSpec& spec);

// Where a figure's results come from, for its title.
struct FigureSource {
  std::string run;    // "runs/12"; empty: not stored (a spec alone)
  std::string label;  // the run's label, may be empty
};

// The one title of every results figure (`tapsim plot`, `run --plot`,
// `results --plot`, REST's plot): run and label, then the bed, lengths in
// particle diameters d:
//   runs/12 "C2 small": model C, 300 disks, W = 12.39 d, walls
//   model A, 1000 spheres, W x D = 7 x 7 d, periodic, annealing (from paper-A)
std::string FigureTitle(const sim::SweepSpec& spec, const FigureSource& source);

// phi and phi_half against epsilon with error bars; with arches, two more
// panels (number of arches, mean arch size). Titled by FigureTitle; the
// caption says what the error bars are.
Figure ResultsFigure(const sim::SweepSpec& spec, const std::vector<sim::PointSummary>& points,
                     const FigureSource& source = {});

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_RESULTS_FORMAT_H_
