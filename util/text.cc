#include "util/text.h"

#include <algorithm>
#include <cstdint>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace tapsim {
namespace {

// The length of the UTF-8 character at text[i] and its code point, or 0 if
// the bytes there are not one.
size_t DecodeOne(absl::string_view text, size_t i, uint32_t* cp) {
  const auto byte = [&](size_t k) { return static_cast<uint8_t>(text[k]); };
  const uint8_t b0 = byte(i);
  if (b0 < 0x80) {
    *cp = b0;
    return 1;
  }
  size_t n;
  uint32_t min;
  if ((b0 & 0xE0) == 0xC0) {
    n = 2, min = 0x80, *cp = b0 & 0x1F;
  } else if ((b0 & 0xF0) == 0xE0) {
    n = 3, min = 0x800, *cp = b0 & 0x0F;
  } else if ((b0 & 0xF8) == 0xF0) {
    n = 4, min = 0x10000, *cp = b0 & 0x07;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    *cp = (*cp << 6) | (byte(i + k) & 0x3F);
  }
  if (*cp < min || *cp > 0x10FFFF || (*cp >= 0xD800 && *cp <= 0xDFFF)) return 0;
  return n;
}

bool IsControl(uint32_t cp) { return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp < 0xA0); }

bool AllowedControl(uint32_t cp, bool multiline) {
  return multiline && (cp == '\n' || cp == '\t');
}

}  // namespace

bool IsValidUtf8(absl::string_view text) {
  uint32_t cp;
  for (size_t i = 0; i < text.size();) {
    const size_t n = DecodeOne(text, i, &cp);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

absl::Status CheckText(absl::string_view field, absl::string_view text, size_t max_bytes,
                       TextKind kind) {
  if (text.size() > max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": at most ", max_bytes, " bytes, got ", text.size()));
  }
  uint32_t cp;
  for (size_t i = 0; i < text.size();) {
    const size_t n = DecodeOne(text, i, &cp);
    if (n == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": not valid UTF-8 (byte ", i, ")"));
    }
    if (IsControl(cp) && !AllowedControl(cp, kind == TextKind::kMultiline)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: control character U+%04X at byte %d is not allowed", field, cp, i));
    }
    i += n;
  }
  return absl::OkStatus();
}

std::string TruncateUtf8(absl::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return std::string(text);
  size_t end = 0;
  uint32_t cp;
  while (end < text.size()) {
    const size_t n = std::max<size_t>(DecodeOne(text, end, &cp), 1);
    if (end + n > max_bytes) break;
    end += n;
  }
  return std::string(text.substr(0, end));
}

std::string TerminalSafe(absl::string_view text, bool keep_newlines) {
  std::string out;
  out.reserve(text.size());
  uint32_t cp;
  for (size_t i = 0; i < text.size();) {
    const size_t n = DecodeOne(text, i, &cp);
    if (n == 0) {
      out += "\xEF\xBF\xBD";  // U+FFFD
      ++i;
      continue;
    }
    if (!IsControl(cp) || AllowedControl(cp, keep_newlines)) out.append(text.data() + i, n);
    i += n;
  }
  return out;
}

}  // namespace tapsim
