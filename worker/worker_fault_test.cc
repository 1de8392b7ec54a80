// The worker against a server that cancels, fences, goes away, or outlives
// the worker's shutdown.
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "sim/sweep/task_run.h"
#include "worker/testing/fake_worker_queue.h"
#include "worker/testing/test_util.h"
#include "worker/testing/worker_fixture.h"
#include "worker/worker.h"

#include <algorithm>

// In the namespace of the test helpers (test_util.h, the fake, the fixture),
// which these tests use throughout.
namespace tapsim::worker::testing {
namespace {

using State = FakeWorkerQueue::State;

TEST(WorkerFaultTest, ACancelStopsTheTaskWithoutCompletingIt) {
  WorkerFixture f({.cancel_on_heartbeat = true});
  f.Start({LeaseFor(EndlessSpec(), 0)});
  ASSERT_TRUE(f.Await([](const State& s) {
    return s.stream_ended_after_cancel != absl::InfiniteFuture();
  })) << f.log().All();
  ASSERT_TRUE(f.log().Await("cancelled by the server (run cancelled by a test)", kPatience))
      << f.log().All();

  const State state = f.Stop();
  // The task stops at the end of the tap in progress (a millisecond here).
  EXPECT_LT(state.stream_ended_after_cancel - state.cancel_sent, absl::Seconds(2));
  EXPECT_TRUE(state.completed.empty());
  EXPECT_TRUE(state.failed.empty());
  EXPECT_EQ(f.worker().stats().tasks_cancelled, 1);
  EXPECT_EQ(f.worker().stats().tasks_released, 0);
}

TEST(WorkerFaultTest, AnAbortedStreamAbandonsTheTaskAndTheWorkerLeasesAgain) {
  const sim::SweepSpec spec = OnePointSpec();
  // The first stream ends after its first message (a batch, or a heartbeat).
  WorkerFixture f({.abort_first_stream_after = 1});
  f.Start({LeaseFor(spec, 0)});
  ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 1; })) << f.log().All();

  const State state = f.Stop();
  EXPECT_EQ(state.completed.at(TaskName(0)).attempt(), 2);
  EXPECT_TRUE(state.failed.empty());
  const std::vector<std::string> want = {"lease runs/1/tasks/0 1", "abort runs/1/tasks/0 1",
                                         "lease runs/1/tasks/0 2", "complete runs/1/tasks/0 2"};
  std::vector<std::string> got;
  for (const std::string& e : state.events) {
    if (!absl::StartsWith(e, "checkpoint")) got.push_back(e);
  }
  EXPECT_EQ(got, want);
  ExpectSameBits(f.fake().Samples(TaskName(0)), RunLocally(spec, 0).samples);
  EXPECT_EQ(f.log().Count("lease lost (ABORTED: lease expired): abandoning the task"), 1)
      << f.log().All();
  const Worker::Stats stats = f.worker().stats();
  EXPECT_EQ(stats.tasks_abandoned, 1);
  EXPECT_EQ(stats.tasks_completed, 1);
  EXPECT_EQ(stats.leases, 2);
}

TEST(WorkerFaultTest, ShutdownMidTaskUploadsACheckpointThenReleasesTheTask) {
  const sim::SweepSpec spec = EndlessSpec();
  WorkerFixture f;
  f.Start({LeaseFor(spec, 0)});
  ASSERT_TRUE(f.Await([](const State& s) { return s.batches >= 3 && s.heartbeats >= 2; }))
      << f.log().All();

  const State state = f.Stop();
  EXPECT_GT(state.last_heartbeat.taps_done(), 0);
  EXPECT_EQ(state.last_heartbeat.current_point(), 0);
  EXPECT_GT(state.last_heartbeat.taps_per_second(), 0);
  ASSERT_GE(state.events.size(), 3u);
  EXPECT_EQ(state.events[state.events.size() - 2], "checkpoint runs/1/tasks/0 1");
  EXPECT_EQ(state.events.back(), "fail runs/1/tasks/0 1 RELEASED");
  EXPECT_TRUE(state.checkpoints_ordered);  // every sample of the checkpointed taps came first
  EXPECT_TRUE(state.completed.empty());
  // The checkpoint resumes where the samples stop.
  const v1::Checkpoint& checkpoint = state.checkpoints.at(TaskName(0));
  EXPECT_EQ(checkpoint.attempt(), 1);
  EXPECT_GT(checkpoint.taps_done(), spec.equilibrate);
  v1::TaskCheckpointState saved;
  ASSERT_TRUE(saved.ParseFromString(checkpoint.state()));
  absl::StatusOr<sim::TaskRun> run = sim::TaskRun::Resume(spec, 0, saved.run_state());
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_EQ(run->taps_done(), checkpoint.taps_done());
  EXPECT_EQ(static_cast<int64_t>(f.fake().Samples(TaskName(0)).size()),
            checkpoint.taps_done() - spec.equilibrate);
  const Worker::Stats stats = f.worker().stats();
  EXPECT_EQ(stats.tasks_released, 1);
  EXPECT_EQ(stats.samples_sent, checkpoint.taps_done() - spec.equilibrate);
}

