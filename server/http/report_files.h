// The reports `tapsim reproduce` writes, read from a folder for the REST
// face (tapsim-server --reports-dir DIR; issue 20):
//
//   DIR/NAME/report.json   what makes NAME/ a report (listed by List())
//   DIR/NAME/index.html    the self-contained page (no script)
//   DIR/NAME/report.md
//   DIR/NAME/fig1.png|svg|pdf ... fig7.*
//
// Nothing else is ever read. NAME is [A-Za-z0-9._-]{1,48}, not "." or "..";
// the file must be one of those names, must resolve (symlinks followed) to
// a regular file under DIR's own real path, and be at most
// kMaxReportFileBytes.
//
//   TAPSIM_ASSIGN_OR_RETURN(ReportsDir reports, ReportsDir::Open("/srv/reports"));
//   TAPSIM_ASSIGN_OR_RETURN(ReportFile f, reports.Read("paper-reduced", "fig2.png"));
#ifndef TAPSIM_SERVER_HTTP_REPORT_FILES_H_
#define TAPSIM_SERVER_HTTP_REPORT_FILES_H_

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim::server::internal {

// A report file larger than this is refused (RESOURCE_EXHAUSTED).
inline constexpr size_t kMaxReportFileBytes = size_t{32} << 20;
// Reports listed by List() at most (the first, by name).
inline constexpr size_t kMaxListedReports = 1000;
// report.json is read for the list only up to this size.
inline constexpr size_t kMaxListedReportJsonBytes = size_t{1} << 20;

// The Content-Security-Policy of every report file: a report page renders
// its inline <style> and data: images, and runs no script at all.
inline constexpr const char* kReportCsp =
    "default-src 'none'; img-src data: 'self'; style-src 'unsafe-inline'; base-uri 'none'; "
    "form-action 'none'; frame-ancestors 'none'";

// OK for a report name ([A-Za-z0-9._-]{1,48}, not only dots);
// INVALID_ARGUMENT naming "name" otherwise (the text shown escaped, cut).
absl::Status CheckReportName(absl::string_view name);
// The Content-Type of a file a report may hold; NOT_FOUND naming the files
// allowed for any other name.
absl::StatusOr<std::string> ReportContentType(absl::string_view file);

struct ReportFile {
  std::string bytes;
  std::string content_type;
};

// What the list tells of one report: its name and, when its report.json
// reads as a JSON object, its "scale" and "created" strings ("" otherwise).
struct ReportEntry {
  std::string name, scale, created;
};

class ReportsDir {
 public:
  // `dir` must be an existing directory (INVALID_ARGUMENT naming
  // --reports-dir otherwise); it is resolved to its real path once.
  static absl::StatusOr<ReportsDir> Open(const std::string& dir);

  // NAME/FILE, checked as the file comment says: INVALID_ARGUMENT for a bad
  // name, NOT_FOUND for a file not allowed, missing, not regular, or outside
  // the folder; RESOURCE_EXHAUSTED when too large.
  absl::StatusOr<ReportFile> Read(absl::string_view name, absl::string_view file) const;
  // The folders under DIR with a readable report.json, sorted by name.
  absl::StatusOr<std::vector<ReportEntry>> List() const;

  const std::string& root() const { return root_; }

 private:
  explicit ReportsDir(std::string root) : root_(std::move(root)) {}
  // The real path of NAME/FILE, if it lies under root_.
  absl::StatusOr<std::string> Resolve(absl::string_view name, absl::string_view file) const;

  std::string root_;  // a real path, no trailing slash
};

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_REPORT_FILES_H_
