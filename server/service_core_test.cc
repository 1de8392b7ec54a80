// ServiceCore over an in-memory SQLite store: submit validation and dedupe,
// the long-poll lease, checks on what workers send (and the forged writes of
// issue 15: no lease secret, another identity, out-of-range samples,
// summaries that are not their samples'), cancellation reaching a heartbeat,
// retrying a failed or cancelled run, the lease sweeper, and the watch
// stream.
#include "server/service_core.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <thread>
#include <tuple>

#include <sqlite3.h>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/store/sqlite_store.h"
#include "server/store/testing/store_test_util.h"
#include "sim/sweep/task_run.h"
#include "sim/testing/small_specs.h"
#include "util/text.h"

namespace tapsim::server {
namespace {

using ::testing::HasSubstr;

wire::SubmittedSpec SmallSpec(int points = 2) {
  wire::SubmittedSpec s;
  s.spec.model = sim::ModelKind::kC;
  s.spec.container.dim = 2;
  s.spec.container.width = 5;
  s.spec.container.boundary = sim::Boundary::kWalls;
  s.spec.particles = 20;
  for (int i = 0; i < points; ++i) s.spec.intensities.push_back(0.5 + i);
  s.spec.equilibrate = 2;
  s.spec.average = 3;
  s.spec.seed = 7;
  s.label = "test";
  s.tags = {"unit"};
  return s;
}

// The identity the tests' workers authenticate as.
constexpr char kWorker[] = "lab-worker";

// A sample of SmallSpec's point, in range: model C sets epsilon (and A = 1 +
// epsilon^2) and measures no arches.
sim::Sample SampleAt(int point, int64_t tap) {
  sim::Sample s;
  s.point = point;
  s.tap = tap;
  s.epsilon = 0.5 + point;
  s.expansion = 1 + s.epsilon * s.epsilon;
  s.phi = 0.8 + 0.001 * tap;
  s.phi_half = 0.79;
  s.bed_height = 6.5;
  s.cm_height = 3.25;
  s.arches = s.mean_arch_size = s.in_arches = std::numeric_limits<double>::quiet_NaN();
  return s;
}

// The samples SmallSpec measures at a point (taps 3 to 5).
std::vector<sim::Sample> MeasuredSamples(int point) {
  std::vector<sim::Sample> out;
  for (int64_t tap = 3; tap <= 5; ++tap) out.push_back(SampleAt(point, tap));
  return out;
}

// The summary an honest worker sends for the point of those samples.
sim::PointSummary SummaryOf(int point) {
  return sim::Summarize(SmallSpec(point + 1).spec, point, MeasuredSamples(point));
}

class ServiceCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServiceOptions opt;
    opt.lease_ttl = lease_ttl_;
    opt.sweep_interval = absl::Milliseconds(50);
    opt.code_version = "test";
    core_ = std::make_unique<ServiceCore>(std::move(*store::SqliteStore::Open(":memory:")), opt);
    core_->Start();
  }

  int64_t Submit(const wire::SubmittedSpec& spec, bool force = false) {
    auto r = core_->Submit({spec, "alice@lab", "", force});
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? r->run.id : 0;
  }

  LeaseGrant Lease(const std::string& identity = kWorker) {
    auto g = core_->LeaseTask(identity, "w1", absl::Seconds(2));
    EXPECT_TRUE(g.ok() && g->has_value()) << g.status();
    return **g;
  }

  // Stores the point's samples as an honest worker streams them, and
  // returns the summary it then sends.
  sim::PointSummary StoreMeasured(const store::LeaseToken& t, int point) {
    auto stored = core_->AppendSamples(t, MeasuredSamples(point));
    EXPECT_TRUE(stored.ok()) << stored.status();
    return SummaryOf(point);
  }

  // Short, so the sweeper tests see leases expire; a fixture that holds a
  // lease through many calls sets a longer one in its constructor.
  absl::Duration lease_ttl_ = absl::Milliseconds(300);
  std::unique_ptr<ServiceCore> core_;
};

// For tests that hold one lease through many calls (on a loaded machine
// they may take longer than ServiceCoreTest's leases live).
class LongLeaseTest : public ServiceCoreTest {
 protected:
  LongLeaseTest() { lease_ttl_ = absl::Seconds(60); }
};

TEST_F(ServiceCoreTest, SubmitStoresTheSpecAsSubmitted) {
  const int64_t id = Submit(SmallSpec());
  auto run = core_->GetRun(id);
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->model, "C");
  EXPECT_EQ(run->owner, "alice@lab");
  EXPECT_EQ(run->label, "test");
  EXPECT_EQ(run->tasks_total, 2);
  EXPECT_EQ(run->taps_total, 10);
  auto spec = core_->SpecOf(*run);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->spec.intensities, SmallSpec().spec.intensities);
  EXPECT_EQ(spec->tags, SmallSpec().tags);
}

TEST_F(ServiceCoreTest, UnavailableModelIsRefusedAndNothingStored) {
  wire::SubmittedSpec s = SmallSpec();
  s.spec.model = static_cast<sim::ModelKind>(7);  // no model of this build (A-D all are)
  auto r = core_->Submit({s, "alice", "", false});
  ASSERT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("spec.model"));
  EXPECT_TRUE(core_->ListRuns("", {})->runs.empty());
}

