// Writes the report of `tapsim reproduce` (reproduce_report.h computes it)
// into a folder DIR:
//   index.html   one self-contained page (no network, no script): each figure
//                as an inline PNG (a data: URI) with its caption and what the
//                paper says of it, the quoted-numbers table, the provenance
//   report.md    the same in Markdown (figures linked as figN.png)
//   report.json  {name, scale, created, code_version, server, runs[], rows[]}
//                (the dashboard reads it; field names are a contract)
//   fig1.png fig1.svg fig1.pdf ... fig7.*   each figure drawn
#ifndef TAPSIM_REPORT_REPRODUCE_WRITER_H_
#define TAPSIM_REPORT_REPRODUCE_WRITER_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "report/paper_values.h"
#include "report/reproduce_report.h"

namespace tapsim::report {

struct ReproduceReport {
  ReproduceInput input;
  std::vector<QuotedRow> rows;
  std::vector<ReportFigure> figures;
};

// The input with its rows and figures computed from `paper`.
ReproduceReport BuildReproduceReport(const PaperValues& paper, ReproduceInput input);

// The three text files (`pngs`: each figure's PNG bytes, by figure index,
// for index.html).
std::string ReportJson(const ReproduceReport& report);
std::string ReportMarkdown(const PaperValues& paper, const ReproduceReport& report);
std::string ReportHtml(const PaperValues& paper, const ReproduceReport& report,
                       const std::vector<std::string>& pngs);

// Creates `dir` if needed and writes everything into it. Errors name the file.
absl::Status WriteReproduceReport(const std::string& dir, const PaperValues& paper,
                                  const ReproduceReport& report);

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_REPRODUCE_WRITER_H_
