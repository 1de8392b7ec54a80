#include "server/store/arch_sizes_column.h"

#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "util/text.h"

namespace tapsim::store::internal {
namespace {

// How much of a skipped entry a log line shows, and how many entries.
constexpr size_t kMaxShownEntryBytes = 32;
constexpr int kMaxShownEntries = 8;

}  // namespace

std::string FormatArchSizes(const std::map<int, int64_t>& sizes) {
  std::string out;
  for (const auto& [size, count] : sizes) {
    absl::StrAppend(&out, out.empty() ? "" : " ", size, ":", count);
  }
  return out;
}

std::map<int, int64_t> ParseArchSizes(absl::string_view text, std::string* skipped) {
  std::map<int, int64_t> sizes;
  int bad = 0;
  for (absl::string_view item : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    std::vector<absl::string_view> parts = absl::StrSplit(item, ':');
    int size = 0;
    int64_t count = 0;
    if (parts.size() == 2 && absl::SimpleAtoi(parts[0], &size) &&
        absl::SimpleAtoi(parts[1], &count) && size >= 2 && count >= 0 &&
        sizes.emplace(size, count).second) {
      continue;
    }
    if (skipped != nullptr && bad < kMaxShownEntries) {
      absl::StrAppend(skipped, bad == 0 ? "" : " ", "'",
                      TerminalSafe(TruncateUtf8(item, kMaxShownEntryBytes)), "'");
    }
    ++bad;
  }
  if (skipped != nullptr && bad > kMaxShownEntries) {
    absl::StrAppend(skipped, " and ", bad - kMaxShownEntries, " more");
  }
  return sizes;
}

}  // namespace tapsim::store::internal
