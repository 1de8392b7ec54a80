#include "client/commands/reproduce.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/commands/embedded_server.h"
#include "client/commands/reproduce_plan.h"
#include "client/commands/results.h"
#include "client/commands/run.h"
#include "client/commands/status.h"
#include "client/commands/submit.h"
#include "client/output/progress.h"
#include "client/output/run_format.h"
#include "report/paper_values.h"
#include "report/reproduce_report.h"
#include "report/reproduce_writer.h"
#include "wire/result_convert.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

std::atomic<bool> g_interrupted{false};
void OnSignal(int) { g_interrupted = true; }

void Say(const ReproduceOptions& o, const std::string& text) {
  if (!o.quiet) absl::FPrintF(stderr, "tapsim reproduce: %s\n", text);
}

int Fail(const std::string& text) {
  absl::FPrintF(stderr, "tapsim reproduce: %s\n", text);
  return kExitFailure;
}

// Everything checked before anything is submitted.
absl::Status CheckOptions(const ReproduceOptions& o) {
  if (absl::Status st = CheckFormat(o.format); !st.ok()) return st;
  if (o.workers < 0 || o.workers > 4096) {
    return absl::InvalidArgumentError("--workers: must be between 0 (one per core) and 4096");
  }
  if (o.remote) return CheckCallOptions(o.call);
  if (o.db.empty()) return absl::InvalidArgumentError("--db: give a file");
  return absl::OkStatus();
}

// The report's folder, created now: a bad --out is bad input.
absl::Status MakeOutDir(const std::string& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) {
    return absl::InvalidArgumentError(absl::StrCat("--out: '", dir, "' exists and is no folder"));
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return absl::InvalidArgumentError(
        absl::StrCat("--out: cannot create the folder '", dir, "': ", ec.message()));
  }
  if (access(dir.c_str(), W_OK) != 0) {
    return absl::InvalidArgumentError(absl::StrCat("--out: '", dir, "' is not writable"));
  }
  return absl::OkStatus();
}

struct Submitted {
  const PlannedRun* plan;
  v1::Run run;
};

