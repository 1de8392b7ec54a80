#include "util/duration.h"

#include <cstdint>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace tapsim {
namespace {

absl::Status Bad(absl::string_view text, absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat("'", text.substr(0, 40), "' is not a duration (", why,
                   "); write it as 30s, 10m, 2h, 1d, 500ms or e.g. 1h30m"));
}

// The unit at the start of `rest` (longest match first), or zero if none.
absl::Duration UnitAt(absl::string_view rest, size_t& length) {
  if (absl::StartsWith(rest, "ms")) {
    length = 2;
    return absl::Milliseconds(1);
  }
  length = 1;
  switch (rest.empty() ? '\0' : rest[0]) {
    case 's': return absl::Seconds(1);
    case 'm': return absl::Minutes(1);
    case 'h': return absl::Hours(1);
    case 'd': return absl::Hours(24);
    default: length = 0; return absl::ZeroDuration();
  }
}

}  // namespace

absl::StatusOr<absl::Duration> ParseDuration(absl::string_view text) {
  if (text.empty()) return Bad(text, "empty");
  absl::string_view rest = text;
  absl::Duration total = absl::ZeroDuration();
  while (!rest.empty()) {
    size_t digits = 0;
    int64_t n = 0;
    while (digits < rest.size() && absl::ascii_isdigit(rest[digits])) {
      if (n > 1'000'000'000) return Bad(text, "too long");
      n = n * 10 + (rest[digits] - '0');
      ++digits;
    }
    if (digits == 0) return Bad(text, "a number must come first");
    rest.remove_prefix(digits);
    size_t unit_length = 0;
    const absl::Duration unit = UnitAt(rest, unit_length);
    if (unit_length == 0) {
      return Bad(text, rest.empty()          ? "no unit"
                       : rest[0] == '.'      ? "no fractions: 90m, not 1.5h"
                                             : "unknown unit");
    }
    rest.remove_prefix(unit_length);
    total += unit * n;
    if (total > kMaxParsedDuration) return Bad(text, "longer than a year");
  }
  return total;
}

std::string FormatDurationShort(absl::Duration d) {
  if (d <= absl::ZeroDuration()) return "0s";
  int64_t ms = absl::ToInt64Milliseconds(d);
  std::string out;
  const struct {
    int64_t ms;
    const char* unit;
  } units[] = {{86'400'000, "d"}, {3'600'000, "h"}, {60'000, "m"}, {1000, "s"}, {1, "ms"}};
  for (const auto& u : units) {
    if (ms >= u.ms) {
      absl::StrAppend(&out, ms / u.ms, u.unit);
      ms %= u.ms;
    }
  }
  return out;
}

}  // namespace tapsim