TEST(WorkerFaultTest, ShutdownWhileLeasingReturnsAtOnce) {
  WorkerFixture f;  // no tasks: LeaseTask waits its whole wait
  WorkerOptions options = f.Options();
  options.lease_wait = absl::Seconds(30);
  f.Start({}, options);
  ASSERT_TRUE(f.Await([](const State& s) { return s.lease_calls >= 1; }));
  const absl::Time start = absl::Now();
  f.Stop();
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));  // far less than the 30 s wait
  EXPECT_EQ(f.worker().stats().leases, 0);
}

TEST(WorkerFaultTest, RetriesWhileTheServerIsAwayAndWorksWhenItComesBack) {
  const int port = FreePort();
  LogLines log;
  Worker worker(MakeWorkerChannel(absl::StrCat("127.0.0.1:", port)), TestOptions(log));
  worker.Start();
  ASSERT_TRUE(log.Await("server unreachable", kPatience)) << log.All();
  absl::SleepFor(absl::Milliseconds(300));                     // several retries, all failing
  EXPECT_EQ(log.Count("server unreachable"), 1) << log.All();  // once per outage
  EXPECT_TRUE(absl::StrContains(log.All(), "retrying in")) << log.All();

  const sim::SweepSpec spec = TinySpec();
  FakeWorkerQueue fake;
  fake.AddTask(LeaseFor(spec, 0));
  FakeServer server(&fake, port);
  ASSERT_EQ(server.port(), port);
  ASSERT_TRUE(fake.Await([](const State& s) { return s.completed.size() == 1; }, kPatience))
      << log.All();
  EXPECT_EQ(log.Count("server reachable again"), 1) << log.All();
  ExpectSameBits(fake.Samples(TaskName(0)), RunLocally(spec, 0).samples);
}

TEST(WorkerFaultTest, ShutdownIsPromptWhileBackingOff) {
  LogLines log;
  WorkerOptions options = TestOptions(log);
  options.min_backoff = options.max_backoff = absl::Seconds(60);
  Worker worker(MakeWorkerChannel(absl::StrCat("127.0.0.1:", FreePort())), options);
  worker.Start();
  ASSERT_TRUE(log.Await("retrying in", kPatience)) << log.All();
  const absl::Time start = absl::Now();
  worker.Shutdown();
  worker.Wait();
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));  // far less than the 60 s backoff
}

// The server answers CompleteTask with an error that is not about the lease
// (its database is full): the worker reports the attempt failed, with the
// server's message, instead of leaving the lease to expire.
TEST(WorkerFaultTest, ARefusedCompleteTaskIsReportedWithTheServersError) {
  WorkerFixture f({.refuse_first_complete = grpc::StatusCode::RESOURCE_EXHAUSTED});
  f.Start({LeaseFor(TinySpec(), 0)});
  ASSERT_TRUE(f.Await([](const State& s) { return s.failed.size() == 1; })) << f.log().All();
  const State state = f.Stop();
  EXPECT_TRUE(state.completed.empty());
  EXPECT_EQ(state.failed[0].kind(), v1::FailTaskRequest::TRANSIENT);
  EXPECT_EQ(state.failed[0].attempt(), 1);
  EXPECT_EQ(state.failed[0].error(),
            "CompleteTask refused: RESOURCE_EXHAUSTED: database fake.db: the disk is full");
  EXPECT_EQ(f.worker().stats().tasks_failed, 1);
  EXPECT_EQ(f.worker().stats().tasks_abandoned, 0);
}

// ABORTED is the one refusal that means "not yours any more": abandon, send
// nothing (another attempt holds the task).
TEST(WorkerFaultTest, ACompleteTaskRefusedAsStaleIsAbandoned) {
  WorkerFixture f({.refuse_first_complete = grpc::StatusCode::ABORTED});
  f.Start({LeaseFor(TinySpec(), 0)});
  ASSERT_TRUE(f.log().Await("abandoning the task", kPatience)) << f.log().All();
  const State state = f.Stop();
  EXPECT_EQ(f.worker().stats().tasks_abandoned, 1);
  EXPECT_EQ(f.worker().stats().tasks_failed, 0);
  EXPECT_TRUE(state.completed.empty());
  EXPECT_TRUE(state.failed.empty());
}

