// report/paper_values.json, embedded into the binary at build time
// (tapsim_embed_files, report/CMakeLists.txt), so `tapsim reproduce` needs
// nothing on disk. paper_values.h parses it; use that, not this.
#ifndef TAPSIM_REPORT_PAPER_VALUES_DATA_H_
#define TAPSIM_REPORT_PAPER_VALUES_DATA_H_

#include <string_view>
#include <vector>

namespace tapsim::report::embedded {

struct EmbeddedFile {
  std::string_view path;          // "paper_values.json"
  std::string_view content_type;  // from the extension
  std::string_view data;          // the bytes, as in the source tree; static storage
};

// Every embedded file, sorted by path.
const std::vector<EmbeddedFile>& Files();
// The file named `path`, or nullptr.
const EmbeddedFile* FindFile(std::string_view path);

}  // namespace tapsim::report::embedded

#endif  // TAPSIM_REPORT_PAPER_VALUES_DATA_H_
