// Issue 15, "Browsers": the checks the REST face makes before any route.
#include "server/http/http_guard.h"

#include <map>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "wire/status_mapping.h"

namespace tapsim::server::internal {
namespace {

using ::testing::HasSubstr;

HttpGuardOptions Listening(const std::string& host, std::vector<std::string> allowed = {}) {
  HttpGuardOptions o;
  o.listen_host = host;
  o.allowed_hosts = std::move(allowed);
  return o;
}

TEST(HttpGuardTest, HostNamesWithoutPortsOrBrackets) {
  EXPECT_EQ(HostName("127.0.0.1:8080"), "127.0.0.1");
  EXPECT_EQ(HostName("LocalHost"), "localhost");
  EXPECT_EQ(HostName("[::1]:8080"), "::1");
  EXPECT_EQ(HostName("lab.example.org.:443"), "lab.example.org");
  EXPECT_EQ(HostName("::1"), "::1");
}

TEST(HttpGuardTest, ALoopbackListenerAnswersLoopbackNamesOnly) {
  const HttpGuardOptions o = Listening("127.0.0.1");
  for (const char* ok : {"127.0.0.1:8080", "localhost:8080", "LOCALHOST", "[::1]:8080", "127.0.0.2",
                         ""}) {
    EXPECT_TRUE(HostAllowed(o, ok)) << ok;
  }
  // DNS rebinding: a name of the attacker's that resolves to 127.0.0.1.
  for (const char* bad : {"evil.example:8080", "evil.example", "127.0.0.1.evil.example",
                          "10.0.0.5:8080", "localhost.evil.example", ":8080"}) {
    EXPECT_FALSE(HostAllowed(o, bad)) << bad;
  }
  const absl::Status st = CheckHost(o, "evil.example:8080");
  EXPECT_EQ(st.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(wire::HttpStatusCode(st), 403);
  EXPECT_THAT(std::string(st.message()), HasSubstr("--http-allowed-host"));
  EXPECT_THAT(std::string(st.message()), HasSubstr("'evil.example:8080'"));
}

TEST(HttpGuardTest, AllowedHostsAndOtherListeners) {
  const HttpGuardOptions named = Listening("127.0.0.1", {"Lab.Example.org", "proxy:443"});
  EXPECT_TRUE(HostAllowed(named, "lab.example.org:8080"));
  EXPECT_TRUE(HostAllowed(named, "proxy"));
  EXPECT_FALSE(HostAllowed(named, "example.org"));

  const HttpGuardOptions any = Listening("0.0.0.0");
  EXPECT_TRUE(HostAllowed(any, "10.1.2.3:8080"));  // an address is no rebinding
  EXPECT_TRUE(HostAllowed(any, "[fe80::1]:8080"));
  EXPECT_TRUE(HostAllowed(any, "localhost:8080"));
  EXPECT_FALSE(HostAllowed(any, "lab.example.org:8080"));

  const HttpGuardOptions one = Listening("10.1.2.3");
  EXPECT_TRUE(HostAllowed(one, "10.1.2.3:8080"));
  EXPECT_FALSE(HostAllowed(one, "127.0.0.1:8080"));
  EXPECT_FALSE(HostAllowed(one, "10.1.2.4:8080"));
}

TEST(HttpGuardTest, StateChangesOnlyFromTheServersOwnOrigin) {
  const HttpGuardOptions o = Listening("127.0.0.1");
  const char* host = "127.0.0.1:8080";
  EXPECT_TRUE(CheckOrigin(o, "POST", "http://127.0.0.1:8080", host).ok());
  EXPECT_TRUE(CheckOrigin(o, "POST", "", host).ok());  // not a browser
  EXPECT_TRUE(CheckOrigin(o, "GET", "http://evil.example", host).ok());
  EXPECT_TRUE(CheckOrigin(o, "POST", "http://localhost", "localhost:80").ok());
  for (const char* method : {"POST", "PUT", "PATCH", "DELETE"}) {
    for (const char* bad : {"http://evil.example", "null", "http://127.0.0.1:8081",
                            "https://127.0.0.1:8080", "http://127.0.0.1:8080/x",
                            "http://localhost:8080"}) {
      const absl::Status st = CheckOrigin(o, method, bad, host);
      EXPECT_EQ(st.code(), absl::StatusCode::kPermissionDenied) << method << " " << bad;
      EXPECT_EQ(wire::HttpStatusCode(st), 403);
    }
  }
  HttpGuardOptions tls = o;
  tls.tls = true;
  EXPECT_TRUE(CheckOrigin(tls, "POST", "https://127.0.0.1:8080", host).ok());
  EXPECT_FALSE(CheckOrigin(tls, "POST", "http://127.0.0.1:8080", host).ok());
}

TEST(HttpGuardTest, BodiesAreJsonOnly) {
  EXPECT_TRUE(CheckContentType("POST", "application/json", true).ok());
  EXPECT_TRUE(CheckContentType("POST", "Application/JSON; charset=utf-8", true).ok());
  EXPECT_TRUE(CheckContentType("POST", "", false).ok());
  EXPECT_TRUE(CheckContentType("GET", "text/plain", true).ok());
  // What an HTML form of another site can send, and a body without a type.
  for (const char* type : {"text/plain", "application/x-www-form-urlencoded",
                           "multipart/form-data; boundary=x", ""}) {
    const absl::Status st = CheckContentType("POST", type, true);
    EXPECT_EQ(wire::HttpStatusCode(st), 415) << type;
    EXPECT_THAT(std::string(st.message()), HasSubstr("application/json"));
  }
  // A form with no fields has an empty body, but its type gives it away.
  EXPECT_EQ(wire::HttpStatusCode(CheckContentType("POST", "application/x-www-form-urlencoded",
                                                  false)),
            415);
  EXPECT_EQ(wire::HttpStatusCode(CheckContentType("DELETE", "text/plain", true)), 415);
}

TEST(HttpGuardTest, SecurityHeadersForbidInlineScriptAndFraming) {
  std::map<std::string, std::string> h;
  for (const auto& [name, value] : SecurityHeaders()) h[name] = value;
  EXPECT_THAT(h["Content-Security-Policy"], HasSubstr("default-src 'self'"));
  EXPECT_THAT(h["Content-Security-Policy"], HasSubstr("frame-ancestors 'none'"));
  EXPECT_THAT(h["Content-Security-Policy"], ::testing::Not(HasSubstr("unsafe-inline")));
  EXPECT_EQ(h["X-Content-Type-Options"], "nosniff");
  EXPECT_EQ(h["Referrer-Policy"], "no-referrer");
  EXPECT_EQ(h["X-Frame-Options"], "DENY");
}

}  // namespace
}  // namespace tapsim::server::internal
