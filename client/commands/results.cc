#include "client/commands/results.h"

#include <algorithm>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "report/cairo_file.h"
#include "report/plot.h"
#include "report/results_format.h"
#include "client/output/run_format.h"
#include "report/text_file.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/json.h"
#include "wire/status_mapping.h"
#include "util/text.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

// Called on every page: summaries come with each, samples are appended.
absl::Status TakePage(v1::GetResultsResponse& page, bool first, FetchedResults& out) {
  if (first) {
    out.run = page.run();
    auto spec = wire::FromProto(out.run.spec());
    if (!spec.ok()) {
      return absl::UnknownError(absl::StrCat(
          out.run.name(), " has a spec this client cannot read (", spec.status().message(), ")"));
    }
    out.spec = *std::move(spec);
    for (const v1::PointSummary& p : page.summaries()) out.points.push_back(wire::FromProto(p));
  }
  for (const v1::Sample& s : page.samples()) out.samples.push_back(wire::FromProto(s));
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<FetchedResults> FetchResults(v1::TapSim::StubInterface& stub,
                                            const std::string& run_name, bool samples,
                                            std::optional<int> point, const CallOptions& call,
                                            int page_size) {
  FetchedResults results;
  std::string token;
  bool first = true;
  do {
    v1::GetResultsRequest request;
    request.set_name(run_name);
    request.set_include_samples(samples);
    if (point.has_value()) request.mutable_point()->set_value(*point);
    request.set_page_size(page_size);
    request.set_page_token(token);
    v1::GetResultsResponse page;
    auto context = NewCallContext(call);
    const grpc::Status st = stub.GetResults(context.get(), request, &page);
    if (!st.ok()) return wire::FromGrpcStatus(st);
    if (absl::Status taken = TakePage(page, first, results); !taken.ok()) return taken;
    if (!page.next_page_token().empty() && page.next_page_token() == token) {
      return absl::UnknownError("the server returned the same page token twice");
    }
    token = page.next_page_token();
    first = false;
  } while (samples && !token.empty());
  // The server sends them in this order; sorting makes the CSV bytes depend
  // on the data alone.
  std::stable_sort(results.points.begin(), results.points.end(),
                   [](const auto& a, const auto& b) { return a.point < b.point; });
  std::stable_sort(results.samples.begin(), results.samples.end(),
                   [](const auto& a, const auto& b) {
                     return a.point != b.point ? a.point < b.point : a.tap < b.tap;
                   });
  return results;
}

std::string FormatResults(const FetchedResults& r, const ResultsOutput& o) {
  if (o.format == "csv") return o.samples ? report::SamplesCsv(r.samples) : report::SummaryCsv(r.points);
  if (o.format == "json") {
    const v1::SweepSpec spec = r.run.has_spec() ? r.run.spec() : wire::ToProto(r.spec);
    return report::ResultsJson(spec, r.points, o.samples ? &r.samples : nullptr);
  }
  return o.samples ? report::SamplesCsv(r.samples) : report::SummaryTable(r.spec, r.points);
}

absl::Status CheckWritablePath(const std::string& path, absl::string_view option) {
  if (path.empty()) return absl::OkStatus();
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  struct stat st;
  if (stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      return absl::InvalidArgumentError(absl::StrCat(option, ": '", path, "' is a directory"));
    }
    if (access(path.c_str(), W_OK) != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(option, ": '", path, "' exists and cannot be written"));
    }
    return absl::OkStatus();
  }
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return absl::InvalidArgumentError(
        absl::StrCat(option, ": '", path, "': there is no directory ", dir));
  }
  if (access(dir.c_str(), W_OK | X_OK) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(option, ": '", path, "': the directory ", dir, " cannot be written"));
  }
  return absl::OkStatus();
}

absl::Status CheckPlotShape(const std::string& size, double dpi) {
  if (!(dpi >= report::kMinDpi && dpi <= report::kMaxDpi)) {
    return absl::InvalidArgumentError(absl::StrCat("--plot-dpi: ", dpi, " is not between ",
                                                   report::kMinDpi, " and ", report::kMaxDpi));
  }
  report::Figure probe;
  return size.empty() ? absl::OkStatus() : report::ApplyFigureSize(size, "--plot-size", probe);
}