TEST_F(ServiceCoreTest, IdenticalSpecAndRepeatedRequestIdReturnTheExistingRun) {
  const int64_t id = Submit(SmallSpec());
  auto again = core_->Submit({SmallSpec(), "alice@lab", "", false});
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->existing);
  EXPECT_EQ(again->run.id, id);
  EXPECT_NE(Submit(SmallSpec(), /*force=*/true), id);
  wire::SubmittedSpec other = SmallSpec();
  other.spec.seed = 8;
  auto first = core_->Submit({other, "alice@lab", "req-1", false});
  auto retry = core_->Submit({other, "alice@lab", "req-1", false});
  ASSERT_TRUE(first.ok() && retry.ok());
  EXPECT_FALSE(first->existing);
  EXPECT_TRUE(retry->existing);
  EXPECT_EQ(first->run.id, retry->run.id);
}

TEST_F(ServiceCoreTest, ListFiltersAndRefusesBadFilters) {
  const int64_t id = Submit(SmallSpec());
  auto page = core_->ListRuns("model=C state=QUEUED tag=unit", {});
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->runs.size(), 1u);
  EXPECT_EQ(page->runs[0].id, id);
  EXPECT_TRUE(core_->ListRuns("model=A", {})->runs.empty());
  EXPECT_EQ(core_->ListRuns("model=Q", {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(ServiceCoreTest, LongPollLeaseWakesWhenARunIsSubmitted) {
  std::optional<LeaseGrant> got;
  std::thread poller([&] {
    auto g = core_->LeaseTask(kWorker, "w1", absl::Seconds(10));
    ASSERT_TRUE(g.ok());
    got = *g;
  });
  absl::SleepFor(absl::Milliseconds(100));
  const absl::Time submitted = absl::Now();
  const int64_t id = Submit(SmallSpec(1));
  poller.join();
  ASSERT_TRUE(got.has_value());
  EXPECT_LT(absl::Now() - submitted, absl::Seconds(5));
  EXPECT_EQ(got->lease.token.run_id, id);
  EXPECT_EQ(got->points, std::vector<int>{0});
  EXPECT_EQ(got->spec.spec.seed, 7u);
}

TEST_F(ServiceCoreTest, EmptyQueueLeaseReturnsNothingAfterTheWait) {
  auto g = core_->LeaseTask(kWorker, "w1", absl::Milliseconds(50));
  ASSERT_TRUE(g.ok());
  EXPECT_FALSE(g->has_value());
}

TEST_F(ServiceCoreTest, SamplesAndSummariesAreCheckedAgainstTheTask) {
  Submit(SmallSpec());
  LeaseGrant g = Lease();
  const store::LeaseToken& t = g.lease.token;
  const int other = 1 - g.points[0];
  EXPECT_EQ(core_->AppendSamples(t, {SampleAt(other, 1)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(core_->AppendSamples(t, {SampleAt(g.points[0], 6)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  // An equilibration tap is in the point's window but measures nothing.
  EXPECT_EQ(core_->AppendSamples(t, {SampleAt(g.points[0], 2)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto ok = core_->AppendSamples(t, {SampleAt(g.points[0], 3), SampleAt(g.points[0], 4)});
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->inserted, 2);
  const sim::PointSummary s = StoreMeasured(t, g.points[0]);
  EXPECT_EQ(core_->CompleteTask(t, {s}, 4).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(core_->CompleteTask(t, {}, 5).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(core_->CompleteTask(t, {s}, 5).ok());
}

TEST_F(ServiceCoreTest, CancelReachesTheNextHeartbeatAndEndsTheTask) {
  const int64_t id = Submit(SmallSpec(1));
  LeaseGrant g = Lease();
  auto hb = core_->Heartbeat(g.lease.token, 1, 0, 2.5);
  ASSERT_TRUE(hb.ok());
  EXPECT_FALSE(hb->cancelled);
  ASSERT_TRUE(core_->CancelRun(id).ok());
  hb = core_->Heartbeat(g.lease.token, 2, 0, 2.5);
  ASSERT_TRUE(hb.ok()) << hb.status();
  EXPECT_TRUE(hb->cancelled);
  auto snap = core_->Snapshot(id);
  ASSERT_TRUE(snap.ok());
  EXPECT_EQ(snap->run.state, store::RunState::kCancelled);
  EXPECT_EQ(snap->tasks[0].task.state, store::TaskState::kCancelled);
  // The worker's lease is gone: anything more it sends is refused.
  EXPECT_EQ(core_->AppendSamples(g.lease.token, {SampleAt(0, 3)}).status().code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(core_->CancelRun(id).status().code(), absl::StatusCode::kFailedPrecondition);
}

// A task that failed for good fails its run; a retry requeues it with its
// checkpoint, wakes a worker already long-polling, and tells watchers.
TEST_F(ServiceCoreTest, RetryRequeuesAPermanentlyFailedTaskWithItsCheckpoint) {
  const int64_t id = Submit(SmallSpec(1));
  LeaseGrant first = Lease();
  ASSERT_TRUE(core_->SaveCheckpoint(first.lease.token, "ckpt", 2).ok());
  auto queued = core_->FailTask(first.lease.token, FailKind::kPermanent, "overlap at tap 3");
  ASSERT_TRUE(queued.ok()) << queued.status();
  EXPECT_FALSE(*queued);
  auto failed = core_->Snapshot(id);
  ASSERT_TRUE(failed.ok());
  EXPECT_EQ(failed->run.state, store::RunState::kFailed);
  EXPECT_EQ(failed->tasks[0].task.state, store::TaskState::kFailed);
  EXPECT_EQ(failed->tasks[0].task.error, "overlap at tap 3");

  auto watch = core_->Watch(id, failed->run.last_event_seq, false);
  ASSERT_TRUE(watch.ok());
  std::optional<absl::StatusOr<std::optional<LeaseGrant>>> polled;
  absl::Duration waited;
  std::thread worker([&] {
    const absl::Time start = absl::Now();
    polled = core_->LeaseTask(kWorker, "w2", absl::Seconds(10));
    waited = absl::Now() - start;
  });
  absl::SleepFor(absl::Milliseconds(200));  // the worker is long-polling

  auto retried = core_->RetryRun(id);
  ASSERT_TRUE(retried.ok()) << retried.status();
  EXPECT_EQ(retried->state, store::RunState::kRunning);  // it had started
  EXPECT_FALSE(retried->finished.has_value());
  worker.join();
  EXPECT_LT(waited, absl::Seconds(5)) << "the long-poll was not woken";
  ASSERT_TRUE(polled.has_value() && polled->ok() && polled->value().has_value());
  const LeaseGrant& again = *polled->value();
  EXPECT_EQ(again.lease.token.task_index, 0);
  EXPECT_GT(again.lease.token.attempt, first.lease.token.attempt);
  EXPECT_EQ(again.lease.checkpoint, "ckpt");
  EXPECT_EQ(again.lease.checkpoint_taps_done, 2);

  auto updates = (*watch)->Next(absl::Now() + absl::Seconds(1));
  ASSERT_TRUE(updates.ok()) << updates.status();
  ASSERT_FALSE(updates->empty());
  EXPECT_EQ(updates->back().kind, WatchUpdate::Kind::kRun);
  EXPECT_EQ(updates->back().run.state, store::RunState::kRunning);
  EXPECT_FALSE((*watch)->done());

  ASSERT_TRUE(
      core_->CompleteTask(again.lease.token, {StoreMeasured(again.lease.token, 0)}, 5).ok());
  EXPECT_EQ(core_->GetRun(id)->state, store::RunState::kSucceeded);
}

TEST_F(ServiceCoreTest, RetryOfACancelledRunThatNeverStartedQueuesItAgain) {
  const int64_t id = Submit(SmallSpec(2));
  ASSERT_TRUE(core_->CancelRun(id).ok());
  auto retried = core_->RetryRun(id);
  ASSERT_TRUE(retried.ok()) << retried.status();
  EXPECT_EQ(retried->state, store::RunState::kQueued);
  LeaseGrant g = Lease();
  EXPECT_EQ(g.lease.token.run_id, id);
  EXPECT_EQ(g.lease.token.attempt, 1);
  EXPECT_TRUE(g.lease.checkpoint.empty());
}

TEST_F(ServiceCoreTest, RetryRefusesActiveAndSucceededRunsAndUnknownOnes) {
  const int64_t id = Submit(SmallSpec(1));
  auto refused = core_->RetryRun(id);  // queued
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.status().message()),
              HasSubstr("only a FAILED or CANCELLED run can be retried"));
  LeaseGrant g = Lease();
  EXPECT_EQ(core_->RetryRun(id).status().code(), absl::StatusCode::kFailedPrecondition);  // running
  ASSERT_TRUE(core_->CompleteTask(g.lease.token, {StoreMeasured(g.lease.token, 0)}, 5).ok());
  refused = core_->RetryRun(id);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.status().message()), HasSubstr("SUCCEEDED"));
  EXPECT_EQ(core_->RetryRun(id + 1).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ServiceCoreTest, SweeperRequeuesAnExpiredLeaseWithTheNextAttempt) {
  Submit(SmallSpec(1));
  LeaseGrant first = Lease();
  // No heartbeat: the 300 ms lease expires and the sweeper requeues it.
  auto second = core_->LeaseTask(kWorker, "w2", absl::Seconds(5));
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_EQ((*second)->lease.token.attempt, first.lease.token.attempt + 1);
  EXPECT_EQ(core_->Heartbeat(first.lease.token, 1, 0, 1).status().code(),
            absl::StatusCode::kAborted);
}

TEST_F(ServiceCoreTest, DrainingStopsLeasing) {
  Submit(SmallSpec(1));
  core_->Drain();
  EXPECT_EQ(core_->LeaseTask(kWorker, "w1", absl::Seconds(1)).status().code(),
            absl::StatusCode::kUnavailable);
  EXPECT_EQ(core_->CheckHealth().code(), absl::StatusCode::kUnavailable);
}

TEST_F(ServiceCoreTest, WatchStreamsSnapshotProgressSamplesSummaryAndTheFinalRun) {
  const int64_t id = Submit(SmallSpec(1));
  auto watch = core_->Watch(id, 0, /*include_samples=*/true);
  ASSERT_TRUE(watch.ok());
  auto first = (*watch)->Next(absl::Now() + absl::Seconds(1));
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->size(), 1u);
  EXPECT_EQ((*first)[0].kind, WatchUpdate::Kind::kSnapshot);
  EXPECT_EQ((*first)[0].snapshot.run.state, store::RunState::kQueued);

  LeaseGrant g = Lease();
  // The point's measured taps, as a worker sends them (3 to 5).
  ASSERT_TRUE(core_->AppendSamples(g.lease.token, MeasuredSamples(0)).ok());
  ASSERT_TRUE(core_->CompleteTask(g.lease.token, {SummaryOf(0)}, 5).ok());

  std::vector<WatchUpdate> all;
  int64_t last_seq = (*first)[0].seq;
  while (!(*watch)->done()) {
    auto next = (*watch)->Next(absl::Now() + absl::Seconds(1));
    ASSERT_TRUE(next.ok()) << next.status();
    for (auto& u : *next) {
      EXPECT_GE(u.seq, last_seq);
      last_seq = u.seq;
      all.push_back(u);
    }
  }
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.back().kind, WatchUpdate::Kind::kRun);
  EXPECT_EQ(all.back().run.state, store::RunState::kSucceeded);
  int sample_count = 0, summaries = 0, progress = 0;
  for (const auto& u : all) {
    if (u.kind == WatchUpdate::Kind::kSamples) sample_count += u.samples.size();
    if (u.kind == WatchUpdate::Kind::kSummary) ++summaries;
    if (u.kind == WatchUpdate::Kind::kProgress) ++progress;
  }
  EXPECT_EQ(sample_count, 3);
  EXPECT_EQ(summaries, 1);
  EXPECT_GE(progress, 1);

  // A watch resumed after the last event ends at once with the final run.
  auto resumed = core_->Watch(id, last_seq, false);
  ASSERT_TRUE(resumed.ok());
  auto tail = (*resumed)->Next(absl::Now() + absl::Milliseconds(100));
  ASSERT_TRUE(tail.ok());
  ASSERT_EQ(tail->size(), 1u);
  EXPECT_EQ((*tail)[0].kind, WatchUpdate::Kind::kRun);
  EXPECT_TRUE((*resumed)->done());
}

// A finished point's packing is stored with its summary and read back by
// point; watchers hear of the point once although the worker sends its
// summary twice (PointFinished, then CompleteTask).
TEST_F(ServiceCoreTest, FinishedPointStoresItsPackingOnceAndGetPackingReadsIt) {
  const int64_t id = Submit(SmallSpec(2));
  LeaseGrant g = Lease();
  const int point = g.points.front();
  EXPECT_EQ(core_->GetPacking(id, point).status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(core_->GetPacking(id, point).status().message()),
              HasSubstr("yet (the run is RUNNING"));
  for (int bad : {-1, 2}) {
    auto st = core_->GetPacking(id, bad).status();
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(std::string(st.message()), HasSubstr("point: must be in [0, 1]"));
  }
  EXPECT_EQ(core_->GetPacking(id + 1, 0).status().code(), absl::StatusCode::kNotFound);

  auto watch = core_->Watch(id, 0, false);
  ASSERT_TRUE(watch.ok());
  ASSERT_TRUE((*watch)->Next(absl::Now() + absl::Seconds(1)).ok());  // the snapshot
  auto summaries_seen = [&] {
    int n = 0;
    auto next = (*watch)->Next(absl::Now() + absl::Milliseconds(200));
    EXPECT_TRUE(next.ok());
    if (next.ok()) {
      for (const WatchUpdate& u : *next) n += u.kind == WatchUpdate::Kind::kSummary;
    }
    return n;
  };

  sim::PointSummary s = SummaryOf(1 - point);  // not this task's
  s.final_packing = "1\nc\nP 0.5 0 0.5 0.5\n";
  EXPECT_EQ(core_->FinishPoint(g.lease.token, s).code(), absl::StatusCode::kInvalidArgument);
  const std::string packing_xyz = s.final_packing;
  s = StoreMeasured(g.lease.token, point);
  s.final_packing = packing_xyz;
  ASSERT_TRUE(core_->FinishPoint(g.lease.token, s).ok());
  EXPECT_EQ(summaries_seen(), 1);
  ASSERT_TRUE(core_->FinishPoint(g.lease.token, s).ok());  // resent
  auto packing = core_->GetPacking(id, point);
  ASSERT_TRUE(packing.ok()) << packing.status();
  EXPECT_EQ(packing->data, s.final_packing);
  EXPECT_EQ(packing->format, store::kPackingFormatXyz);
  sim::PointSummary plain = s;
  plain.final_packing.clear();
  ASSERT_TRUE(core_->CompleteTask(g.lease.token, {plain}, 5).ok());
  EXPECT_EQ(summaries_seen(), 0);
  EXPECT_EQ(core_->GetPacking(id, point)->data, s.final_packing);
  ASSERT_EQ(core_->GetSummaries(id)->size(), 1u);
  EXPECT_EQ(core_->GetSummaries(id)->front().final_packing, "");
}

// --- Forged writes (issue 15) ------------------------------------------------

// A token for the same lease with another secret, as a client that read the
// task and attempt off the watch would make one.
store::LeaseToken Guessed(store::LeaseToken t) {
  t.secret = "00000000000000000000000000000000";
  return t;
}

// What a run holds, to check that a refused write stored nothing.
struct Stored {
  size_t samples = 0, summaries = 0;
  int64_t last_event_seq = 0;
  int64_t taps_done = 0;
  bool operator==(const Stored&) const = default;
};

class ForgedWriteTest : public LongLeaseTest {
 protected:
  void SetUp() override {
    LongLeaseTest::SetUp();
    run_ = Submit(SmallSpec(2));
    grant_ = Lease();
    token_ = grant_.lease.token;
    point_ = grant_.points.front();
  }

  Stored Held() {
    Stored s;
    auto samples = core_->GetSamples(run_, std::nullopt, {});
    EXPECT_TRUE(samples.ok()) << samples.status();
    if (samples.ok()) s.samples = samples->samples.size();
    s.summaries = core_->GetSummaries(run_)->size();
    auto run = core_->GetRun(run_);
    s.last_event_seq = run->last_event_seq;
    s.taps_done = run->taps_done;
    return s;
  }

  int64_t run_ = 0;
  LeaseGrant grant_;
  store::LeaseToken token_;
  int point_ = 0;
};

TEST_F(ForgedWriteTest, EachLeaseHasItsOwnSecretOf128Bits) {
  EXPECT_EQ(token_.secret.size(), 32u);
  EXPECT_TRUE(std::all_of(token_.secret.begin(), token_.secret.end(),
                          [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); }));
  EXPECT_EQ(token_.identity, kWorker);
  LeaseGrant other = Lease();
  EXPECT_NE(other.lease.token.secret, token_.secret);
  EXPECT_EQ(other.lease.token.attempt, token_.attempt);  // attempt 1 of another task
}

// Everything a client with only the watch's view (task, attempt) tried.
TEST_F(ForgedWriteTest, WritesWithoutTheLeaseSecretAreRefusedAndStoreNothing) {
  const store::LeaseToken forged = Guessed(token_);
  const Stored before = Held();
  EXPECT_EQ(core_->AppendSamples(forged, MeasuredSamples(point_)).status().code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(core_->SaveCheckpoint(forged, "forged", 2).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(core_->Heartbeat(forged, 4, point_, 1).status().code(), absl::StatusCode::kAborted);
  EXPECT_EQ(core_->FailTask(forged, FailKind::kPermanent, std::string(512 << 10, 'x'))
                .status()
                .code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(core_->FailTask(forged, FailKind::kReleased, "").status().code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(before, Held());

  // The real holder's samples and summary are stored; the forger still
  // cannot finish or complete the point with them.
  const sim::PointSummary honest = StoreMeasured(token_, point_);
  const Stored with_samples = Held();
  EXPECT_EQ(with_samples.samples, 3u);
  EXPECT_EQ(core_->FinishPoint(forged, honest).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(core_->CompleteTask(forged, {honest}, 5).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(with_samples, Held());
  EXPECT_EQ(core_->GetRun(run_)->state, store::RunState::kRunning);

  // No checkpoint was left for the next attempt to resume from.
  ASSERT_TRUE(core_->FailTask(token_, FailKind::kReleased, "").ok());
  LeaseGrant next = Lease();
  ASSERT_EQ(next.lease.token.task_index, token_.task_index);
  EXPECT_TRUE(next.lease.checkpoint.empty());
}

TEST_F(ForgedWriteTest, WritesFromAnotherIdentityAreRefused) {
  store::LeaseToken other = token_;
  other.identity = "mallory";
  const Stored before = Held();
  EXPECT_EQ(core_->AppendSamples(other, MeasuredSamples(point_)).status().code(),
            absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(core_->Heartbeat(other, 3, point_, 1).status().code(),
            absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(core_->SaveCheckpoint(other, "forged", 2).code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(core_->FailTask(other, FailKind::kPermanent, "no").status().code(),
            absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(before, Held());
}

TEST_F(ForgedWriteTest, OutOfRangeSamplesAreRefusedWholeBatchNamingTheField) {
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* field;
    std::function<void(sim::Sample&)> forge;
  };
  const std::vector<Case> cases = {
      {"phi", [](sim::Sample& s) { s.phi = 5; }},
      {"phi", [&](sim::Sample& s) { s.phi = inf; }},
      {"phi", [](sim::Sample& s) { s.phi = std::nan(""); }},
      {"phi_half", [](sim::Sample& s) { s.phi_half = -0.1; }},
      {"bed_height", [](sim::Sample& s) { s.bed_height = 1e308; }},
      {"cm_height", [](sim::Sample& s) { s.cm_height = -1; }},
      {"arches", [](sim::Sample& s) { s.arches = -7; }},
      {"mean_arch_size", [&](sim::Sample& s) { s.mean_arch_size = inf; }},
      {"in_arches", [](sim::Sample& s) { s.in_arches = 1.5; }},
      {"epsilon", [](sim::Sample& s) { s.epsilon = std::nan(""); }},  // model C sets it
      {"epsilon", [](sim::Sample& s) { s.epsilon += 0.25; }},  // not the point's
      {"expansion", [](sim::Sample& s) { s.expansion = 0.5; }},
      {"deposition_sweeps", [](sim::Sample& s) { s.deposition_sweeps = -1; }},
      {"tap", [](sim::Sample& s) { s.tap = 0; }},
      {"tap", [](sim::Sample& s) { s.tap = 6; }},
      {"tap", [](sim::Sample& s) { s.tap = 2; }},  // an equilibration tap
      {"arches", [](sim::Sample& s) { s.arches = 11; }},  // 20 particles: 10 arches at most
      {"arches", [](sim::Sample& s) { s.arches = 2.5; }},
      {"point", [&](sim::Sample& s) { s.point = 1 - s.point; }},
      {"point", [](sim::Sample& s) { s.point = 7; }},
  };
  const Stored before = Held();
  for (const Case& c : cases) {
    std::vector<sim::Sample> batch = MeasuredSamples(point_);
    c.forge(batch[1]);  // one bad sample among good ones
    auto r = core_->AppendSamples(token_, batch);
    ASSERT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_THAT(std::string(r.status().message()),
                HasSubstr(absl::StrCat("samples[point ", batch[1].point, ", tap ", batch[1].tap,
                                       "].", c.field, ":")));
  }
  std::vector<sim::Sample> batch = MeasuredSamples(point_);
  batch[0].phi = 5;
  EXPECT_EQ(core_->AppendSamples(token_, batch).status().message(),
            absl::StrCat("samples[point ", point_, ", tap 3].phi: must be finite and in [0, 1], "
                         "got 5"));
  batch[0].phi = 0.5;
  batch[2].arches = -7;
  EXPECT_EQ(core_->AppendSamples(token_, batch).status().message(),
            absl::StrCat("samples[point ", point_, ", tap 5].arches: must be NaN or finite and "
                         "in [0, 10], got -7"));
  EXPECT_EQ(before, Held());
  // The same batch, untouched, is taken.
  auto r = core_->AppendSamples(token_, MeasuredSamples(point_));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->inserted, 3);
}

TEST_F(ForgedWriteTest, EachArchObservableMayBeNaNWhereNoArchWasFound) {
  std::vector<sim::Sample> batch = MeasuredSamples(point_);
  batch[0].arches = 0;  // a model with arches that found none
  batch[0].mean_arch_size = std::nan("");
  batch[0].in_arches = 0;
  EXPECT_TRUE(core_->AppendSamples(token_, batch).ok());
}

TEST_F(ForgedWriteTest, SummariesThatDoNotMatchTheStoredSamplesAreRefused) {
  const sim::PointSummary honest = StoreMeasured(token_, point_);
  const Stored before = Held();
  struct Case {
    const char* what;
    std::function<void(sim::PointSummary&)> forge;
  };
  const std::vector<Case> cases = {
      {"phi", [](sim::PointSummary& s) { s.phi.mean = 0.9; }},
      // Three samples carry no error (NaN): a worker's error bar is forged.
      {"phi", [](sim::PointSummary& s) { s.phi.err = 0.01; }},
      {"phi.n", [](sim::PointSummary& s) { s.phi.n = 99; }},
      {"phi_half", [](sim::PointSummary& s) { s.phi_half.mean = 0.1; }},
      {"epsilon", [](sim::PointSummary& s) { s.epsilon.mean = 3; }},
      {"arches", [](sim::PointSummary& s) { s.arches = {12, 0.5, 3}; }},
      {"samples", [](sim::PointSummary& s) { s.samples = 1000; }},
      {"samples", [](sim::PointSummary& s) { s.capped_taps = 3; }},
      {"expansion", [](sim::PointSummary& s) { s.expansion = 7; }},
      // Model C measures no arches: no n(s) at all.
      {"arch_sizes", [](sim::PointSummary& s) { s.arch_sizes = {{2, 1}}; }},
  };
  for (const Case& c : cases) {
    sim::PointSummary forged = honest;
    c.forge(forged);
    for (const absl::Status& st : {core_->FinishPoint(token_, forged),
                                   core_->CompleteTask(token_, {forged}, 5)}) {
      EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << c.what << ": " << st;
      EXPECT_THAT(std::string(st.message()),
                  HasSubstr(absl::StrCat("summary[point ", point_, "].", c.what)));
    }
  }
  EXPECT_EQ(before, Held());
  // Within the tolerance, the server stores its own numbers.
  sim::PointSummary close = honest;
  close.phi.mean *= 1 + 1e-12;
  ASSERT_TRUE(core_->CompleteTask(token_, {close}, 5).ok());
  const sim::PointSummary stored = core_->GetSummaries(run_)->front();
  EXPECT_EQ(stored.phi.mean, honest.phi.mean);
  EXPECT_TRUE(std::isnan(honest.phi.err));  // 3 taps: fewer than an error bar needs
  EXPECT_TRUE(std::isnan(stored.phi.err));
  EXPECT_EQ(stored.samples, 3);
}

TEST_F(ForgedWriteTest, ASummaryBeforeAllItsSamplesIsRefused) {
  ASSERT_TRUE(core_->AppendSamples(token_, {SampleAt(point_, 3), SampleAt(point_, 4)}).ok());
  sim::PointSummary early =
      sim::Summarize(SmallSpec(2).spec, point_, {SampleAt(point_, 3), SampleAt(point_, 4)});
  const absl::Status st = core_->FinishPoint(token_, early);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << st;
  EXPECT_THAT(std::string(st.message()), HasSubstr("measures 3 samples and 2 are stored"));
  EXPECT_TRUE(core_->GetSummaries(run_)->empty());
}

// Model B measures arches: n(s) is checked against the bed's particles.
TEST_F(LongLeaseTest, ArchSizeHistogramsAreCheckedOnWrite) {
  wire::SubmittedSpec spec = SmallSpec(1);
  spec.spec.model = sim::ModelKind::kB;
  Submit(spec);
  LeaseGrant g = Lease();
  std::vector<sim::Sample> samples = MeasuredSamples(0);
  for (sim::Sample& s : samples) {
    s.arches = 2;
    s.mean_arch_size = 3;
    s.in_arches = 0.3;
  }
  ASSERT_TRUE(core_->AppendSamples(g.lease.token, samples).ok());
  const sim::PointSummary honest = sim::Summarize(spec.spec, 0, samples);
  // 3 samples of 20 particles that found 2 arches each: 6 arches in all, of 2 to 20
  // particles, at most 60 particles in them.
  for (const std::map<int, int64_t>& bad : std::vector<std::map<int, int64_t>>{
           {{0, 5}}, {{1, 2}}, {{21, 1}}, {{2, -1}}, {{2, 31}}, {{10, 7}}, {{2, int64_t{1} << 62}},
           // The samples found 6 arches in all.
           {{2, 5}}, {{2, 4}, {3, 1}}, {{2, 7}}}) {
    sim::PointSummary forged = honest;
    forged.arch_sizes = bad;
    const absl::Status st = core_->FinishPoint(g.lease.token, forged);
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << bad.begin()->first;
    EXPECT_THAT(std::string(st.message()), HasSubstr("summary[point 0].arch_sizes"));
  }
  EXPECT_TRUE(core_->GetSummaries(g.lease.token.run_id)->empty());
  sim::PointSummary fine = honest;
  fine.arch_sizes = {{2, 4}, {3, 2}};
  ASSERT_TRUE(core_->FinishPoint(g.lease.token, fine).ok());
  // Every reader of the run still works.
  auto summaries = core_->GetSummaries(g.lease.token.run_id);
  ASSERT_TRUE(summaries.ok()) << summaries.status();
  EXPECT_EQ(summaries->front().arch_sizes, fine.arch_sizes);
}

TEST_F(ServiceCoreTest, AnIdentityHoldsAtMostItsLimitOfLeases) {
  ServiceOptions opt;
  opt.max_leases_per_identity = 2;
  opt.code_version = "test";
  ServiceCore core(std::move(*store::SqliteStore::Open(":memory:")), opt);
  ASSERT_TRUE(core.Submit({SmallSpec(4), "alice@lab", "", false}).ok());
  auto lease = [&](const char* identity) {
    return core.LeaseTask(identity, "w", absl::Milliseconds(50));
  };
  auto first = lease(kWorker);
  ASSERT_TRUE(first.ok() && first->has_value());
  ASSERT_TRUE(lease(kWorker).ok());
  auto third = lease(kWorker);
  EXPECT_EQ(third.status().code(), absl::StatusCode::kResourceExhausted) << third.status();
  EXPECT_THAT(std::string(third.status().message()), HasSubstr("holds 2 leased tasks"));
  auto other = lease("other-worker");  // someone else's limit is their own
  ASSERT_TRUE(other.ok() && other->has_value()) << other.status();
  ASSERT_TRUE(core.FailTask((*first)->lease.token, FailKind::kReleased, "").ok());
  auto again = lease(kWorker);
  ASSERT_TRUE(again.ok() && again->has_value()) << again.status();
}

TEST_F(ServiceCoreTest, TheWorkerIdIsOneLineOfAtMost256Bytes) {
  Submit(SmallSpec(1));
  for (const std::string& bad : {std::string(), std::string(257, 'w'), std::string("w\x1b]52;c"),
                                 std::string("w\xff")}) {
    auto r = core_->LeaseTask(kWorker, bad, absl::Milliseconds(10));
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << bad.size();
    EXPECT_THAT(std::string(r.status().message()), HasSubstr("worker"));
  }
  EXPECT_EQ(core_->LeaseTask("", "w1", absl::Milliseconds(10)).status().code(),
            absl::StatusCode::kUnauthenticated);
  auto ok = core_->LeaseTask(kWorker, std::string(256, 'w'), absl::Milliseconds(10));
  ASSERT_TRUE(ok.ok() && ok->has_value()) << ok.status();
}

TEST_F(ServiceCoreTest, AFailuresTextIsCutTo4096BytesOfValidText) {
  const int64_t id = Submit(SmallSpec(1));
  LeaseGrant g = Lease();
  EXPECT_EQ(core_->FailTask(g.lease.token, FailKind::kTransient, "bad \xff byte").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(core_->FailTask(g.lease.token, FailKind::kTransient, "a\x1b[2J").status().code(),
            absl::StatusCode::kInvalidArgument);
  // A long text is cut (not refused), between UTF-8 characters.
  std::string error = "line one\n\tand \xc3\xa9";
  while (error.size() < (512 << 10)) error += "\xc3\xa9";
  auto failed = core_->FailTask(g.lease.token, FailKind::kPermanent, error);
  ASSERT_TRUE(failed.ok()) << failed.status();
  auto snap = core_->Snapshot(id);
  ASSERT_TRUE(snap.ok());
  const std::string& stored = snap->tasks[0].task.error;
  EXPECT_LE(stored.size(), ServiceCore::kMaxErrorBytes);
  EXPECT_GE(stored.size(), ServiceCore::kMaxErrorBytes - 1);
  EXPECT_EQ(stored, error.substr(0, stored.size()));
  EXPECT_TRUE(IsValidUtf8(stored));
  EXPECT_LE(snap->run.error.size(), ServiceCore::kMaxErrorBytes + 100);
}

TEST_F(ServiceCoreTest, EmptyBatchesAndUnchangedHeartbeatsLogNoEvent) {
  const int64_t id = Submit(SmallSpec(1));
  LeaseGrant g = Lease();
  ASSERT_TRUE(core_->Heartbeat(g.lease.token, 1, 0, 1).ok());
  const int64_t seq = core_->GetRun(id)->last_event_seq;
  for (int i = 0; i < 5; ++i) {
    auto empty = core_->AppendSamples(g.lease.token, {});
    ASSERT_TRUE(empty.ok()) << empty.status();
    EXPECT_EQ(empty->inserted, 0);
    ASSERT_TRUE(core_->Heartbeat(g.lease.token, 1, 0, 1).ok());
  }
  EXPECT_EQ(core_->GetRun(id)->last_event_seq, seq);
  // A resent batch stores nothing new either.
  ASSERT_TRUE(core_->AppendSamples(g.lease.token, MeasuredSamples(0)).ok());
  const int64_t after_batch = core_->GetRun(id)->last_event_seq;
  EXPECT_GT(after_batch, seq);
  auto resent = core_->AppendSamples(g.lease.token, MeasuredSamples(0));
  ASSERT_TRUE(resent.ok());
  EXPECT_EQ(resent->duplicates, 3);
  EXPECT_EQ(core_->GetRun(id)->last_event_seq, after_batch);
  // An empty batch under a stale lease is still refused.
  EXPECT_EQ(core_->AppendSamples(Guessed(g.lease.token), {}).status().code(),
            absl::StatusCode::kAborted);
}

// The other side of the checks: what sim's own runner makes (and so an
// honest worker sends) passes them for every model, and what is stored is
// the worker's summary bit for bit, n(s) included.
TEST_F(LongLeaseTest, AnHonestWorkersResultsPassForEveryModel) {
  using sim::Boundary;
  using sim::ModelKind;
  const sim::SmallTaps taps{.equilibrate = 1, .average = 4, .every = 2};
  std::vector<sim::SweepSpec> specs = {
      sim::SmallSweep(ModelKind::kA, {3, 4, 4, Boundary::kPeriodic}, 80, {1}, taps, 11),
      sim::SmallSweep(ModelKind::kB, {2, 6, 0, Boundary::kWalls}, 60, {0.5}, taps, 11),
      sim::SmallSweep(ModelKind::kC, {2, 6, 0, Boundary::kWalls}, 30, {2}, taps, 11),
      sim::SmallSweep(ModelKind::kD, {2, 6.0, 0, Boundary::kSoftWalls}, 48, {5.0}, {}, 7),
  };
  specs[3].intensity_kind = sim::IntensityKind::kGamma;
  int with_arch_sizes = 0;
  for (const sim::SweepSpec& spec : specs) {
    SCOPED_TRACE(sim::ModelName(spec.model));
    std::vector<sim::Sample> samples;
    std::vector<sim::PointSummary> summaries;
    ASSERT_TRUE(sim::RunTask(spec, 0,
                             {[&](const sim::Sample& s) { samples.push_back(s); },
                              [&](const sim::PointSummary& p) { summaries.push_back(p); }})
                    .ok());
    ASSERT_EQ(summaries.size(), 1u);
    wire::SubmittedSpec submitted;
    submitted.spec = spec;
    const int64_t id = Submit(submitted);
    const LeaseGrant g = Lease();
    ASSERT_EQ(g.lease.token.run_id, id);
    auto stored = core_->AppendSamples(g.lease.token, samples);
    ASSERT_TRUE(stored.ok()) << stored.status();
    EXPECT_EQ(stored->inserted, static_cast<int64_t>(samples.size()));
    const absl::Status finished = core_->FinishPoint(g.lease.token, summaries[0]);
    ASSERT_TRUE(finished.ok()) << finished;
    const absl::Status completed =
        core_->CompleteTask(g.lease.token, summaries, sim::TapsPerTask(spec, 0));
    ASSERT_TRUE(completed.ok()) << completed;
    auto kept = core_->GetSummaries(id);
    ASSERT_TRUE(kept.ok() && kept->size() == 1u) << kept.status();
    const sim::PointSummary& want = summaries[0];
    const sim::PointSummary& got = kept->front();
    for (const auto& [name, a, b] : std::vector<std::tuple<std::string, sim::Estimate, sim::Estimate>>{
             {"epsilon", got.epsilon, want.epsilon},
             {"phi", got.phi, want.phi},
             {"phi_half", got.phi_half, want.phi_half},
             {"arches", got.arches, want.arches},
             {"mean_arch_size", got.mean_arch_size, want.mean_arch_size},
             {"in_arches", got.in_arches, want.in_arches}}) {
      SCOPED_TRACE(name);
      EXPECT_EQ(a.n, b.n);
      EXPECT_TRUE(a.mean == b.mean || (std::isnan(a.mean) && std::isnan(b.mean)));
      EXPECT_TRUE(a.err == b.err || (std::isnan(a.err) && std::isnan(b.err)));
    }
    EXPECT_EQ(got.samples, want.samples);
    EXPECT_EQ(got.arch_sizes, want.arch_sizes);
    EXPECT_EQ(core_->GetRun(id)->state, store::RunState::kSucceeded);
    with_arch_sizes += !want.arch_sizes.empty();
  }
  EXPECT_GE(with_arch_sizes, 1) << "no model found an arch: n(s) went unchecked";
}

TEST(RunNameTest, ParsesBothForms) {
  EXPECT_EQ(*ParseRunName("runs/12"), 12);
  EXPECT_EQ(*ParseRunName("12"), 12);
  EXPECT_FALSE(ParseRunName("runs/x").ok());
  EXPECT_FALSE(ParseRunName("0").ok());
  auto t = ParseTaskName("runs/3/tasks/1");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->first, 3);
  EXPECT_EQ(t->second, 1);
  EXPECT_FALSE(ParseTaskName("runs/3").ok());
  EXPECT_EQ(TaskName(3, 1), "runs/3/tasks/1");
}

// Another process holds the database's write lock: the health check says so,
// naming the file, no task is leased (its attempt could store nothing), and
// both recover once the lock is let go.
TEST(ServiceCoreDatabaseTest, NoLeasesWhileTheDatabaseCannotBeWritten) {
  store::testing::TempDbPath db;
  store::SqliteStore::Options store_options;
  store_options.busy_timeout = absl::Milliseconds(100);
  ServiceOptions opt;
  opt.code_version = "test";
  ServiceCore core(std::move(*store::SqliteStore::Open(db.path(), store_options)), opt);
  ASSERT_TRUE(core.Submit({SmallSpec(1), "alice@lab", "", false}).ok());
  ASSERT_TRUE(core.CheckHealth().ok());

  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(db.path().c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  const absl::Status health = core.CheckHealth();
  EXPECT_EQ(health.code(), absl::StatusCode::kUnavailable) << health;
  EXPECT_THAT(std::string(health.message()), HasSubstr("database " + db.path()));
  auto refused = core.LeaseTask(kWorker, "w1", absl::Milliseconds(100));
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kUnavailable) << refused.status();
  EXPECT_THAT(std::string(refused.status().message()),
              HasSubstr("no task is leased until it can be written again"));
  ASSERT_EQ(sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);

  EXPECT_TRUE(core.CheckHealth().ok());
  auto lease = core.LeaseTask(kWorker, "w1", absl::Seconds(1));
  ASSERT_TRUE(lease.ok()) << lease.status();
  EXPECT_TRUE(lease->has_value());
}

}  // namespace
}  // namespace tapsim::server
