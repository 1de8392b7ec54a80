#include "server/http/report_files.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "util/status_macros.h"
#include "util/text.h"

namespace tapsim::server::internal {
namespace {

constexpr size_t kMaxNameBytes = 48;
constexpr const char* kAllowedFiles =
    "index.html, report.md, report.json, fig1.png ... fig7.png (and .svg, .pdf)";

// The real path of `path`; NOT_FOUND when it does not resolve.
absl::StatusOr<std::string> RealPath(const std::string& path) {
  std::unique_ptr<char, decltype(&std::free)> real(realpath(path.c_str(), nullptr), &std::free);
  if (real == nullptr) {
    return absl::NotFoundError(absl::StrCat("cannot resolve: ", std::strerror(errno)));
  }
  return std::string(real.get());
}

struct CloseDir {
  void operator()(DIR* d) const { closedir(d); }
};

// Closes a file descriptor when it goes out of scope.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) close(fd);
  }
};

// Up to `limit` bytes of the regular file `path` (NOT_FOUND if it is none;
// RESOURCE_EXHAUSTED if larger). O_NONBLOCK: a FIFO must not hang the call.
absl::StatusOr<std::string> ReadRegularFile(const std::string& path, size_t limit,
                                            absl::string_view shown) {
  Fd f{open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK)};
  if (f.fd < 0) return absl::NotFoundError(absl::StrCat("no such report file: ", shown));
  struct stat st;
  if (fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    return absl::NotFoundError(absl::StrCat("no such report file: ", shown, " (not a file)"));
  }
  if (static_cast<uint64_t>(st.st_size) > limit) {
    return absl::ResourceExhaustedError(absl::StrCat(
        shown, ": ", st.st_size, " bytes, larger than the ", limit, " a report file may have"));
  }
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = read(f.fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      return absl::InternalError(absl::StrCat("reading ", path, ": ", std::strerror(errno)));
    }
    if (n == 0) break;  // shrank meanwhile: what is there
    got += static_cast<size_t>(n);
  }
  bytes.resize(got);
  return bytes;
}

// The string field `key` of a JSON object, or "" (cut, one line).
std::string StringField(const google::protobuf::Struct& s, const char* key) {
  const auto it = s.fields().find(key);
  if (it == s.fields().end() || !it->second.has_string_value()) return "";
  const std::string& v = it->second.string_value();
  if (!CheckText(key, v, 64).ok()) return "";
  return v;
}

}  // namespace

absl::Status CheckReportName(absl::string_view name) {
  if (name.empty() || name.size() > kMaxNameBytes) {
    return absl::InvalidArgumentError(absl::StrCat("name: a report name has 1 to ", kMaxNameBytes,
                                                   " characters, got ", name.size()));
  }
  const bool allowed = std::all_of(name.begin(), name.end(), [](char c) {
    return absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
  if (!allowed || name.find_first_not_of('.') == absl::string_view::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat("name: '", absl::CHexEscape(TruncateUtf8(name, kMaxNameBytes)),
                     "' is not a report name: letters, digits and . _ - only, not only dots"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReportContentType(absl::string_view file) {
  if (file == "index.html") return std::string("text/html; charset=utf-8");
  if (file == "report.md") return std::string("text/markdown; charset=utf-8");
  if (file == "report.json") return std::string("application/json; charset=utf-8");
  if (file.size() == 8 && absl::StartsWith(file, "fig") && file[3] >= '1' && file[3] <= '7' &&
      file[4] == '.') {
    const absl::string_view ext = file.substr(5);
    if (ext == "png") return std::string("image/png");
    if (ext == "svg") return std::string("image/svg+xml");
    if (ext == "pdf") return std::string("application/pdf");
  }
  return absl::NotFoundError(absl::StrCat("file: '", absl::CHexEscape(TruncateUtf8(file, 64)),
                                          "' is not a report file; a report serves ",
                                          kAllowedFiles));
}

absl::StatusOr<ReportsDir> ReportsDir::Open(const std::string& dir) {
  absl::StatusOr<std::string> real = RealPath(dir);
  struct stat st;
  if (!real.ok() || stat(real->c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--reports-dir ", dir,
                     ": not a directory (the folder `tapsim reproduce --out` writes "
                     "its reports into, one NAME/ each)"));
  }
  if (*real == "/") real->clear();  // so that root_ + "/" is "/"
  return ReportsDir(*std::move(real));
}

absl::StatusOr<std::string> ReportsDir::Resolve(absl::string_view name,
                                                absl::string_view file) const {
  const std::string shown = absl::StrCat(name, "/", file);
  absl::StatusOr<std::string> real = RealPath(absl::StrCat(root_, "/", name, "/", file));
  if (!real.ok()) return absl::NotFoundError(absl::StrCat("no such report file: ", shown));
  // Symlinks are followed, but only to somewhere under the folder itself.
  if (!absl::StartsWith(*real, absl::StrCat(root_, "/"))) {
    return absl::NotFoundError(
        absl::StrCat("no such report file: ", shown, " (it leads outside the reports folder)"));
  }
  return real;
}

absl::StatusOr<ReportFile> ReportsDir::Read(absl::string_view name, absl::string_view file) const {
  TAPSIM_RETURN_IF_ERROR(CheckReportName(name));
  TAPSIM_ASSIGN_OR_RETURN(std::string type, ReportContentType(file));
  TAPSIM_ASSIGN_OR_RETURN(const std::string path, Resolve(name, file));
  TAPSIM_ASSIGN_OR_RETURN(
      std::string bytes, ReadRegularFile(path, kMaxReportFileBytes, absl::StrCat(name, "/", file)));
  return ReportFile{std::move(bytes), std::move(type)};
}

absl::StatusOr<std::vector<ReportEntry>> ReportsDir::List() const {
  std::unique_ptr<DIR, CloseDir> dir(opendir(root_.empty() ? "/" : root_.c_str()));
  if (dir == nullptr) {
    return absl::InternalError(absl::StrCat("opening ", root_, ": ", std::strerror(errno)));
  }
  std::vector<std::string> names;
  while (const dirent* e = readdir(dir.get())) {
    const absl::string_view name(e->d_name);
    if (CheckReportName(name).ok()) names.emplace_back(name);
  }
  std::sort(names.begin(), names.end());
  std::vector<ReportEntry> out;
  for (const std::string& name : names) {
    if (out.size() >= kMaxListedReports) break;
    absl::StatusOr<std::string> path = Resolve(name, "report.json");
    if (!path.ok()) continue;
    absl::StatusOr<std::string> json =
        ReadRegularFile(*path, kMaxListedReportJsonBytes, absl::StrCat(name, "/report.json"));
    if (absl::IsNotFound(json.status())) continue;
    ReportEntry entry{name, "", ""};
    google::protobuf::Struct s;
    if (json.ok() && google::protobuf::util::JsonStringToMessage(*json, &s).ok()) {
      entry.scale = StringField(s, "scale");
      entry.created = StringField(s, "created");
    }
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace tapsim::server::internal
