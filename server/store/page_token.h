// Page tokens of the store's list calls, and page sizes. A token is the
// web-safe base64 of "<kind>:<n1>:<n2>..." (the key of the last item returned,
// and whatever the call needs to check it is used as issued); callers treat
// it as opaque and pass it back unchanged.
#ifndef TAPSIM_SERVER_STORE_PAGE_TOKEN_H_
#define TAPSIM_SERVER_STORE_PAGE_TOKEN_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim::store::internal {

std::string MakePageToken(absl::string_view kind, const std::vector<int64_t>& fields);
// The n fields of a token of this kind; INVALID_ARGUMENT naming page_token
// for anything else.
absl::StatusOr<std::vector<int64_t>> ParsePageToken(absl::string_view token, absl::string_view kind,
                                                    size_t n);
// 0 -> the default (at most max); above max -> max; negative: INVALID_ARGUMENT.
absl::StatusOr<int> PageSize(int requested, int max);

}  // namespace tapsim::store::internal

#endif  // TAPSIM_SERVER_STORE_PAGE_TOKEN_H_
