#include "client/commands/run.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/commands/embedded_server.h"
#include "client/commands/packing.h"
#include "client/commands/results.h"
#include "client/commands/submit.h"
#include "client/commands/watch.h"
#include "client/rpc.h"
#include "wire/spec_convert.h"
#include "sim/models/model_params.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

std::atomic<bool> g_interrupted{false};
void OnSignal(int) { g_interrupted = true; }

int BadInput(absl::string_view message) {
  absl::FPrintF(stderr, "tapsim run: %s\n", message);
  return kExitBadInput;
}

std::string Describe(const sim::SweepSpec& s, int workers, const std::string& db) {
  int64_t taps = 0;
  for (int t = 0; t < sim::TaskCount(s); ++t) taps += sim::TapsPerTask(s, t);
  return absl::StrFormat(
      "model %s, %d %s, W=%g%s %s, %d point%s x (%d + %d) taps, measured every %d (%d a point), "
      "%s protocol, seed %d, %d worker%s; %d taps in all; database %s",
      sim::ModelName(s.model), s.particles, s.container.dim == 2 ? "disks" : "spheres",
      s.container.width, s.container.dim == 3 ? absl::StrFormat(" D=%g", s.container.depth) : "",
      sim::BoundaryName(s.container.boundary), sim::PointCount(s),
      sim::PointCount(s) == 1 ? "" : "s", s.equilibrate, s.average, s.every,
      sim::SamplesPerPoint(s), sim::ProtocolName(s.protocol), s.seed, workers,
      workers == 1 ? "" : "s", taps, db);
}

absl::Status CheckOptions(const RunOptions& o) {
  if (absl::Status st = CheckFormat(o.format); !st.ok()) return st;
  if (o.workers < 0 || o.workers > 4096) {
    return absl::InvalidArgumentError("--workers: must be between 0 (one per core) and 4096");
  }
  if (o.db.empty()) return absl::InvalidArgumentError("--db: give a file (or :memory:)");
  if (absl::Status st = CheckWritablePath(o.out, "--out"); !st.ok()) return st;
  if (absl::Status st = CheckPlotShape(o.plot_size, o.plot_dpi); !st.ok()) return st;
  if (!o.plot.empty()) return CheckFigurePath(o.plot, "--plot");
  return absl::OkStatus();
}

// Watches the run to its end, or to Ctrl-C (CANCELLED).
absl::StatusOr<v1::Run> Follow(v1::TapSim::StubInterface& stub, const v1::Run& run,
                               const CallOptions& call, bool quiet, bool prints_table) {
  WatchViewOptions view = TerminalWatchView(call, quiet);
  view.interrupted = &g_interrupted;
  // The table comes once: printed after the run, not also in the last frame.
  view.points_when_final = !prints_table;
  return WatchUntilDone(stub, run.name(), view);
}

// --packings DIR: every point's final packing as DIR/point-K.xyz.
int WriteRunPackings(v1::TapSim::StubInterface& stub, const std::string& run,
                     const RunOptions& o, const CallOptions& call) {
  auto written = WritePackings(stub, run, o.packings, {}, call);
  if (!written.ok()) {
    absl::FPrintF(stderr, "tapsim run: --packings: %s\n", ErrorMessage(written.status(), call));
    return kExitFailure;
  }
  if (!written->missing.empty()) {
    absl::FPrintF(stderr,
                  "tapsim run: --packings: %s has no packing of point%s %s (run before packings "
                  "were kept? --force runs it anew)\n",
                  run, written->missing.size() == 1 ? "" : "s",
                  absl::StrJoin(written->missing, ", "));
    return kExitFailure;
  }
  if (!o.quiet && !written->paths.empty()) {
    absl::FPrintF(stderr, "tapsim run: wrote %d packing%s into %s (%s ... %s)\n",
                  written->paths.size(), written->paths.size() == 1 ? "" : "s", o.packings,
                  written->paths.front(), written->paths.back());
  }
  return kExitOk;
}

}  // namespace

int RunCommand(const RunOptions& o) {
  if (absl::Status st = CheckOptions(o); !st.ok()) return BadInput(st.message());
  auto proto = BuildSpecProto(o.spec);
  if (!proto.ok()) return BadInput(proto.status().message());
  auto submitted = wire::SubmittedFromProto(*proto);
  if (!submitted.ok()) return BadInput(submitted.status().message());
  const sim::SweepSpec& spec = submitted->spec;
  if (!sim::ModelAvailable(spec.model)) {
    absl::FPrintF(stderr, "tapsim run: model %s is not available in this build yet\n",
                  sim::ModelName(spec.model));
    return kExitFailure;
  }
  const int workers = EmbeddedWorkerCount(o.workers);
  if (!o.quiet) absl::FPrintF(stderr, "tapsim run: %s\n", Describe(spec, workers, o.db));

  absl::StatusOr<EmbeddedServer> embedded = StartEmbeddedServer(o.db, workers);
  if (!embedded.ok()) {
    absl::FPrintF(stderr, "tapsim run: %s\n", embedded.status().message());
    return kExitFailure;
  }
  std::unique_ptr<server::TapsimServer>& server = embedded->server;
  v1::TapSim::Stub* stub = embedded->stub.get();
  const CallOptions& call = embedded->call;

  auto response = SubmitSpec(*stub, *proto, call, o.force, "");
  if (!response.ok()) return ReportError("run", response.status(), call);
  const v1::Run& run = response->run();
  if (response->existing() && !o.quiet) {
    absl::FPrintF(stderr,
                  "tapsim run: %s in %s already has this spec (%s); %s (--force runs it anew)\n",
                  run.name(), o.db, v1::Run::State_Name(run.state()),
                  run.state() == v1::Run::SUCCEEDED ? "showing its results" : "continuing it");
  }

  g_interrupted = false;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const bool prints_table = o.format == "table" && !o.samples;
  absl::StatusOr<v1::Run> final_run = Follow(*stub, run, call, o.quiet, prints_table);
  if (!final_run.ok() && g_interrupted) {
    // The workers checkpoint and hand their tasks back before the server stops.
    server->Shutdown();
    absl::FPrintF(stderr,
                  "tapsim run: interrupted; %s is kept in %s: run the same command again to "
                  "continue it from its checkpoints\n",
                  run.name(), o.db);
    return kExitInterrupted;
  }
  if (!final_run.ok()) return ReportError("run", final_run.status(), call);
  if (int code = FinalRunExitCode(*final_run, "run"); code != kExitOk) return code;

  auto results = FetchResults(*stub, run.name(), o.samples, std::nullopt, call);
  if (!results.ok()) return ReportError("run", results.status(), call);
  const ResultsOutput output{o.format, o.samples, o.out, o.plot, o.quiet, o.plot_size, o.plot_dpi};
  int code = PrintResults(*results, output, "run");
  if (!o.packings.empty()) code = std::max(code, WriteRunPackings(*stub, run.name(), o, call));
  server->Shutdown();
  return code;
}

}  // namespace tapsim::client
