// Checks and clean-ups of text that comes from outside the process: labels,
// tags, user and worker names, error messages, anything a client, a worker
// or a file sends. Nothing from outside is stored unless it passes
// CheckText, and nothing from a server reaches a terminal unless it went
// through TerminalSafe (an OSC 52 sequence in a label must not write to the
// user's clipboard).
#ifndef TAPSIM_UTIL_TEXT_H_
#define TAPSIM_UTIL_TEXT_H_

#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace tapsim {

// Whether `text` is well-formed UTF-8 (no overlong forms, no surrogates,
// nothing past U+10FFFF).
bool IsValidUtf8(absl::string_view text);

// What CheckText lets through besides printable characters.
enum class TextKind {
  kLine,       // one line: no control character at all
  kMultiline,  // newlines and tabs allowed (error messages)
};

// OK if `text` is valid UTF-8 of at most `max_bytes` bytes with no control
// character (C0, DEL, C1; kMultiline lets \n and \t through); otherwise
// INVALID_ARGUMENT "<field>: ..." saying which rule and where.
absl::Status CheckText(absl::string_view field, absl::string_view text, size_t max_bytes,
                       TextKind kind = TextKind::kLine);

// `text` cut to at most `max_bytes` bytes without splitting a UTF-8
// character (REQUIRES nothing of `text`: invalid bytes count as one each).
std::string TruncateUtf8(absl::string_view text, size_t max_bytes);

// `text` made safe to print on a terminal: each invalid UTF-8 byte becomes
// U+FFFD, and each control character (ESC, BEL, C1 and the rest) is dropped,
// so no escape sequence survives. `keep_newlines` keeps \n (and \t) for
// multi-line text.
std::string TerminalSafe(absl::string_view text, bool keep_newlines = false);

}  // namespace tapsim

#endif  // TAPSIM_UTIL_TEXT_H_
