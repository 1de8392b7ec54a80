// How the REST face answers: JSON bodies, and errors as
//   {"error": {"code": 400, "status": "INVALID_ARGUMENT", "message": "...", "field": "...",
//              "requestId": "6f3a09c1d2e4b5a7"}}
// with the HTTP status, and the message a client may see, from
// wire/status_mapping (the one mapping place); the id is in the X-Request-Id
// header too, and in the server's log beside the original of a redacted error.
#ifndef TAPSIM_SERVER_HTTP_REST_REPLY_H_
#define TAPSIM_SERVER_HTTP_REST_REPLY_H_

#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace google::protobuf {
class Message;
}
namespace httplib {
struct Response;
}

namespace tapsim::server::internal {

inline constexpr const char* kJson = "application/json; charset=utf-8";

// The error body for `status` (already as the client may see it: see
// wire::ForClient); "field" only when its message starts with one ("field:
// ..." or "body JSON: field.path: ..."), "requestId" unless `request_id` is
// empty.
//
// "field" is the JSON path of the request the error is about: a field a
// message names in the domain's words ("particles", "eps", "param delta")
// becomes its path in the request's JSON with `RequestFieldPath` ("spec.particles",
// "spec.intensities", "spec.params.delta").
std::string ErrorJson(const absl::Status& status, absl::string_view request_id = "");
// `status` with the JSON path of its field within a request whose spec sits
// at `spec_path` ("spec" for a SubmitSweepRequest); unchanged when its message
// names no field of a spec or already names a path.
absl::Status InRequest(absl::Status status, absl::string_view spec_path);
// Sets the HTTP status, the X-Request-Id header and the error body of
// wire::ForClient(status).
void SendError(httplib::Response& res, const absl::Status& status);
// 200 with `message` in protobuf's JSON mapping, on one line.
void SendJson(httplib::Response& res, const google::protobuf::Message& message);

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_REST_REPLY_H_
