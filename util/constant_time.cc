#include "util/constant_time.h"

#include <cstddef>

namespace tapsim {

bool ConstantTimeEquals(absl::string_view a, absl::string_view b) {
  if (a.size() != b.size()) return false;
  volatile unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    diff = diff | static_cast<unsigned char>(a[i] ^ b[i]);  // volatile: no early exit
  }
  return diff == 0;
}

}  // namespace tapsim