// A sample batch refused (the stream ended with RESOURCE_EXHAUSTED): the
// same, with the tap it had reached.
TEST(WorkerFaultTest, AStreamEndedByARefusedWriteIsReportedWithTheServersError) {
  const sim::SweepSpec spec = OnePointSpec();
  WorkerFixture f(
      {.abort_first_stream_after = 1, .abort_code = grpc::StatusCode::RESOURCE_EXHAUSTED});
  f.Start({LeaseFor(spec, 0)});
  ASSERT_TRUE(f.Await([](const State& s) { return s.failed.size() == 1; })) << f.log().All();
  const State state = f.Stop();
  EXPECT_EQ(state.failed[0].kind(), v1::FailTaskRequest::TRANSIENT);
  EXPECT_TRUE(absl::StrContains(state.failed[0].error(),
                                "the server refused a write: RESOURCE_EXHAUSTED: database "
                                "fake.db: the disk is full"))
      << state.failed[0].error();
  EXPECT_TRUE(absl::StartsWith(state.failed[0].error(), "at tap ")) << state.failed[0].error();
  EXPECT_EQ(f.worker().stats().tasks_failed, 1);
  EXPECT_EQ(f.worker().stats().tasks_abandoned, 0);
}

// An elastic worker (a Slurm job with --exit-when-idle): it runs what the
// queue holds, then stops by itself once it has had nothing to do for the
// limit, and not before.
TEST(WorkerFaultTest, ExitsByItselfOnceIdleForTheLimit) {
  WorkerFixture f;
  WorkerOptions options = f.Options();
  options.exit_when_idle = absl::Milliseconds(800);
  const absl::Time start = absl::Now();
  f.Start({LeaseFor(TinySpec(), 0)}, options);
  ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 1; })) << f.log().All();
  f.worker().Wait();  // returns by itself: nobody calls Shutdown()
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(800));
  EXPECT_EQ(f.worker().stop_reason(), Worker::StopReason::kIdle);
  EXPECT_EQ(f.worker().stats().tasks_completed, 1);
  EXPECT_EQ(f.log().Count("--exit-when-idle"), 1) << f.log().All();
}

// A running task is not idleness: a task about four times longer than the limit
// (sized from the speed of this machine, or of this sanitizer build) runs to
// its end.
TEST(WorkerFaultTest, ARunningTaskIsNotIdle) {
  constexpr absl::Duration kLimit = absl::Milliseconds(300);
  const absl::Time probe = absl::Now();
  RunLocally(OnePointSpec(200), 0);  // the deposit's cost spread over many taps
  const absl::Duration per_tap = std::max(absl::Microseconds(1), (absl::Now() - probe) / 202);
  const int average = std::clamp(static_cast<int>(4 * kLimit / per_tap) + 20, 20, 1000000);
  WorkerFixture f;
  WorkerOptions options = f.Options();
  options.exit_when_idle = kLimit;
  const absl::Time start = absl::Now();
  f.Start({LeaseFor(OnePointSpec(average), 0)}, options);
  ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 1; })) << f.log().All();
  EXPECT_GE(absl::Now() - start, 2 * kLimit);  // the task did outlast the limit
  f.worker().Wait();  // then idleness stops it
  EXPECT_EQ(f.worker().stats().leases, 1) << f.log().All();
  EXPECT_EQ(f.worker().stats().tasks_completed, 1) << f.log().All();
  EXPECT_EQ(f.worker().stats().tasks_released, 0) << f.log().All();
  EXPECT_EQ(f.worker().stop_reason(), Worker::StopReason::kIdle);
}

TEST(WorkerFaultTest, GivesUpOnAServerUnreachableForTheLimit) {
  LogLines log;
  WorkerOptions options = TestOptions(log);
  options.give_up_after = absl::Milliseconds(700);
  Worker worker(MakeWorkerChannel(absl::StrCat("127.0.0.1:", FreePort())), options);
  const absl::Time start = absl::Now();
  worker.Start();
  worker.Wait();  // returns by itself
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(700));
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));
  EXPECT_EQ(worker.stop_reason(), Worker::StopReason::kGaveUp);
  EXPECT_EQ(log.Count("--give-up-after"), 1) << log.All();
}

// A server that answers resets the count: with a reachable, empty server the
// give-up limit never fires.
TEST(WorkerFaultTest, AReachableServerIsNeverGivenUpOn) {
  WorkerFixture f;
  WorkerOptions options = f.Options();
  options.give_up_after = absl::Milliseconds(300);
  f.Start({}, options);
  absl::SleepFor(absl::Seconds(1));
  EXPECT_EQ(f.worker().stop_reason(), Worker::StopReason::kRunning) << f.log().All();
  f.Stop();
  EXPECT_EQ(f.worker().stop_reason(), Worker::StopReason::kShutdown);
}

// A server at this worker's lease cap answers RESOURCE_EXHAUSTED: it is
// there, so --give-up-after never fires, and the worker keeps trying.
TEST(WorkerFaultTest, ALeaseCapIsNotAnUnreachableServer) {
  WorkerFixture f({.refuse_leases_when_empty = grpc::StatusCode::RESOURCE_EXHAUSTED});
  WorkerOptions options = f.Options();
  options.give_up_after = absl::Milliseconds(300);
  f.Start({}, options);
  absl::SleepFor(absl::Seconds(1));
  EXPECT_EQ(f.worker().stop_reason(), Worker::StopReason::kRunning) << f.log().All();
  EXPECT_GT(f.fake().Snapshot().lease_calls, 2);
  f.Stop();
}

}  // namespace
}  // namespace tapsim::worker::testing
