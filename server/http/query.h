// What a REST request names besides its body: the query parameters of its
// target (Query) and the run of a /v1/runs/{id}... route (RunPath).
#ifndef TAPSIM_SERVER_HTTP_QUERY_H_
#define TAPSIM_SERVER_HTTP_QUERY_H_

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace httplib {
struct Request;
}

namespace tapsim::server::internal {

// Query parameters: each route names the ones it takes (camelCase as in the
// JSON mapping; the proto's snake_case names are accepted too).
class Query {
 public:
  // From the request target alone: httplib also files a form-encoded body
  // under params, and our bodies are JSON whatever their content type says.
  explicit Query(const httplib::Request& req);

  // INVALID_ARGUMENT naming the first parameter not in `known`.
  absl::Status Only(std::initializer_list<const char*> known) const;

  std::optional<std::string> Get(const char* name) const;
  // INVALID_ARGUMENT naming `name` when it is there but not an integer.
  absl::StatusOr<std::optional<int64_t>> Int(const char* name) const;
  // false when absent; INVALID_ARGUMENT unless true/1 or false/0.
  absl::StatusOr<bool> Bool(const char* name) const;
  // "json" (the default, false) or "csv" (true).
  absl::StatusOr<bool> Csv() const;

 private:
  static std::string SnakeCase(absl::string_view camel);
  // Percent-decoding, and '+' as a space.
  static std::string Decode(absl::string_view text);
  static bool HexDigit(char c, int* v);

  std::multimap<std::string, std::string> params_;
};

// "runs/{id}" of a route whose first match group is the run id.
std::string RunPath(const httplib::Request& req);

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_QUERY_H_
