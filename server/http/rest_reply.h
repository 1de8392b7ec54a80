// How the REST face answers: JSON bodies, and errors as
//   {"error": {"code": 400, "status": "INVALID_ARGUMENT", "message": "...", "field": "..."}}
// with the HTTP status from wire/status_mapping (the one mapping place).
#ifndef TAPSIM_SERVER_HTTP_REST_REPLY_H_
#define TAPSIM_SERVER_HTTP_REST_REPLY_H_

#include <string>

#include "absl/status/status.h"

namespace google::protobuf {
class Message;
}
namespace httplib {
struct Response;
}

namespace tapsim::server::internal {

inline constexpr const char* kJson = "application/json; charset=utf-8";

// The error body for `status`; "field" only when its message starts with one
// ("field: ..." or "body JSON: field.path: ...").
std::string ErrorJson(const absl::Status& status);
// Sets the HTTP status and the error body of `status`.
void SendError(httplib::Response& res, const absl::Status& status);
// 200 with `message` in protobuf's JSON mapping, on one line.
void SendJson(httplib::Response& res, const google::protobuf::Message& message);

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_REST_REPLY_H_
