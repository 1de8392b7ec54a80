#include "server/http/http_guard.h"

#include <arpa/inet.h>
#include <sys/socket.h>

#include <algorithm>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "wire/status_mapping.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server::internal {
namespace {

// A header value fit to quote in an error message: printable ASCII, cut.
std::string Quoted(absl::string_view text) {
  std::string out = "'";
  for (char c : text.substr(0, 100)) out += absl::ascii_isprint(c) ? c : '?';
  if (text.size() > 100) out += "...";
  return out + "'";
}

// The port of a Host header value ("" when it gives none).
std::string PortOf(absl::string_view host) {
  host = absl::StripAsciiWhitespace(host);
  if (absl::StartsWith(host, "[")) {
    const size_t close = host.find(']');
    if (close == absl::string_view::npos) return "";
    absl::string_view rest = host.substr(close + 1);
    return absl::ConsumePrefix(&rest, ":") ? std::string(rest) : "";
  }
  if (std::count(host.begin(), host.end(), ':') != 1) return "";
  return std::string(host.substr(host.find(':') + 1));
}

bool IsIpAddress(const std::string& name, bool* loopback) {
  unsigned char buf[16];
  if (inet_pton(AF_INET, name.c_str(), buf) == 1) {
    *loopback = buf[0] == 127;
    return true;
  }
  if (inet_pton(AF_INET6, name.c_str(), buf) == 1) {
    static const unsigned char kLoopback6[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
    *loopback = std::equal(buf, buf + 16, kLoopback6);
    return true;
  }
  *loopback = false;
  return false;
}

bool IsLoopbackName(const std::string& name) {
  bool loopback = false;
  return name == "localhost" || (IsIpAddress(name, &loopback) && loopback);
}

bool IsWildcard(const std::string& name) { return name.empty() || name == "0.0.0.0" || name == "::"; }

bool ChangesState(absl::string_view method) {
  return method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
}

}  // namespace

std::string HostName(absl::string_view host) {
  host = absl::StripAsciiWhitespace(host);
  std::string name;
  if (absl::StartsWith(host, "[")) {
    const size_t close = host.find(']');
    name = std::string(host.substr(1, close == absl::string_view::npos ? host.npos : close - 1));
  } else if (std::count(host.begin(), host.end(), ':') == 1) {
    name = std::string(host.substr(0, host.find(':')));
  } else {
    name = std::string(host);  // a name, or an IPv6 address without brackets
  }
  absl::AsciiStrToLower(&name);
  if (absl::EndsWith(name, ".")) name.pop_back();
  return name;
}

bool HostAllowed(const HttpGuardOptions& options, absl::string_view host_header) {
  if (absl::StripAsciiWhitespace(host_header).empty()) return true;
  const std::string name = HostName(host_header);
  if (name.empty()) return false;
  for (const std::string& allowed : options.allowed_hosts) {
    if (HostName(allowed) == name) return true;
  }
  const std::string listen = HostName(options.listen_host);
  if (name == listen) return true;
  bool loopback = false;
  if (IsWildcard(listen)) return name == "localhost" || IsIpAddress(name, &loopback);
  return IsLoopbackName(listen) && IsLoopbackName(name);
}

absl::Status CheckHost(const HttpGuardOptions& options, absl::string_view host_header) {
  if (HostAllowed(options, host_header)) return absl::OkStatus();
  return absl::PermissionDeniedError(absl::StrCat(
      "Host: ", Quoted(host_header),
      " is not a name of this server (a page of another site reaching it through DNS?); "
      "an admin can allow the name with tapsim-server --http-allowed-host NAME"));
}

absl::Status CheckOrigin(const HttpGuardOptions& options, absl::string_view method,
                         absl::string_view origin, absl::string_view host_header) {
  if (!ChangesState(method) || origin.empty()) return absl::OkStatus();
  const std::string scheme = options.tls ? "https" : "http";
  const std::string default_port = options.tls ? "443" : "80";
  absl::string_view rest = absl::StripAsciiWhitespace(origin);
  bool same = absl::ConsumePrefix(&rest, scheme + "://") && !rest.empty() &&
              rest.find('/') == absl::string_view::npos;
  if (same) {
    std::string origin_port = PortOf(rest), host_port = PortOf(host_header);
    if (origin_port.empty()) origin_port = default_port;
    if (host_port.empty()) host_port = default_port;
    same = HostName(rest) == HostName(host_header) && origin_port == host_port;
  }
  if (same) return absl::OkStatus();
  return absl::PermissionDeniedError(
      absl::StrCat("Origin: ", Quoted(origin),
                   " is not this server's origin: a page of another site may not change "
                   "anything here"));
}

absl::Status CheckContentType(absl::string_view method, absl::string_view content_type,
                              bool has_body) {
  if (!ChangesState(method)) return absl::OkStatus();
  absl::string_view media = content_type.substr(0, content_type.find(';'));
  media = absl::StripAsciiWhitespace(media);
  if (media.empty() && !has_body) return absl::OkStatus();
  if (absl::AsciiStrToLower(media) == "application/json") return absl::OkStatus();
  return wire::WithHttpStatus(
      absl::InvalidArgumentError(absl::StrCat(
          "Content-Type: a ", method, " body must be application/json, got ",
          media.empty() ? std::string("none") : Quoted(media))),
      415);
}

absl::Status GuardRequest(const HttpGuardOptions& options, const httplib::Request& req) {
  const std::string host = req.get_header_value("Host");
  if (absl::Status st = CheckHost(options, host); !st.ok()) return st;
  if (absl::Status st = CheckOrigin(options, req.method, req.get_header_value("Origin"), host);
      !st.ok()) {
    return st;
  }
  const std::string length = req.get_header_value("Content-Length");
  const bool has_body = (!length.empty() && length != "0") || req.has_header("Transfer-Encoding");
  return CheckContentType(req.method, req.get_header_value("Content-Type"), has_body);
}

std::vector<std::pair<std::string, std::string>> SecurityHeaders() {
  return {
      {"Content-Security-Policy",
       "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self'; "
       "object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'"},
      {"X-Content-Type-Options", "nosniff"},
      {"Referrer-Policy", "no-referrer"},
      {"X-Frame-Options", "DENY"},
  };
}

}  // namespace tapsim::server::internal
