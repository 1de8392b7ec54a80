// `tapsim results RUN`: a run's point summaries (or, with --samples, every
// measured tap) from the server, in the same forms as `tapsim run` prints:
// the contract CSVs of DESIGN.md (byte-identical for the same data), a
// table, or JSON.
//
//   $ tapsim results 12 --format csv > phi.csv
//   $ tapsim results 12 --samples --point 3 --format csv --out taps.csv
//
// FetchResults and PrintResults are the pieces `tapsim run` shares.
#ifndef TAPSIM_CLIENT_COMMANDS_RESULTS_H_
#define TAPSIM_CLIENT_COMMANDS_RESULTS_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "sim/sweep/sample.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::client {

struct FetchedResults {
  tapsim::v1::Run run;                    // as of the first page
  sim::SweepSpec spec;                    // wire::FromProto(run.spec())
  std::vector<sim::PointSummary> points;  // finished points, by point
  std::vector<sim::Sample> samples;       // by (point, tap); empty unless asked for
};

// GetResults, following next_page_token until the last page (each call with
// a deadline). `point`: one intensity point only. `page_size` 0: the
// server's default. Errors: the server's status; UNKNOWN when the run's spec
// does not convert or the server repeats a page token.
absl::StatusOr<FetchedResults> FetchResults(tapsim::v1::TapSim::StubInterface& stub,
                                            const std::string& run_name, bool samples,
                                            std::optional<int> point, const CallOptions& call,
                                            int page_size = 0);

struct ResultsOutput {
  std::string format = "table";  // table | csv | json
  bool samples = false;          // per-tap rows instead of per-point summaries
  std::string out;               // write the results here; the table still goes to stdout
  std::string plot;              // also draw ResultsFigure into this .png/.svg/.pdf
  bool quiet = false;            // no messages on stderr (warnings included)
  std::string plot_size;         // "WxH" of that figure (report::ApplyFigureSize); empty: default
  double plot_dpi = 96;          // its PNG resolution
};

// --plot-size and --plot-dpi, checked before anything runs.
absl::Status CheckPlotShape(const std::string& size, double dpi);

// The formatted results as `format` asks: SummaryCsv/SamplesCsv (csv),
// ResultsJson with the run's own spec (json), SummaryTable or, with
// samples, SamplesCsv (table).
std::string FormatResults(const FetchedResults& results, const ResultsOutput& output);

// Prints (or writes) the results, draws the plot, and warns on stderr about
// partial results (a run not SUCCEEDED) and capped taps. Messages start with
// "tapsim COMMAND: ". Returns the exit status (1 if a file cannot be written).
int PrintResults(const FetchedResults& results, const ResultsOutput& output,
                 absl::string_view command);

// INVALID_ARGUMENT unless `path` ends in .png or .svg (any case); names `option`.
absl::Status CheckFigurePath(const std::string& path, absl::string_view option);
// OK when a file could be written at `path` now (its directory exists and
// is writable, or the file exists and is): checked before a simulation
// starts, so a bad --out or --plot is exit 2 with nothing submitted.
absl::Status CheckWritablePath(const std::string& path, absl::string_view option);

struct ResultsOptions {
  std::string run;
  std::optional<int> point;
  ResultsOutput output;
  CallOptions call;
};

int ResultsCommand(const ResultsOptions& options);
int ResultsCommand(const ResultsOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_RESULTS_H_
