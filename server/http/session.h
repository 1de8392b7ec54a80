// The dashboard's sign-in (issue 15): a browser cannot add an Authorization
// header to its own page loads and EventSource streams, so the dashboard
// trades a token for a cookie once:
//
//   POST   /v1/session  {"token": "tapsim_..."}  -> {"user": ..., "role": ...}
//          with Set-Cookie: tapsim_token=...; HttpOnly; SameSite=Strict; Path=/
//          (and Secure over HTTPS). 401 for a missing, unknown or revoked token.
//   DELETE /v1/session  -> {} with the cookie cleared.
//
// Both are open to every caller by nature: the token is in the body, not in
// the caller's header. The cookie is then read by server/http/http_auth.h
// like an Authorization header. HttpOnly keeps it from the page's scripts;
// SameSite=Strict keeps it off requests that other sites start, and
// http_guard refuses their Origin anyway.
#ifndef TAPSIM_SERVER_HTTP_SESSION_H_
#define TAPSIM_SERVER_HTTP_SESSION_H_

#include "absl/status/status.h"
#include "server/auth.h"

namespace httplib {
struct Request;
struct Response;
}

namespace tapsim::server::internal {

// `auth` null (--no-auth): every token signs in as the anonymous admin and
// no cookie is set. `secure`: the server speaks HTTPS.
absl::Status ServeSignIn(const Authenticator* auth, bool secure, const httplib::Request& req,
                         httplib::Response& res);
absl::Status ServeSignOut(bool secure, const httplib::Request& req, httplib::Response& res);

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_SESSION_H_
