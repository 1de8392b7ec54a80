// The text form of an arch size distribution n(s) in the summaries table:
// "s:n s:n ..." with sizes ascending, "" when empty.
#ifndef TAPSIM_SERVER_STORE_ARCH_SIZES_COLUMN_H_
#define TAPSIM_SERVER_STORE_ARCH_SIZES_COLUMN_H_

#include <cstdint>
#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim::store::internal {

std::string FormatArchSizes(const std::map<int, int64_t>& sizes);
// DATA_LOSS for text that FormatArchSizes cannot have written.
absl::StatusOr<std::map<int, int64_t>> ParseArchSizes(absl::string_view text);

}  // namespace tapsim::store::internal

#endif  // TAPSIM_SERVER_STORE_ARCH_SIZES_COLUMN_H_
