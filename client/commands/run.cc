#include "client/commands/run.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/local_runner.h"
#include "client/output/plot.h"
#include "client/output/progress.h"
#include "client/output/results_format.h"
#include "sim/models/model_params.h"

namespace tapsim::client {
namespace {

std::atomic<bool> g_interrupted{false};
void OnSignal(int) { g_interrupted = true; }

int BadInput(absl::string_view message) {
  absl::FPrintF(stderr, "tapsim run: %s\n", message);
  return kExitBadInput;
}

absl::Status WriteFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return absl::PermissionDeniedError(absl::StrCat("cannot open ", path, " for writing"));
  f << text;
  f.close();
  if (!f) return absl::DataLossError(absl::StrCat("could not write ", path));
  return absl::OkStatus();
}

std::string Describe(const sim::SweepSpec& s, int workers) {
  int64_t taps = 0;
  for (int t = 0; t < sim::TaskCount(s); ++t) taps += sim::TapsPerTask(s, t);
  return absl::StrFormat(
      "model %s, %d %s, W=%g%s %s, %d points x (%d + %d) taps, %s protocol, seed %d, %d worker%s; "
      "%d taps in all",
      sim::ModelName(s.model), s.particles, s.container.dim == 2 ? "disks" : "spheres",
      s.container.width, s.container.dim == 3 ? absl::StrFormat(" D=%g", s.container.depth) : "",
      sim::BoundaryName(s.container.boundary), sim::PointCount(s), s.equilibrate, s.average,
      sim::ProtocolName(s.protocol), s.seed, workers, workers == 1 ? "" : "s", taps);
}

}  // namespace

int RunCommand(const RunOptions& o) {
  if (o.format != "table" && o.format != "csv" && o.format != "json") {
    return BadInput(absl::StrCat("--format: '", o.format, "' is not one of table, csv, json"));
  }
  if (o.workers < 0 || o.workers > 4096)
    return BadInput("--workers: must be between 0 (one per core) and 4096");
  if (!o.plot.empty()) {
    const std::string ext = o.plot.size() >= 4 ? o.plot.substr(o.plot.size() - 4) : "";
    if (ext != ".png" && ext != ".svg" && ext != ".PNG" && ext != ".SVG") {
      return BadInput(absl::StrCat("--plot: '", o.plot, "' must end in .png or .svg"));
    }
  }
  auto spec = BuildSpec(o.spec);
  if (!spec.ok()) return BadInput(spec.status().message());
  if (!sim::ModelAvailable(spec->model)) {
    absl::FPrintF(stderr, "tapsim run: model %s is not available in this build yet (model C is)\n",
                  sim::ModelName(spec->model));
    return kExitFailure;
  }
  const int workers = o.workers > 0 ? o.workers : std::max(1u, std::thread::hardware_concurrency());
  int64_t taps = 0;
  for (int t = 0; t < sim::TaskCount(*spec); ++t) taps += sim::TapsPerTask(*spec, t);
  if (!o.quiet) absl::FPrintF(stderr, "tapsim run: %s\n", Describe(*spec, workers));

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  Progress progress(taps, "taps", stderr, isatty(STDERR_FILENO) != 0, !o.quiet);
  auto results = RunSweepLocally(
      *spec, workers, [&] { progress.Advance(); }, &g_interrupted);
  progress.Finish();
  if (!results.ok()) {
    absl::FPrintF(stderr, "tapsim run: %s\n", results.status().ToString());
    return kExitFailure;
  }

  std::string formatted;
  if (o.format == "csv") {
    formatted = o.samples ? SamplesCsv(results->samples) : SummaryCsv(results->points);
  } else if (o.format == "json") {
    formatted = ResultsJson(*spec, results->points, o.samples ? &results->samples : nullptr);
  } else {
    formatted = o.samples ? SamplesCsv(results->samples) : SummaryTable(*spec, results->points);
  }
  if (o.out.empty()) {
    std::fputs(formatted.c_str(), stdout);
  } else {
    if (absl::Status st = WriteFile(o.out, formatted); !st.ok()) {
      absl::FPrintF(stderr, "tapsim run: --out: %s\n", st.message());
      return kExitFailure;
    }
    std::fputs(SummaryTable(*spec, results->points).c_str(), stdout);
    if (!o.quiet) absl::FPrintF(stderr, "tapsim run: wrote %s\n", o.out);
  }
  if (!o.plot.empty()) {
    if (absl::Status st = WriteFigure(ResultsFigure(*spec, results->points), o.plot); !st.ok()) {
      absl::FPrintF(stderr, "tapsim run: --plot: %s\n", st.message());
      return kExitFailure;
    }
    if (!o.quiet) absl::FPrintF(stderr, "tapsim run: wrote plot %s\n", o.plot);
  }
  int capped = 0;
  for (const auto& p : results->points) capped += p.capped_taps;
  if (capped > 0) {
    absl::FPrintF(
        stderr, "tapsim run: warning: %d measured taps hit the deposition sweep cap (max_sweeps)\n",
        capped);
  }
  return kExitOk;
}

}  // namespace tapsim::client