absl::Status CheckFigurePath(const std::string& path, absl::string_view option) {
  const std::string lower = absl::AsciiStrToLower(path);
  if (!(absl::EndsWith(lower, ".png") || absl::EndsWith(lower, ".svg") ||
        absl::EndsWith(lower, ".pdf"))) {
    return absl::InvalidArgumentError(
        absl::StrCat(option, ": '", path, "' must end in .png, .svg or .pdf"));
  }
  return CheckWritablePath(path, option);
}

int PrintResults(const FetchedResults& r, const ResultsOutput& o, absl::string_view command) {
  const std::string formatted = FormatResults(r, o);
  if (o.out.empty()) {
    std::fputs(formatted.c_str(), stdout);
  } else {
    if (absl::Status st = report::WriteTextFile(o.out, formatted); !st.ok()) {
      absl::FPrintF(stderr, "tapsim %s: --out: %s\n", command, st.message());
      return 1;
    }
    std::fputs(report::SummaryTable(r.spec, r.points).c_str(), stdout);
    if (!o.quiet) absl::FPrintF(stderr, "tapsim %s: wrote %s\n", command, o.out);
  }
  if (!o.plot.empty()) {
    report::Figure figure =
        report::ResultsFigure(r.spec, r.points, {r.run.name(), r.run.label()});
    figure.dpi = o.plot_dpi;
    if (absl::Status st = o.plot_size.empty()
                              ? absl::OkStatus()
                              : report::ApplyFigureSize(o.plot_size, "--plot-size", figure);
        !st.ok()) {
      absl::FPrintF(stderr, "tapsim %s: %s\n", command, st.message());
      return 2;
    }
    if (absl::Status st = report::WriteFigure(figure, o.plot); !st.ok()) {
      absl::FPrintF(stderr, "tapsim %s: --plot: %s\n", command, st.message());
      return 1;
    }
    if (!o.quiet) absl::FPrintF(stderr, "tapsim %s: wrote plot %s\n", command, o.plot);
  }
  if (o.quiet) return 0;
  if (r.run.state() != v1::Run::SUCCEEDED && !r.run.name().empty()) {
    absl::FPrintF(stderr, "tapsim %s: %s is %s%s: partial results (%d finished points)\n", command,
                  r.run.name(), StateName(r.run.state()),
                  r.run.error().empty() ? "" : absl::StrCat(" (", TerminalSafe(r.run.error()), ")"),
                  r.points.size());
  }
  for (const std::string& w : report::PrecisionWarnings(r.points)) {
    absl::FPrintF(stderr, "tapsim %s: warning: %s\n", command, w);
  }
  int capped = 0;
  for (const auto& p : r.points) capped += p.capped_taps;
  if (capped > 0) {
    absl::FPrintF(
        stderr, "tapsim %s: warning: %d measured taps hit the deposition sweep cap (max_sweeps)\n",
        command, capped);
  }
  return 0;
}

int ResultsCommand(const ResultsOptions& o, v1::TapSim::StubInterface& stub) {
  for (const absl::Status& st : {CheckFormat(o.output.format), CheckCallOptions(o.call)}) {
    if (!st.ok()) return ReportBadInput("results", st.message());
  }
  if (o.point.has_value() && *o.point < 0) {
    return ReportBadInput("results", "--point: an intensity point is 0-based: give 0 or more");
  }
  if (!o.output.plot.empty()) {
    if (absl::Status st = CheckFigurePath(o.output.plot, "--plot"); !st.ok()) {
      return ReportBadInput("results", st.message());
    }
  }
  if (absl::Status st = CheckWritablePath(o.output.out, "--out"); !st.ok()) {
    return ReportBadInput("results", st.message());
  }
  auto name = RunName(o.run);
  if (!name.ok()) return ReportBadInput("results", name.status().message());
  auto results = FetchResults(stub, *name, o.output.samples, o.point, o.call);
  if (!results.ok()) return ReportError("results", results.status(), o.call);
  return PrintResults(*results, o.output, "results");
}

int ResultsCommand(const ResultsOptions& o) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return ResultsCommand(o, *stub);
}

}  // namespace tapsim::client
