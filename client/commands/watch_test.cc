#include "client/commands/watch.h"

#include <atomic>
#include <cstdio>
#include <thread>

#include "absl/time/clock.h"
#include "client/testing/fake_tapsim.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;
using testing::FakeTapSimServer;
using ::testing::HasSubstr;
using testing::MakeRun;
using ::testing::Not;
using testing::ProgressEvent;
using testing::RunEvent;
using testing::SnapshotEvent;
using testing::SummaryEvent;

class WatchTest : public ::testing::Test {
 protected:
  WatchTest() : stub_(fake_.NewStub()), out_(std::tmpfile()) {
    options_.call.server = fake_.address();
    options_.call.owner = "carol@lab";
    options_.out = out_;
    options_.redraw_interval = absl::Milliseconds(10);
    options_.initial_backoff = absl::Milliseconds(10);
  }
  ~WatchTest() override { std::fclose(out_); }

  std::string Output() {
    std::fflush(out_);
    std::rewind(out_);
    std::string text;
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof(buf), out_)) > 0;) text.append(buf, n);
    return text;
  }

  FakeTapSimServer fake_;
  std::unique_ptr<v1::TapSim::Stub> stub_;
  std::FILE* out_;
  WatchViewOptions options_;
  const v1::Run run_ = MakeRun(1, v1::Run::RUNNING, 2);
};

TEST_F(WatchTest, ReturnsTheFinalRunAndLogsThePoints) {
  fake_.service().watch_scripts = {
      {.events = {SnapshotEvent(3, run_, 2), ProgressEvent(4, 0, 2, 4, 10), SummaryEvent(5, 0),
                  ProgressEvent(6, 1, 4, 4), SummaryEvent(7, 1),
                  RunEvent(8, run_, v1::Run::SUCCEEDED)}}};
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  ASSERT_TRUE(final_run.ok()) << final_run.status();
  EXPECT_EQ(final_run->state(), v1::Run::SUCCEEDED);
  EXPECT_EQ(FinalRunExitCode(*final_run, "watch"), 0);
  const std::string out = Output();
  EXPECT_THAT(out, HasSubstr("runs/1: RUNNING; 0 of 2 points finished"));
  EXPECT_THAT(out, HasSubstr("runs/1: task 0 (point epsilon 0.5): LEASED by node1:4121"));
  EXPECT_THAT(out, HasSubstr("runs/1: point 0 (epsilon 0.5) finished: phi 0.30000 +- 0.00003"));
  EXPECT_THAT(out, HasSubstr("runs/1: SUCCEEDED"));
  EXPECT_THAT(out, Not(HasSubstr("\x1b[")));  // plain lines: no terminal codes
  const auto requests = fake_.service().watch_requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].after_seq(), 0);
  EXPECT_FALSE(requests[0].include_samples());
  const auto calls = fake_.service().calls();
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0].owner, "carol@lab");
  EXPECT_FALSE(calls[0].has_deadline);  // a stream, not a unary call
}

TEST_F(WatchTest, ReconnectsAfterUnavailableWithAfterSeq) {
  v1::Run failed = run_;
  failed.set_error("task 1: the bed exploded");
  fake_.service().watch_scripts = {
      {.events = {SnapshotEvent(3, run_, 2), ProgressEvent(4, 0, 2, 4)},
       .end = grpc::Status(grpc::StatusCode::UNAVAILABLE, "server restarting")},
      {.events = {ProgressEvent(4, 0, 2, 4), SummaryEvent(5, 0),
                  RunEvent(6, failed, v1::Run::FAILED)}}};
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  ASSERT_TRUE(final_run.ok()) << final_run.status();
  EXPECT_EQ(final_run->state(), v1::Run::FAILED);
  const auto requests = fake_.service().watch_requests();
  ASSERT_EQ(requests.size(), 2u);
  EXPECT_EQ(requests[1].after_seq(), 4);  // the last event seen
  const std::string out = Output();
  EXPECT_THAT(out, HasSubstr("connection lost (server restarting); reconnecting in"));
  EXPECT_THAT(out, HasSubstr("runs/1: FAILED: task 1: the bed exploded"));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(FinalRunExitCode(*final_run, "watch"), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "tapsim watch: runs/1 FAILED: task 1: the bed exploded\n");
}

// A server shutting down cancels its streams, or ends them without the run's
// end: both are resumed.
TEST_F(WatchTest, ResumesStreamsTheServerCancelledOrEndedEarly) {
  fake_.service().watch_scripts = {
      {.events = {SnapshotEvent(3, run_, 2)},
       .end = grpc::Status(grpc::StatusCode::CANCELLED, "server shutting down")},
      {.events = {ProgressEvent(4, 0, 2, 4)}},  // ends OK, the run still RUNNING
      {.events = {RunEvent(5, run_, v1::Run::SUCCEEDED)}}};
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  ASSERT_TRUE(final_run.ok()) << final_run.status();
  EXPECT_EQ(final_run->state(), v1::Run::SUCCEEDED);
  const auto requests = fake_.service().watch_requests();
  ASSERT_EQ(requests.size(), 3u);
  EXPECT_EQ(requests[1].after_seq(), 3);
  EXPECT_EQ(requests[2].after_seq(), 4);
}

