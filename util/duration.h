// Durations as people type them on command lines and in job scripts:
// "30s", "10m", "2h", "1d", "500ms", and sums of them such as "1h30m".
// One parser for every binary (tapsim-worker --exit-when-idle,
// --give-up-after; tapsim-server --backup-every; tapsim-autoscale).
#ifndef TAPSIM_UTIL_DURATION_H_
#define TAPSIM_UTIL_DURATION_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace tapsim {

// The longest duration ParseDuration accepts: a year (longer is a typo).
inline constexpr absl::Duration kMaxParsedDuration = absl::Hours(24 * 366);

// Parses one or more <integer><unit> terms, unit one of ms, s, m, h, d
// (lower case, no spaces), e.g. "90s", "1h30m". "0s" is zero. A bare number,
// an unknown unit, a sign, a fraction, an empty string or a total beyond
// kMaxParsedDuration is INVALID_ARGUMENT, with a message that shows the form
// expected (callers prefix it with the flag's name).
absl::StatusOr<absl::Duration> ParseDuration(absl::string_view text);

// The inverse for messages: "1h30m", "45s", "0s" (whole ms and larger units).
std::string FormatDurationShort(absl::Duration d);

}  // namespace tapsim

#endif  // TAPSIM_UTIL_DURATION_H_
