#include "server/auth.h"

#include <memory>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/store/sqlite_store.h"

namespace tapsim::server {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = store::SqliteStore::Open(":memory:");
    ASSERT_TRUE(s.ok()) << s.status();
    store_ = *std::move(s);
  }
  std::string Make(absl::string_view user, Role role) {
    auto t = CreateToken(*store_, user, role, absl::FromUnixSeconds(1000));
    EXPECT_TRUE(t.ok()) << t.status();
    return t.ok() ? *t : "";
  }
  std::unique_ptr<store::SqliteStore> store_;
};

TEST_F(AuthTest, ATokenNamesItsUserAndRole) {
  const std::string token = Make("ada", Role::kSubmitter);
  EXPECT_THAT(token, StartsWith("tapsim_1_"));
  EXPECT_EQ(token.size(), std::string("tapsim_1_").size() + 64);
  Authenticator auth(store_.get());
  auto who = auth.Authenticate("Bearer " + token);
  ASSERT_TRUE(who.ok()) << who.status();
  EXPECT_EQ(who->user, "ada");
  EXPECT_EQ(who->role, Role::kSubmitter);
}

TEST_F(AuthTest, OnlyTheHashOfTheSecretIsStored) {
  const std::string token = Make("ada", Role::kViewer);
  auto rows = store_->ListTokens();
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 1u);
  const std::string secret = token.substr(std::string("tapsim_1_").size());
  EXPECT_EQ((*rows)[0].secret_hash.size(), 64u);
  EXPECT_NE((*rows)[0].secret_hash, secret);
  EXPECT_EQ(token.find((*rows)[0].secret_hash), std::string::npos);
}

TEST_F(AuthTest, MissingMalformedWrongAndRevokedTokensAreUnauthenticated) {
  const std::string token = Make("ada", Role::kAdmin);
  Authenticator auth(store_.get());
  std::string wrong = token;
  wrong.back() = wrong.back() == '0' ? '1' : '0';
  for (const std::string& header :
       {std::string(), std::string("Basic abc"), std::string("Bearer nonsense"),
        std::string("Bearer tapsim_9_abcd"), "Bearer " + wrong, "Bearer tapsim_x_" + token,
        "Bearer " + std::string(300, 'a')}) {
    auto who = auth.Authenticate(header);
    EXPECT_EQ(who.status().code(), absl::StatusCode::kUnauthenticated) << header;
    EXPECT_THAT(who.status().message(), ::testing::Not(HasSubstr(token))) << header;
  }
  ASSERT_TRUE(store_->RevokeToken(1, absl::FromUnixSeconds(2000)).ok());
  auto who = auth.Authenticate("Bearer " + token);
  EXPECT_EQ(who.status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_THAT(who.status().message(), HasSubstr("revoked"));
  EXPECT_EQ(store_->RevokeToken(7, absl::Now()).code(), absl::StatusCode::kNotFound);
}

TEST_F(AuthTest, UserNamesAreChecked) {
  for (absl::string_view bad : {"", "a b", "\x1b]52", "caf\xC3\xA9", "x/y"}) {
    EXPECT_EQ(CreateToken(*store_, bad, Role::kViewer, absl::Now()).status().code(),
              absl::StatusCode::kInvalidArgument)
        << bad;
  }
  EXPECT_FALSE(CreateToken(*store_, std::string(65, 'a'), Role::kViewer, absl::Now()).ok());
  EXPECT_TRUE(CreateToken(*store_, "ada.lovelace@lab-1_x", Role::kViewer, absl::Now()).ok());
}

TEST_F(AuthTest, DisabledAuthMakesEveryCallerAnAnonymousAdmin) {
  Authenticator auth = Authenticator::Disabled();
  auto who = auth.Authenticate("");
  ASSERT_TRUE(who.ok());
  EXPECT_EQ(who->user, "anonymous");
  EXPECT_EQ(who->role, Role::kAdmin);
}

TEST_F(AuthTest, ProcessTokensAreNeverStored) {
  Authenticator auth(store_.get());
  auto token = auth.AddProcessToken({"local", Role::kAdmin});
  ASSERT_TRUE(token.ok());
  EXPECT_THAT(*token, StartsWith("tapsim_0_"));
  auto who = auth.Authenticate("Bearer " + *token);
  ASSERT_TRUE(who.ok()) << who.status();
  EXPECT_EQ(who->user, "local");
  EXPECT_TRUE(store_->ListTokens()->empty());
  EXPECT_FALSE(auth.Authenticate("Bearer tapsim_0_00").ok());
}

TEST(AuthPolicyTest, RolesAllowWhatTheIssueSays) {
  const Principal viewer{"v", Role::kViewer}, submitter{"s", Role::kSubmitter},
      admin{"a", Role::kAdmin}, worker{"w", Role::kWorker};
  for (Method m : {Method::kGetRun, Method::kListRuns, Method::kWatchRun, Method::kGetResults,
                   Method::kGetPacking, Method::kMetrics, Method::kGetReport}) {
    EXPECT_TRUE(Authorize(viewer, m).ok());
    EXPECT_TRUE(Authorize(submitter, m).ok());
    EXPECT_TRUE(Authorize(admin, m).ok());
    EXPECT_EQ(Authorize(worker, m).code(), absl::StatusCode::kPermissionDenied);
  }
  for (Method m : {Method::kSubmitSweep, Method::kCancelRun, Method::kRetryRun}) {
    EXPECT_EQ(Authorize(viewer, m).code(), absl::StatusCode::kPermissionDenied);
    EXPECT_TRUE(Authorize(submitter, m).ok());
    EXPECT_TRUE(Authorize(admin, m).ok());
    EXPECT_EQ(Authorize(worker, m).code(), absl::StatusCode::kPermissionDenied);
  }
  for (Method m : {Method::kLeaseTask, Method::kTaskStream, Method::kCompleteTask,
                   Method::kFailTask}) {
    EXPECT_EQ(Authorize(viewer, m).code(), absl::StatusCode::kPermissionDenied);
    EXPECT_EQ(Authorize(submitter, m).code(), absl::StatusCode::kPermissionDenied);
    EXPECT_TRUE(Authorize(worker, m).ok());
  }
  EXPECT_TRUE(AuthorizeOwner(submitter, "s", "runs/1").ok());
  EXPECT_EQ(AuthorizeOwner(submitter, "t", "runs/1").code(), absl::StatusCode::kPermissionDenied);
  EXPECT_TRUE(AuthorizeOwner(admin, "t", "runs/1").ok());
  EXPECT_THAT(Authorize(viewer, Method::kSubmitSweep).message(),
              HasSubstr("viewer role of user 'v' may not call SubmitSweep"));
}

TEST(AuthPolicyTest, RolesParseAndPrint) {
  for (Role r : {Role::kViewer, Role::kSubmitter, Role::kAdmin, Role::kWorker}) {
    EXPECT_EQ(*ParseRole(RoleName(r)), r);
  }
  EXPECT_FALSE(ParseRole("root").ok());
}

}  // namespace
}  // namespace tapsim::server
