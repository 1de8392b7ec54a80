#include "client/rpc.h"

#include <chrono>

#include "absl/time/clock.h"
#include "client/commands/status.h"
#include "client/testing/fake_tapsim.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::client {
namespace {

using testing::FakeTapSimServer;
using ::testing::HasSubstr;
using testing::MakeRun;
namespace v1 = ::tapsim::v1;

TEST(RunNameTest, TakesBothForms) {
  EXPECT_EQ(*RunName("7"), "runs/7");
  EXPECT_EQ(*RunName("runs/7"), "runs/7");
  EXPECT_EQ(*RunName(" runs/12 "), "runs/12");
  for (const char* bad : {"", "runs/", "runs/7/tasks/0", "jobs/7", "a b"}) {
    const auto name = RunName(bad);
    EXPECT_EQ(name.status().code(), absl::StatusCode::kInvalidArgument) << bad;
  }
}

TEST(ExitCodeTest, BadInputIsTwoOtherFailuresOne) {
  EXPECT_EQ(ExitCode(absl::OkStatus()), 0);
  EXPECT_EQ(ExitCode(absl::InvalidArgumentError("particles: ...")), 2);
  for (const absl::Status& st :
       {absl::NotFoundError("x"), absl::FailedPreconditionError("x"), absl::UnavailableError("x"),
        absl::DeadlineExceededError("x"), absl::PermissionDeniedError("x"),
        absl::InternalError("x"), absl::CancelledError("x")}) {
    EXPECT_EQ(ExitCode(st), 1) << st;
  }
}

TEST(ErrorMessageTest, UnavailableSaysHowToStartAServer) {
  CallOptions call;
  call.server = "lab:7070";
  const std::string msg = ErrorMessage(absl::UnavailableError("connection refused"), call);
  EXPECT_THAT(msg, HasSubstr("the server at lab:7070 is not reachable"));
  EXPECT_THAT(msg, HasSubstr("tapsim-server --db FILE"));
  call.timeout_seconds = 2.5;
  EXPECT_THAT(ErrorMessage(absl::DeadlineExceededError("late"), call),
              HasSubstr("2.5 s (--timeout)"));
  EXPECT_EQ(ErrorMessage(absl::NotFoundError("no run runs/9"), call), "no run runs/9");
}

// UNAVAILABLE from a server that answered (its database is locked) is not
// "start a server".
TEST(ErrorMessageTest, UnavailableDatabaseSaysTheServerCannotWriteIt) {
  CallOptions call;
  call.server = "lab:7070";
  const std::string msg = ErrorMessage(
      absl::UnavailableError("database /srv/lab.db: exec: database is locked"), call);
  EXPECT_EQ(msg,
            "the server at lab:7070 cannot write its database now, so nothing was changed: "
            "database /srv/lab.db: exec: database is locked");
}

TEST(CheckTest, FormatAndCallOptions) {
  EXPECT_TRUE(CheckFormat("csv").ok());
  EXPECT_THAT(std::string(CheckFormat("xml").message()), HasSubstr("--format"));
  CallOptions call;
  EXPECT_TRUE(CheckCallOptions(call).ok());
  call.timeout_seconds = 0;
  EXPECT_THAT(std::string(CheckCallOptions(call).message()), HasSubstr("--timeout"));
  call.timeout_seconds = 1;
  call.server = "nocolon";
  EXPECT_THAT(std::string(CheckCallOptions(call).message()), HasSubstr("--server"));
}

TEST(DefaultOwnerTest, IsUserAtHost) {
  const std::string owner = DefaultOwner();
  EXPECT_NE(owner.find('@'), std::string::npos) << owner;
  EXPECT_GT(owner.find('@'), 0u);
}

// The server takes 1 to 64 bytes of letters, digits and . _ @ - as a user
// name (server::CheckUserName): `tapsim run` must not fail on a host name
// that is long or odd.
TEST(DefaultOwnerTest, IsAlwaysAUserNameTheServerTakes) {
  EXPECT_EQ(OwnerName("ada", "lab-7.example.org"), "ada@lab-7.example.org");
  EXPECT_EQ(OwnerName("first last", "h\x01st"), "first_last@h_st");
  const std::string long_name = OwnerName("ada", std::string(100, 'h'));
  EXPECT_EQ(long_name.size(), 64u);
  EXPECT_EQ(long_name.substr(0, 5), "ada@h");
}

TEST(CallContextTest, OwnerMetadataAndDeadlineArrive) {
  FakeTapSimServer fake;
  fake.service().runs = {MakeRun(1, v1::Run::RUNNING)};
  auto stub = fake.NewStub();
  CallOptions call;
  call.server = fake.address();
  call.owner = "bob@bench";
  call.timeout_seconds = 7;
  ASSERT_TRUE(GetRun(*stub, "runs/1", call).ok());
  call.owner.clear();  // the default: $USER@hostname
  ASSERT_TRUE(GetRun(*stub, "runs/1", call).ok());
  const auto calls = fake.service().calls();
  ASSERT_EQ(calls.size(), 2u);
  EXPECT_EQ(calls[0].owner, "bob@bench");
  EXPECT_TRUE(calls[0].has_deadline);
  EXPECT_GT(calls[0].deadline_seconds, 5);
  EXPECT_LE(calls[0].deadline_seconds, 7.01);
  EXPECT_EQ(calls[1].owner, DefaultOwner());
}

TEST(CallContextTest, StreamContextHasOwnerButNoDeadline) {
  const auto context = NewStreamContext(CallOptions{});
  EXPECT_EQ(context->deadline(), std::chrono::system_clock::time_point::max());
  const auto unary = NewCallContext(CallOptions{});
  EXPECT_LT(unary->deadline(), std::chrono::system_clock::now() + std::chrono::seconds(31));
}

TEST(CallContextTest, NothingListeningIsUnavailableQuickly) {
  CallOptions call;
  call.server = "127.0.0.1:1";
  auto stub = v1::TapSim::NewStub(MakeChannel(call));
  call.timeout_seconds = 5;
  const absl::Time start = absl::Now();
  const auto run = GetRun(*stub, "runs/5", call);
  EXPECT_LT(absl::Now() - start, absl::Seconds(4));
  EXPECT_EQ(run.status().code(), absl::StatusCode::kUnavailable) << run.status();
  EXPECT_EQ(ExitCode(run.status()), 1);
}

}  // namespace
}  // namespace tapsim::client
