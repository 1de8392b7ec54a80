#include "client/commands/plot.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/commands/results.h"
#include "report/cairo_file.h"
#include "report/plot.h"
#include "report/results_format.h"
#include "client/output/run_format.h"

namespace tapsim::client {

namespace v1 = ::tapsim::v1;

int PlotCommand(const PlotOptions& o, v1::TapSim::StubInterface& stub) {
  if (absl::Status st = CheckCallOptions(o.call); !st.ok()) {
    return ReportBadInput("plot", st.message());
  }
  if (o.out.empty())
    return ReportBadInput("plot", "-o: give the figure's file, FILE.png, FILE.svg or FILE.pdf");
  if (absl::Status st = CheckFigurePath(o.out, "-o"); !st.ok()) {
    return ReportBadInput("plot", st.message());
  }
  if (!(o.dpi >= report::kMinDpi && o.dpi <= report::kMaxDpi)) {
    return ReportBadInput("plot", absl::StrCat("--dpi: ", o.dpi, " is not between ",
                                               report::kMinDpi, " and ", report::kMaxDpi));
  }
  // The size is checked before anything is fetched (the panels come later).
  report::Figure probe;
  if (!o.size.empty()) {
    if (absl::Status st = report::ApplyFigureSize(o.size, "--size", probe); !st.ok()) {
      return ReportBadInput("plot", st.message());
    }
  }
  auto name = RunName(o.run);
  if (!name.ok()) return ReportBadInput("plot", name.status().message());
  auto results = FetchResults(stub, *name, /*samples=*/false, std::nullopt, o.call);
  if (!results.ok()) return ReportError("plot", results.status(), o.call);
  if (results->points.empty()) {
    absl::FPrintF(stderr, "tapsim plot: %s (%s) has no finished point to plot yet\n", *name,
                  StateName(results->run.state()));
    return 1;
  }
  const v1::Run& run = results->run;
  report::Figure figure =
      report::ResultsFigure(results->spec, results->points, {run.name(), run.label()});
  figure.dpi = o.dpi;
  if (!o.size.empty()) (void)report::ApplyFigureSize(o.size, "--size", figure);  // checked above
  if (absl::Status st = report::WriteFigure(figure, o.out); !st.ok()) {
    absl::FPrintF(stderr, "tapsim plot: %s\n", st.message());
    return 1;
  }
  if (!o.quiet) {
    absl::FPrintF(stderr, "tapsim plot: wrote %s (%d points%s)\n", o.out, results->points.size(),
                  run.state() == v1::Run::SUCCEEDED
                      ? ""
                      : absl::StrCat("; the run is ", StateName(run.state()), ", results partial"));
  }
  return 0;
}

int PlotCommand(const PlotOptions& o) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return PlotCommand(o, *stub);
}

}  // namespace tapsim::client
