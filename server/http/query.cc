#include "server/http/query.h"

#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server::internal {

Query::Query(const httplib::Request& req) {
  const size_t q = req.target.find('?');
  if (q == std::string::npos) return;
  for (absl::string_view pair :
       absl::StrSplit(absl::string_view(req.target).substr(q + 1), '&', absl::SkipEmpty())) {
    const size_t eq = pair.find('=');
    params_.emplace(Decode(pair.substr(0, eq)),
                    eq == absl::string_view::npos ? "" : Decode(pair.substr(eq + 1)));
  }
}

absl::Status Query::Only(std::initializer_list<const char*> known) const {
  std::set<std::string> ok;
  for (const char* k : known) {
    ok.insert(k);
    ok.insert(SnakeCase(k));
  }
  for (const auto& [name, value] : params_) {
    if (ok.count(name) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(
          name, ": unknown query parameter (this resource takes: ", absl::StrJoin(known, ", "),
          ")"));
    }
  }
  return absl::OkStatus();
}

std::optional<std::string> Query::Get(const char* name) const {
  for (const std::string& n : {std::string(name), SnakeCase(name)}) {
    if (auto it = params_.find(n); it != params_.end()) return it->second;
  }
  return std::nullopt;
}

absl::StatusOr<std::optional<int64_t>> Query::Int(const char* name) const {
  const std::optional<std::string> v = Get(name);
  if (!v) return std::optional<int64_t>();
  int64_t out = 0;
  if (!absl::SimpleAtoi(*v, &out)) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": must be an integer, got '", *v, "'"));
  }
  return std::optional<int64_t>(out);
}

absl::StatusOr<bool> Query::Bool(const char* name) const {
  const std::optional<std::string> v = Get(name);
  if (!v) return false;
  if (*v == "true" || *v == "1") return true;
  if (*v == "false" || *v == "0") return false;
  return absl::InvalidArgumentError(absl::StrCat(name, ": must be true or false, got '", *v, "'"));
}

absl::StatusOr<bool> Query::Csv() const {
  const std::string v = Get("format").value_or("json");
  if (v == "json") return false;
  if (v == "csv") return true;
  return absl::InvalidArgumentError(absl::StrCat("format: must be json or csv, got '", v, "'"));
}

std::string Query::SnakeCase(absl::string_view camel) {
  std::string out;
  for (char c : camel) {
    if (absl::ascii_isupper(c)) {
      out += '_';
      out += absl::ascii_tolower(c);
    } else {
      out += c;
    }
  }
  return out;
}

std::string Query::Decode(absl::string_view text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    int hi = 0, lo = 0;
    if (text[i] == '%' && i + 2 < text.size() && HexDigit(text[i + 1], &hi) &&
        HexDigit(text[i + 2], &lo)) {
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += text[i] == '+' ? ' ' : text[i];
    }
  }
  return out;
}

bool Query::HexDigit(char c, int* v) {
  if (c >= '0' && c <= '9')
    *v = c - '0';
  else if (c >= 'a' && c <= 'f')
    *v = c - 'a' + 10;
  else if (c >= 'A' && c <= 'F')
    *v = c - 'A' + 10;
  else
    return false;
  return true;
}

std::string RunPath(const httplib::Request& req) {
  return absl::StrCat("runs/", req.matches[1].str());
}

}  // namespace tapsim::server::internal
