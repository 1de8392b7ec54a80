#include "server/run_filter.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"

namespace tapsim::server {
namespace {

struct Term {
  std::string key;
  char op = '=';  // '=', '<' or '>'
  std::string value;
};

absl::Status Bad(absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(
      "filter: ", what,
      "; terms are model=A|B|C|D, state=QUEUED|RUNNING|SUCCEEDED|FAILED|CANCELLED, "
      "label=\"TEXT\", tag=NAME, owner=NAME, created>TIME, created<TIME (RFC 3339)"));
}

// Splits on spaces outside double quotes; a quoted value may hold \" and \\.
absl::StatusOr<std::vector<Term>> Tokenize(absl::string_view text) {
  std::vector<Term> terms;
  size_t i = 0;
  while (i < text.size()) {
    if (text[i] == ' ') {
      ++i;
      continue;
    }
    const size_t start = i;
    while (i < text.size() && text[i] != '=' && text[i] != '<' && text[i] != '>' &&
           text[i] != ' ') {
      ++i;
    }
    if (i == text.size() || text[i] == ' ') {
      return Bad(absl::StrCat("'", text.substr(start, i - start), "' is not KEY=VALUE"));
    }
    Term t;
    t.key = std::string(text.substr(start, i - start));
    t.op = text[i++];
    if (i < text.size() && text[i] == '"') {
      ++i;
      bool closed = false;
      while (i < text.size()) {
        const char c = text[i++];
        if (c == '"') {
          closed = true;
          break;
        }
        if (c == '\\' && i < text.size()) {
          t.value.push_back(text[i++]);
        } else {
          t.value.push_back(c);
        }
      }
      if (!closed) return Bad(absl::StrCat("the value of '", t.key, "' has no closing quote"));
    } else {
      while (i < text.size() && text[i] != ' ') t.value.push_back(text[i++]);
    }
    if (t.key.empty()) return Bad("a term has no key");
    terms.push_back(std::move(t));
  }
  return terms;
}

absl::StatusOr<store::RunState> ParseState(const std::string& v) {
  const std::string s = absl::AsciiStrToUpper(v);
  for (store::RunState st : {store::RunState::kQueued, store::RunState::kRunning,
                             store::RunState::kSucceeded, store::RunState::kFailed,
                             store::RunState::kCancelled}) {
    if (s == store::RunStateName(st)) return st;
  }
  return Bad(absl::StrCat("state '", v, "' is not a run state"));
}

absl::StatusOr<absl::Time> ParseTime(const std::string& v) {
  absl::Time t;
  std::string err;
  if (!absl::ParseTime(absl::RFC3339_full, v, &t, &err)) {
    return Bad(absl::StrCat("'", v, "' is not an RFC 3339 time such as 2026-01-31T12:00:00Z"));
  }
  return t;
}

template <typename T>
absl::Status SetOnce(std::optional<T>& slot, T value, const Term& term) {
  if (slot.has_value()) return Bad(absl::StrCat("'", term.key, std::string(1, term.op), "' is given twice"));
  slot = std::move(value);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<store::RunFilter> ParseRunFilter(absl::string_view filter) {
  auto terms = Tokenize(filter);
  if (!terms.ok()) return terms.status();
  store::RunFilter f;
  for (const Term& t : *terms) {
    absl::Status st;
    if (t.key == "created" && (t.op == '<' || t.op == '>')) {
      auto time = ParseTime(t.value);
      if (!time.ok()) return time.status();
      st = t.op == '>' ? SetOnce(f.created_after, *time, t) : SetOnce(f.created_before, *time, t);
    } else if (t.op != '=') {
      return Bad(absl::StrCat("'", t.key, std::string(1, t.op), "': only created takes < or >"));
    } else if (t.key == "model") {
      const std::string m = absl::AsciiStrToUpper(t.value);
      if (m != "A" && m != "B" && m != "C" && m != "D") {
        return Bad(absl::StrCat("model '", t.value, "' is not A, B, C or D"));
      }
      st = SetOnce(f.model, m, t);
    } else if (t.key == "state") {
      auto state = ParseState(t.value);
      if (!state.ok()) return state.status();
      st = SetOnce(f.state, *state, t);
    } else if (t.key == "label") {
      st = SetOnce(f.label, t.value, t);
    } else if (t.key == "tag") {
      st = SetOnce(f.tag, t.value, t);
    } else if (t.key == "owner") {
      st = SetOnce(f.owner, t.value, t);
    } else {
      return Bad(absl::StrCat("unknown key '", t.key, "'"));
    }
    if (!st.ok()) return st;
  }
  return f;
}

}  // namespace tapsim::server