// Follows every run to its end with one progress bar over all their taps.
// UNKNOWN on Ctrl-C (g_interrupted set), the server's error otherwise.
absl::Status FollowAll(v1::TapSim::StubInterface& stub, std::vector<Submitted>& runs,
                       const CallOptions& call, bool quiet) {
  int64_t total = 0, done = 0;
  for (const Submitted& s : runs) {
    total += s.run.taps_total();
    done += s.run.taps_done();
  }
  const bool tty = isatty(STDERR_FILENO) != 0;
  // The bar counts what is left, so its rate and ETA are this call's own.
  if (!quiet && done > 0 && done < total) {
    absl::FPrintF(stderr, "tapsim reproduce: %d of %d taps done before; continuing\n", done, total);
  }
  const int64_t before = done;
  // Nothing left to run (every run reused, finished): no bar.
  Progress progress(std::max<int64_t>(total - before, 1), "taps", stderr, tty,
                    !quiet && done < total);
  while (true) {
    bool all_final = true;
    int64_t now_done = 0;
    for (Submitted& s : runs) {
      if (!IsFinal(s.run.state())) {
        absl::StatusOr<v1::Run> fresh = GetRun(stub, s.run.name(), call);
        if (!fresh.ok()) return fresh.status();
        s.run = *std::move(fresh);
      }
      all_final = all_final && IsFinal(s.run.state());
      now_done += s.run.state() == v1::Run::SUCCEEDED ? s.run.taps_total() : s.run.taps_done();
    }
    if (now_done > done) progress.Advance(now_done - done);
    done = std::max(done, now_done);
    if (all_final) break;
    for (int i = 0; i < 10 && !g_interrupted; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (g_interrupted) return absl::CancelledError("interrupted");
  }
  progress.Finish();
  return absl::OkStatus();
}

double WallSeconds(const v1::Run& run) {
  if (!run.has_start_time() || !run.has_finish_time()) return report::kNaN;
  return absl::ToDoubleSeconds(wire::FromProtoTime(run.finish_time()) -
                               wire::FromProtoTime(run.start_time()));
}

// A point's A over its measured taps (model D measures it): mean and SD.
void ExpansionOfSamples(const std::vector<sim::Sample>& samples,
                        std::map<int, report::ReproducePoint>& points) {
  std::map<int, std::vector<double>> by_point;
  for (const sim::Sample& s : samples) {
    if (std::isfinite(s.expansion)) by_point[s.point].push_back(s.expansion);
  }
  for (auto& [point, values] : by_point) {
    double sum = 0;
    for (double v : values) sum += v;
    const double mean = sum / values.size();
    double ss = 0;
    for (double v : values) ss += (v - mean) * (v - mean);
    points[point].expansion = mean;
    points[point].expansion_sd = values.size() > 1 ? std::sqrt(ss / (values.size() - 1)) : 0;
  }
}

report::ModelResult ToModelResult(const PlannedRun& plan, const FetchedResults& r) {
  report::ModelResult m;
  m.model = plan.model;
  m.preset = plan.preset;
  m.spec = r.spec;
  m.figures = plan.figures;
  m.run.run = r.run.name();
  m.run.spec_hash = r.run.spec_hash();
  m.run.code_version = r.run.code_version();
  m.run.state = v1::Run::State_Name(r.run.state());
  m.run.seed = static_cast<int64_t>(r.spec.seed);
  m.run.wall_seconds = WallSeconds(r.run);
  std::map<int, report::ReproducePoint> points;
  for (const sim::PointSummary& s : r.points) {
    report::ReproducePoint& p = points[s.point];
    p.epsilon = s.epsilon.mean;
    p.epsilon_err = s.epsilon.err;
    p.gamma = s.gamma;
    p.expansion = s.expansion;
    p.phi = s.phi.mean;
    p.phi_err = s.phi.err;
    p.phi_half = s.phi_half.mean;
    p.phi_half_err = s.phi_half.err;
    p.arches = s.arches.mean;
    p.arches_err = s.arches.err;
    p.mean_arch_size = s.mean_arch_size.mean;
    p.mean_arch_size_err = s.mean_arch_size.err;
  }
  if (r.spec.model == sim::ModelKind::kD) ExpansionOfSamples(r.samples, points);
  for (auto& [index, p] : points) m.points.push_back(p);
  const bool by_gamma = r.spec.model == sim::ModelKind::kD;
  std::stable_sort(m.points.begin(), m.points.end(), [by_gamma](const auto& a, const auto& b) {
    return by_gamma ? a.gamma < b.gamma : a.epsilon < b.epsilon;
  });
  return m;
}

std::string RowsTable(const std::vector<report::QuotedRow>& rows, const std::string& format) {
  std::string out;
  if (format == "csv") {
    out = "id,figure,paper,ours,error,verdict,why\n";
    for (const auto& r : rows) {
      absl::StrAppend(&out, CsvField(r.id), ",", r.figure, ",", CsvField(r.paper), ",",
                      CsvField(r.ours), ",", CsvField(r.error), ",", r.verdict, ",",
                      CsvField(r.why), "\n");
    }
    return out;
  }
  size_t w_id = 2, w_paper = 5, w_ours = 4, w_err = 5;
  for (const auto& r : rows) {
    w_id = std::max(w_id, r.id.size());
    w_paper = std::max(w_paper, r.paper.size());
    w_ours = std::max(w_ours, std::min<size_t>(r.ours.size(), 40));
    w_err = std::max(w_err, std::min<size_t>(r.error.size(), 24));
  }
  auto line = [&](const std::string& a, const std::string& f, const std::string& b,
                  const std::string& c, const std::string& d, const std::string& e) {
    absl::StrAppend(&out, absl::StrFormat("%-*s  %-6s  %-*s  %-*s  %-*s  %s\n", w_id, a, f, w_paper,
                                          b, w_ours, c, w_err, d, e));
  };
  line("id", "figure", "paper", "ours", "error", "verdict");
  for (const auto& r : rows) line(r.id, r.figure, r.paper, r.ours, r.error, r.verdict);
  return out;
}

// Submits the plan, follows it, fetches and writes the report.
int Reproduce(const ReproduceOptions& o, const std::vector<PlannedRun>& plan,
              const std::vector<v1::SweepSpec>& specs, const std::string& out,
              const std::string& name, v1::TapSim::StubInterface& stub, const CallOptions& call,
              const report::PaperValues& paper, const std::vector<std::string>& only) {
  std::vector<Submitted> runs;
  int fresh = 0;
  for (size_t i = 0; i < plan.size(); ++i) {
    auto response = SubmitSpec(stub, specs[i], call, /*force=*/false, "");
    if (!response.ok()) return ReportError("reproduce", response.status(), call);
    if (!response->existing()) ++fresh;
    Say(o, absl::StrCat("model ", plan[i].model, ": ",
                        response->existing() ? "reusing " : "submitted ", response->run().name(),
                        " (", v1::Run::State_Name(response->run().state()), ")"));
    runs.push_back({&plan[i], response->run()});
  }
  Say(o, absl::StrCat(fresh, " new run", fresh == 1 ? "" : "s", ", ", runs.size() - fresh,
                      " reused, on ", call.server));
  if (absl::Status st = FollowAll(stub, runs, call, o.quiet); !st.ok()) {
    if (g_interrupted) return kExitInterrupted;
    return ReportError("reproduce", st, call);
  }
  report::ReproduceInput input;
  input.name = name;
  input.scale = o.scale;
  input.created = absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", absl::Now(), absl::UTCTimeZone());
  input.server = o.remote ? o.call.server : "embedded";
  std::vector<std::string> failed;
  for (const Submitted& s : runs) {
    if (s.run.state() != v1::Run::SUCCEEDED) {
      failed.push_back(absl::StrCat(s.run.name(), " (model ", s.plan->model, ") ",
                                    v1::Run::State_Name(s.run.state()),
                                    s.run.error().empty() ? "" : ": " + s.run.error()));
      continue;
    }
    const bool samples = s.plan->model == "D";  // A is measured per tap
    auto results = FetchResults(stub, s.run.name(), samples, std::nullopt, call);
    if (!results.ok()) return ReportError("reproduce", results.status(), call);
    if (input.code_version.empty()) input.code_version = s.run.code_version();
    input.models.push_back(ToModelResult(*s.plan, *results));
  }
  if (!failed.empty()) {
    return Fail(absl::StrCat("no report: ", absl::StrJoin(failed, "; "),
                             " (tapsim retry RUN, then the same command again)"));
  }
  report::PaperValues shown = paper;
  if (!only.empty()) {
    std::erase_if(shown.figures, [&](const report::PaperFigure& f) {
      return std::find(only.begin(), only.end(), f.id) == only.end();
    });
  }
  const report::ReproduceReport rep = report::BuildReproduceReport(shown, std::move(input));
  if (absl::Status st = report::WriteReproduceReport(out, shown, rep); !st.ok()) {
    return Fail(std::string(st.message()));
  }
  int agree = 0, disagree = 0;
  for (const auto& r : rep.rows) {
    agree += r.verdict == "agree";
    disagree += r.verdict == "disagree";
  }
  std::fputs(
      o.format == "json" ? report::ReportJson(rep).c_str() : RowsTable(rep.rows, o.format).c_str(),
      stdout);
  Say(o, absl::StrCat("wrote ", out, "/index.html, report.md, report.json and ", rep.figures.size(),
                      " figures (png, svg, pdf); ", rep.rows.size(), " quoted numbers: ", agree,
                      " agree, ", disagree, " disagree, ", rep.rows.size() - agree - disagree,
                      " n/a"));
  return kExitOk;
}

}  // namespace

