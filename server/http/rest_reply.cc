#include "server/http/rest_reply.h"

#include "absl/strings/ascii.h"
#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "google/protobuf/message.h"
#include "util/format.h"
#include "wire/json.h"
#include "wire/status_mapping.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server::internal {
namespace {

// The field an error message names: our messages start "field: ..." (or
// "body JSON: field.path: ..." for a parse error). Empty when none.
std::string ErrorField(absl::string_view message) {
  absl::ConsumePrefix(&message, "body JSON: ");
  const size_t colon = message.find(": ");
  if (colon == absl::string_view::npos || colon == 0 || colon > 64) return "";
  const absl::string_view field = message.substr(0, colon);
  for (char c : field) {
    if (!absl::ascii_isalnum(c) && c != '_' && c != '.' && c != '[' && c != ']' && c != '-') {
      return "";
    }
  }
  return std::string(field);
}

// The path, within a SweepSpec's JSON, of a field the domain's messages name
// ("eps: ..." is about the intensities list; "param delta: ..." the params map).
std::string SpecFieldPath(absl::string_view field) {
  static constexpr const char* kSpecFields[] = {
      "model",   "dim",         "width",   "depth", "boundary", "particles", "equilibrate",
      "average", "every",       "seed",    "protocol", "label", "tags",      "preset",
      "params",  "intensities", "intensity_kind"};
  if (field == "eps" || field == "expansion" || field == "gamma") return "intensities";
  if (absl::ConsumePrefix(&field, "param ")) return absl::StrCat("params.", field);
  for (const char* f : kSpecFields) {
    if (field == f) return std::string(field);
  }
  return "";
}

// Where a status's field path is kept once it is known.
constexpr char kFieldPayload[] = "type.tapsim.dev/field-path";

}  // namespace

absl::Status InRequest(absl::Status status, absl::string_view spec_path) {
  if (status.ok() || status.GetPayload(kFieldPayload).has_value()) return status;
  absl::string_view message = status.message();
  if (absl::StartsWith(message, "body JSON: ")) return status;  // a path already
  const size_t colon = message.find(": ");
  if (colon == absl::string_view::npos) return status;
  const std::string path = SpecFieldPath(message.substr(0, colon));
  if (path.empty()) return status;
  status.SetPayload(kFieldPayload, absl::Cord(absl::StrCat(spec_path, ".", path)));
  return status;
}

std::string ErrorJson(const absl::Status& status, absl::string_view request_id) {
  std::string out = absl::StrCat("{\"error\":{\"code\":", wire::HttpStatusCode(status),
                                 ",\"status\":", JsonQuote(absl::StatusCodeToString(status.code())),
                                 ",\"message\":", JsonQuote(status.message()));
  const auto path = status.GetPayload(kFieldPayload);
  const std::string field = path ? std::string(*path) : ErrorField(status.message());
  if (!field.empty()) absl::StrAppend(&out, ",\"field\":", JsonQuote(field));
  if (!request_id.empty()) absl::StrAppend(&out, ",\"requestId\":", JsonQuote(request_id));
  return out + "}}";
}

void SendError(httplib::Response& res, const absl::Status& status) {
  const wire::ClientStatus client = wire::ForClient(status);
  res.status = wire::HttpStatusCode(client.status);
  res.set_header("X-Request-Id", client.request_id);
  res.set_content(ErrorJson(client.status, client.request_id), kJson);
}

void SendJson(httplib::Response& res, const google::protobuf::Message& message) {
  res.status = 200;
  res.set_content(wire::MessageToJson(message, /*indent=*/false), kJson);
}

}  // namespace tapsim::server::internal
