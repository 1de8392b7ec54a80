#include "server/store/arch_sizes_column.h"

#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace tapsim::store::internal {

std::string FormatArchSizes(const std::map<int, int64_t>& sizes) {
  std::string out;
  for (const auto& [size, count] : sizes) {
    absl::StrAppend(&out, out.empty() ? "" : " ", size, ":", count);
  }
  return out;
}

absl::StatusOr<std::map<int, int64_t>> ParseArchSizes(absl::string_view text) {
  std::map<int, int64_t> sizes;
  for (absl::string_view item : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    std::vector<absl::string_view> parts = absl::StrSplit(item, ':');
    int size = 0;
    int64_t count = 0;
    if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &size) ||
        !absl::SimpleAtoi(parts[1], &count) || size < 1 || count < 0) {
      return absl::DataLossError(
          absl::StrCat("summaries.arch_sizes: unreadable entry '", item, "'"));
    }
    sizes[size] = count;
  }
  return sizes;
}

}  // namespace tapsim::store::internal
