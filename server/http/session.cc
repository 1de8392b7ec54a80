#include "server/http/session.h"

#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/struct.pb.h"
#include "server/http/http_auth.h"
#include "server/http/query.h"
#include "server/http/rest_reply.h"
#include "util/status_macros.h"
#include "util/text.h"
#include "wire/json.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server::internal {
namespace {

// The token of a sign-in body: {"token": "..."} and nothing else.
absl::StatusOr<std::string> TokenOf(const httplib::Request& req) {
  if (req.body.empty()) {
    return absl::InvalidArgumentError("body: {\"token\": \"...\"} is required");
  }
  google::protobuf::Struct body;
  TAPSIM_RETURN_IF_ERROR(wire::MessageFromJson(req.body, "body", &body));
  for (const auto& [key, value] : body.fields()) {
    if (key != "token") {
      return absl::InvalidArgumentError(
          absl::StrCat("body JSON: ", TruncateUtf8(key, 64), ": Cannot find field."));
    }
  }
  const auto it = body.fields().find("token");
  if (it == body.fields().end() ||
      it->second.kind_case() != google::protobuf::Value::kStringValue) {
    return absl::InvalidArgumentError("token: must be the token, in a JSON string");
  }
  return it->second.string_value();
}

// Whether `token` may go into a cookie as it is (tokens are
// "tapsim_<id>_<hex>"; anything else was refused by the authenticator).
bool CookieSafe(const std::string& token) {
  for (char c : token) {
    if (!absl::ascii_isalnum(c) && c != '_' && c != '-') return false;
  }
  return !token.empty();
}

std::string Cookie(const std::string& value, bool secure, bool clear) {
  return absl::StrCat(kTokenCookie, "=", value, "; HttpOnly; SameSite=Strict; Path=/",
                      clear ? "; Max-Age=0" : "", secure ? "; Secure" : "");
}

void SendStruct(httplib::Response& res, const google::protobuf::Struct& body) {
  res.status = 200;
  res.set_header("Cache-Control", "no-store");
  res.set_content(wire::MessageToJson(body, /*indent=*/false), kJson);
}

}  // namespace

absl::Status ServeSignIn(const Authenticator* auth, bool secure, const httplib::Request& req,
                         httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  TAPSIM_ASSIGN_OR_RETURN(const std::string token, TokenOf(req));
  Principal who{"anonymous", Role::kAdmin};
  if (auth != nullptr) {
    TAPSIM_ASSIGN_OR_RETURN(who, auth->Authenticate(absl::StrCat("Bearer ", token)));
    if (!CookieSafe(token)) return absl::UnauthenticatedError("token: not a tapsim token");
    res.set_header("Set-Cookie", Cookie(token, secure, /*clear=*/false));
  }
  google::protobuf::Struct body;
  (*body.mutable_fields())["user"].set_string_value(who.user);
  (*body.mutable_fields())["role"].set_string_value(std::string(RoleName(who.role)));
  SendStruct(res, body);
  return absl::OkStatus();
}

absl::Status ServeSignOut(bool secure, const httplib::Request& req, httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  res.set_header("Set-Cookie", Cookie("", secure, /*clear=*/true));
  SendStruct(res, google::protobuf::Struct());
  return absl::OkStatus();
}

}  // namespace tapsim::server::internal
