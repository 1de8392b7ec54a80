#include "server/store/page_token.h"

#include <algorithm>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "server/store/records.h"

namespace tapsim::store::internal {

std::string MakePageToken(absl::string_view kind, const std::vector<int64_t>& fields) {
  return absl::WebSafeBase64Escape(absl::StrCat(kind, ":", absl::StrJoin(fields, ":")));
}

absl::StatusOr<std::vector<int64_t>> ParsePageToken(absl::string_view token, absl::string_view kind,
                                                    size_t n) {
  auto bad = [] {
    return absl::InvalidArgumentError(
        "page_token: not a token returned by this list call (pass next_page_token unchanged)");
  };
  std::string raw;
  if (!absl::WebSafeBase64Unescape(token, &raw)) return bad();
  std::vector<absl::string_view> parts = absl::StrSplit(raw, ':');
  if (parts.size() != n + 1 || parts[0] != kind) return bad();
  std::vector<int64_t> out(n);
  for (size_t i = 0; i < n; ++i) {
    if (!absl::SimpleAtoi(parts[i + 1], &out[i])) return bad();
  }
  return out;
}

absl::StatusOr<int> PageSize(int requested, int max) {
  if (requested < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("page_size: must be >= 0 (0 for the default), got ", requested));
  }
  return requested == 0 ? std::min(kDefaultPageSize, max) : std::min(requested, max);
}

}  // namespace tapsim::store::internal
