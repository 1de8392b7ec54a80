#include "server/http/http_auth.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server::internal {

std::string CookieValue(const httplib::Request& req, absl::string_view name) {
  for (absl::string_view part : absl::StrSplit(req.get_header_value("Cookie"), ';')) {
    part = absl::StripAsciiWhitespace(part);
    if (absl::ConsumePrefix(&part, name) && absl::ConsumePrefix(&part, "=")) {
      return std::string(part);
    }
  }
  return "";
}

absl::StatusOr<Principal> HttpCaller(const Authenticator* auth, const httplib::Request& req) {
  if (auth == nullptr) return Principal{"anonymous", Role::kAdmin};
  const std::string header = req.get_header_value("Authorization");
  if (!header.empty()) return auth->Authenticate(header);
  const std::string cookie = CookieValue(req, kTokenCookie);
  if (!cookie.empty()) return auth->Authenticate(absl::StrCat("Bearer ", cookie));
  return auth->Authenticate("");
}

}  // namespace tapsim::server::internal
