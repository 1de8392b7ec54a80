// Writing a command's text output to a file, with errors that name it.
#ifndef TAPSIM_REPORT_TEXT_FILE_H_
#define TAPSIM_REPORT_TEXT_FILE_H_

#include <string>

#include "absl/status/status.h"

namespace tapsim::report {

// Writes `text` to `path`, replacing it. PERMISSION_DENIED when it cannot be
// opened, DATA_LOSS when the write fails (e.g. a full disk).
absl::Status WriteTextFile(const std::string& path, const std::string& text);

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_TEXT_FILE_H_