int ReproduceCommand(const ReproduceOptions& o) {
  if (absl::Status st = CheckOptions(o); !st.ok()) return ReportBadInput("reproduce", st.message());
  const std::string out = o.out.empty() ? absl::StrCat("reproduce-", o.scale) : o.out;
  const std::string name = o.name.empty() ? ReportNameFromOut(out) : o.name;
  auto plan = PlanReproduce(o.scale, name, o.seed, o.only);
  if (!plan.ok()) return ReportBadInput("reproduce", plan.status().message());
  auto only = ParseOnlyFigures(o.only);
  if (!only.ok()) return ReportBadInput("reproduce", only.status().message());
  std::vector<v1::SweepSpec> specs;
  for (const PlannedRun& p : *plan) {
    auto proto = BuildSpecProto(p.flags);
    if (!proto.ok()) {
      return ReportBadInput("reproduce",
                            absl::StrCat("model ", p.model, ": ", proto.status().message()));
    }
    specs.push_back(*std::move(proto));
  }
  if (absl::Status st = MakeOutDir(out); !st.ok()) {
    return ReportBadInput("reproduce", st.message());
  }
  absl::StatusOr<report::PaperValues> paper = report::EmbeddedPaperValues();
  if (!paper.ok()) return Fail(std::string(paper.status().message()));

  g_interrupted = false;
  auto previous_int = std::signal(SIGINT, OnSignal);
  auto previous_term = std::signal(SIGTERM, OnSignal);
  int code;
  if (o.remote) {
    auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
    code = Reproduce(o, *plan, specs, out, name, *stub, o.call, *paper, *only);
    if (code == kExitInterrupted) {
      Say(o, absl::StrCat("interrupted; the runs go on on ", o.call.server,
                          ": the same command again picks them up"));
    }
  } else {
    const int workers = EmbeddedWorkerCount(o.workers);
    Say(o, absl::StrCat("scale ", o.scale, ", ", plan->size(), " sweeps, ", workers, " worker slot",
                        workers == 1 ? "" : "s", ", database ", o.db));
    absl::StatusOr<EmbeddedServer> embedded = StartEmbeddedServer(o.db, workers);
    if (!embedded.ok()) {
      code = Fail(std::string(embedded.status().message()));
    } else {
      code = Reproduce(o, *plan, specs, out, name, *embedded->stub, embedded->call, *paper, *only);
      // The workers checkpoint and hand their tasks back before the server stops.
      embedded->server->Shutdown();
      if (code == kExitInterrupted) {
        Say(o, absl::StrCat("interrupted; the runs are kept in ", o.db,
                            ": the same command again continues them from their checkpoints"));
      }
    }
  }
  std::signal(SIGINT, previous_int);
  std::signal(SIGTERM, previous_term);
  return code;
}

}  // namespace tapsim::client
