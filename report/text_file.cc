#include "report/text_file.h"

#include <fstream>

#include "absl/strings/str_cat.h"

namespace tapsim::report {

absl::Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return absl::PermissionDeniedError(absl::StrCat("cannot open ", path, " for writing"));
  f << text;
  f.close();
  if (!f) return absl::DataLossError(absl::StrCat("could not write ", path));
  return absl::OkStatus();
}

}  // namespace tapsim::report
