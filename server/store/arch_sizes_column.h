// The text form of an arch size distribution n(s) in the summaries table:
// "s:n s:n ..." with sizes ascending, "" when empty.
#ifndef TAPSIM_SERVER_STORE_ARCH_SIZES_COLUMN_H_
#define TAPSIM_SERVER_STORE_ARCH_SIZES_COLUMN_H_

#include <cstdint>
#include <map>
#include <string>

#include "absl/strings/string_view.h"

namespace tapsim::store::internal {

std::string FormatArchSizes(const std::map<int, int64_t>& sizes);
// The distribution `text` holds. An entry that FormatArchSizes cannot have
// written from a valid n(s) (not "s:n", a size below 2, a negative count, a
// size repeated) is skipped, never the whole column: one bad row must not
// make a run's results unreadable. `skipped`, if given, gets the skipped
// entries (quoted, made printable, cut short) for a log line; "" when none.
std::map<int, int64_t> ParseArchSizes(absl::string_view text, std::string* skipped = nullptr);

}  // namespace tapsim::store::internal

#endif  // TAPSIM_SERVER_STORE_ARCH_SIZES_COLUMN_H_
