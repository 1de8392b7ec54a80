// What the REST face refuses before any route sees a request, so that a web
// page of another site cannot use a browser on the lab's network against
// the server (issue 15, "Browsers"):
//
//   Host     must name this server: the listen address itself, a loopback
//            name (localhost, 127.0.0.1, [::1]) when it listens on loopback,
//            any IP address when it listens on all (0.0.0.0, ::), or a name
//            given with --http-allowed-host. Anything else is DNS rebinding
//            (evil.example resolving to 127.0.0.1) and gets 403
//            PERMISSION_DENIED (not 421 Misdirected Request: a refusal, like
//            every other, goes through wire/status_mapping, and the JSON
//            error names the flag that would allow the name).
//   Origin   on POST, PUT, PATCH and DELETE, when present, must be this
//            server's own origin (scheme and the Host header's name and
//            port): a foreign or "null" origin gets 403 PERMISSION_DENIED.
//   Content-Type
//            on those methods, a body must be application/json, and no
//            other type may be declared even without one (an HTML form's
//            types: urlencoded, multipart, text/plain): 415.
//
// Every response also carries SecurityHeaders(): a Content-Security-Policy
// that allows the dashboard's own files only (no inline script, no framing),
// nosniff, no referrer, and X-Frame-Options DENY.
#ifndef TAPSIM_SERVER_HTTP_HTTP_GUARD_H_
#define TAPSIM_SERVER_HTTP_HTTP_GUARD_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace httplib {
struct Request;
}

namespace tapsim::server::internal {

struct HttpGuardOptions {
  // The HOST of the --http address: "127.0.0.1", "0.0.0.0", "::", a name.
  std::string listen_host = "127.0.0.1";
  // More names (or addresses) clients may use (--http-allowed-host), e.g.
  // the name of a reverse proxy or of the lab's DNS entry.
  std::vector<std::string> allowed_hosts;
  bool tls = false;  // https: the scheme of this server's own origin
};

// The host part of a Host header value (or of an --http-allowed-host
// entry): lower case, without the port, an IPv6 address without brackets.
std::string HostName(absl::string_view host_header);
// Whether `host_header` names this server (see the file comment). An empty
// header passes: no browser omits it.
bool HostAllowed(const HttpGuardOptions& options, absl::string_view host_header);

// The three checks; OK, or the error to answer with (wire::HttpStatusCode of
// it is 403 or 415).
absl::Status CheckHost(const HttpGuardOptions& options, absl::string_view host_header);
absl::Status CheckOrigin(const HttpGuardOptions& options, absl::string_view method,
                         absl::string_view origin, absl::string_view host_header);
absl::Status CheckContentType(absl::string_view method, absl::string_view content_type,
                              bool has_body);
// All three, on a request whose headers are read (its body need not be).
absl::Status GuardRequest(const HttpGuardOptions& options, const httplib::Request& req);

// The headers every response carries.
std::vector<std::pair<std::string, std::string>> SecurityHeaders();

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_HTTP_GUARD_H_
