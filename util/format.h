// Number formatting shared by every writer of results.
#ifndef TAPSIM_UTIL_FORMAT_H_
#define TAPSIM_UTIL_FORMAT_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim {

// The shortest decimal that reads back to exactly `value` ("0.1", "1e-12",
// "nan", "inf", "-inf"). Two runs that produce the same doubles produce the
// same text, byte for byte.
std::string ShortestDouble(double value);

// `text` as a JSON string literal, quotes included: ", \ and control
// characters escaped, everything else (UTF-8 too) as it is.
std::string JsonQuote(absl::string_view text);

// Parses a whole string as a finite double; an error names what was wrong.
absl::StatusOr<double> ParseDouble(absl::string_view text);

// Parses a whole string as a signed 64-bit integer.
absl::StatusOr<long long> ParseInt(absl::string_view text);

}  // namespace tapsim

#endif  // TAPSIM_UTIL_FORMAT_H_