// A server resumed after the run's last event sends the final run with the
// seq it was asked to resume after: it must still end the watch.
TEST_F(WatchTest, AResumedStreamsFinalRunEndsTheWatchWhateverItsSeq) {
  fake_.service().watch_scripts = {
      {.events = {SnapshotEvent(3, run_, 2), ProgressEvent(4, 0, 2, 4)},
       .end = grpc::Status(grpc::StatusCode::UNAVAILABLE, "restarting")},
      {.events = {ProgressEvent(4, 0, 2, 4), RunEvent(4, run_, v1::Run::CANCELLED)}}};
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  ASSERT_TRUE(final_run.ok()) << final_run.status();
  EXPECT_EQ(final_run->state(), v1::Run::CANCELLED);
  EXPECT_EQ(fake_.service().watch_requests().size(), 2u);
}

TEST_F(WatchTest, AStreamEndingEarlyAsksTheRunItself) {
  fake_.service().runs = {MakeRun(1, v1::Run::SUCCEEDED, 2)};
  fake_.service().watch_scripts = {{.events = {SnapshotEvent(3, run_, 2)}}};  // ends OK, RUNNING
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  ASSERT_TRUE(final_run.ok()) << final_run.status();
  EXPECT_EQ(final_run->state(), v1::Run::SUCCEEDED);
  EXPECT_EQ(fake_.service().watch_requests().size(), 1u);
  EXPECT_THAT(Output(), HasSubstr("runs/1: SUCCEEDED"));
}

TEST_F(WatchTest, GivesUpWhenTheServerStaysAway) {
  options_.give_up_after = absl::Milliseconds(100);
  fake_.service().watch_scripts = {{.events = {SnapshotEvent(3, run_, 2)},
                                    .end = grpc::Status(grpc::StatusCode::UNAVAILABLE, "gone")}};
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  EXPECT_EQ(final_run.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_GE(fake_.service().watch_requests().size(), 2u);
}

TEST_F(WatchTest, AServerNeverReachedIsAnErrorAtOnce) {
  // No scripts: the fake answers UNAVAILABLE, as an absent server would.
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  EXPECT_EQ(final_run.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(fake_.service().watch_requests().size(), 1u);
}

TEST_F(WatchTest, NotFoundIsNotRetried) {
  fake_.service().watch_scripts = {
      {.events = {}, .end = grpc::Status(grpc::StatusCode::NOT_FOUND, "no run")}};
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  EXPECT_EQ(final_run.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(fake_.service().watch_requests().size(), 1u);
}

TEST_F(WatchTest, InterruptStopsTheWatchButNotTheRun) {
  fake_.service().watch_scripts = {
      {.events = {SnapshotEvent(3, run_, 2)}, .block_until_cancelled = true}};
  std::atomic<bool> interrupted{false};
  options_.interrupted = &interrupted;
  std::thread ctrl_c([&] {
    absl::SleepFor(absl::Milliseconds(150));
    interrupted = true;
  });
  const absl::Time start = absl::Now();
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  ctrl_c.join();
  EXPECT_EQ(final_run.status().code(), absl::StatusCode::kCancelled);
  EXPECT_LT(absl::Now() - start, absl::Seconds(3));
  for (const auto& call : fake_.service().calls()) EXPECT_NE(call.method, "CancelRun");
}

TEST_F(WatchTest, TerminalViewIsRedrawnInPlace) {
  options_.tty = true;
  fake_.service().watch_scripts = {
      {.events = {SnapshotEvent(3, run_, 2), ProgressEvent(4, 0, 2, 4, 10)},
       .end = grpc::Status(grpc::StatusCode::UNAVAILABLE, "blip")},
      {.events = {SummaryEvent(5, 0), RunEvent(6, run_, v1::Run::SUCCEEDED)}}};
  // Let a few frames be drawn between the two streams.
  options_.initial_backoff = absl::Milliseconds(60);
  auto final_run = WatchUntilDone(*stub_, "runs/1", options_);
  ASSERT_TRUE(final_run.ok()) << final_run.status();
  const std::string out = Output();
  EXPECT_THAT(out, HasSubstr("\x1b[2K"));   // lines cleared and redrawn
  EXPECT_THAT(out, HasSubstr("A\x1b[2K"));  // after moving the cursor up
  EXPECT_THAT(out, HasSubstr("runs/1  SUCCEEDED"));
  EXPECT_THAT(out, HasSubstr("0.30000 +- 0.00003"));  // the phi table
}

}  // namespace
}  // namespace tapsim::client
