#include "server/host/listen_policy.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::server {
namespace {

using ::testing::HasSubstr;

TEST(ListenPolicyTest, LoopbackAddresses) {
  for (const char* a : {"", "127.0.0.1:7070", "127.1.2.3:0", "localhost:80", "[::1]:7070", ":8080"}) {
    EXPECT_TRUE(IsLoopbackAddress(a)) << a;
  }
  for (const char* a : {"0.0.0.0:7070", "[::]:7070", "10.0.0.5:7070", "lab.example:7070",
                        "128.0.0.1:1"}) {
    EXPECT_FALSE(IsLoopbackAddress(a)) << a;
  }
}

TEST(ListenPolicyTest, PlaintextBeyondLoopbackIsRefusedNamingTlsCert) {
  ServerOptions o;
  o.listen = "0.0.0.0:7070";
  absl::Status st = CheckListenPolicy(o, /*insecure_listen=*/false);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("--tls-cert"));
  EXPECT_TRUE(CheckListenPolicy(o, /*insecure_listen=*/true).ok());
  o.tls_cert_file = "cert.pem";
  o.tls_key_file = "key.pem";
  EXPECT_TRUE(CheckListenPolicy(o, false).ok());
  o = ServerOptions();
  o.http_listen = "0.0.0.0:8080";
  EXPECT_THAT(CheckListenPolicy(o, false).message(), HasSubstr("--http 0.0.0.0:8080"));
}

TEST(ListenPolicyTest, NoAuthOnlyOnLoopback) {
  ServerOptions o;
  o.require_tokens = false;
  EXPECT_TRUE(CheckListenPolicy(o, false).ok());
  o.listen = "0.0.0.0:7070";
  o.tls_cert_file = "cert.pem";
  absl::Status st = CheckListenPolicy(o, /*insecure_listen=*/true);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("--no-auth"));
}

}  // namespace
}  // namespace tapsim::server
