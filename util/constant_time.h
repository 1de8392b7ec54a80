// Comparing secrets (or their hashes) without leaking, through the time the
// comparison takes, how many leading bytes matched. Used by the token check
// (server/auth) and the lease fencing check of the store (server/store),
// which may not include each other.
#ifndef TAPSIM_UTIL_CONSTANT_TIME_H_
#define TAPSIM_UTIL_CONSTANT_TIME_H_

#include "absl/strings/string_view.h"

namespace tapsim {

// Whether `a` equals `b`, in time that depends on their lengths only.
bool ConstantTimeEquals(absl::string_view a, absl::string_view b);

}  // namespace tapsim

#endif  // TAPSIM_UTIL_CONSTANT_TIME_H_
