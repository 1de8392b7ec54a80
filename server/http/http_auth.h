// Who is calling, for the REST face: the `Authorization: Bearer <token>`
// header, or the dashboard's HttpOnly tapsim_token cookie.
#ifndef TAPSIM_SERVER_HTTP_HTTP_AUTH_H_
#define TAPSIM_SERVER_HTTP_HTTP_AUTH_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/auth.h"

namespace httplib {
struct Request;
}

namespace tapsim::server::internal {

// The cookie the dashboard keeps its token in (HttpOnly, SameSite=Strict).
inline constexpr absl::string_view kTokenCookie = "tapsim_token";

// The value of cookie `name` in the request's Cookie header, or "".
std::string CookieValue(const httplib::Request& req, absl::string_view name);

// The caller of `req`; a null `auth` names every caller an anonymous admin
// (--no-auth). UNAUTHENTICATED without a valid token.
absl::StatusOr<Principal> HttpCaller(const Authenticator* auth, const httplib::Request& req);

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_HTTP_AUTH_H_
