// The lease queue of SqliteStore: order, fencing, expiry and checkpoints,
// exactly-once samples, failures and retries, and the run's state machine.
#include <string>
#include <vector>

#include "server/store/sqlite_store.h"
#include "server/store/testing/store_test_util.h"

namespace tapsim::store {
namespace {

using ::tapsim::store::testing::FakeClock;
using ::tapsim::store::testing::LeaseFor;
using ::tapsim::store::testing::MakeRun;
using ::tapsim::store::testing::MakeSamples;
using ::tapsim::store::testing::StatusIs;
using ::tapsim::store::testing::StatusIsWithMessage;
using ::tapsim::store::testing::ValueOrDie;

constexpr absl::Duration kTtl = absl::Seconds(30);

class LeaseQueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SqliteStore::Options opt;
    opt.max_attempts = 3;
    opt.max_lease_losses = 4;
    store_ = ValueOrDie(SqliteStore::Open(":memory:", opt));
  }
  int64_t Create(const std::string& hash, int tasks, int64_t taps = 100) {
    int64_t id = ValueOrDie(store_->CreateRun(MakeRun(hash, tasks, taps), {}, clock_.Now())).run_id;
    clock_.Advance(absl::Seconds(1));
    return id;
  }
  Lease MustLease(const std::string& worker) {
    std::optional<Lease> l = ValueOrDie(store_->LeaseTask(LeaseFor(worker), kTtl, clock_.Now()));
    EXPECT_TRUE(l.has_value());
    return l.value_or(Lease{});
  }
  TaskRecord Task(int64_t run, int index) { return ValueOrDie(store_->ListTasks(run))[index]; }
  RunState StateOf(int64_t run) { return ValueOrDie(store_->GetRun(run)).state; }

  FakeClock clock_;
  std::unique_ptr<SqliteStore> store_;
};

TEST_F(LeaseQueueTest, LeasesOldestQueuedTaskFirstAndStartsTheRun) {
  const int64_t r1 = Create("a", 2);
  const int64_t r2 = Create("b", 1);
  const absl::Time t = clock_.Now();
  Lease l1 = MustLease("w1");
  EXPECT_EQ(l1.token.run_id, r1);
  EXPECT_EQ(l1.token.task_index, 0);
  EXPECT_EQ(l1.token.attempt, 1);
  EXPECT_EQ(l1.worker, "w1");
  EXPECT_EQ(l1.expires, t + kTtl);
  EXPECT_EQ(l1.spec, MakeRun("a").spec);
  EXPECT_TRUE(l1.checkpoint.empty());
  EXPECT_EQ(l1.taps_total, 100);

  RunRecord run = ValueOrDie(store_->GetRun(r1));
  EXPECT_EQ(run.state, RunState::kRunning);
  EXPECT_EQ(run.started, t);
  TaskRecord task = Task(r1, 0);
  EXPECT_EQ(task.state, TaskState::kLeased);
  EXPECT_EQ(task.lease_owner, "w1");
  EXPECT_EQ(task.lease_expires, t + kTtl);

  Lease l2 = MustLease("w2");
  EXPECT_EQ(l2.token.run_id, r1);
  EXPECT_EQ(l2.token.task_index, 1);
  Lease l3 = MustLease("w1");
  EXPECT_EQ(l3.token.run_id, r2);
  EXPECT_FALSE(ValueOrDie(store_->LeaseTask(LeaseFor("w3"), kTtl, clock_.Now())).has_value());
  EXPECT_THAT(store_->LeaseTask(LeaseFor(""), kTtl, clock_.Now()).status(),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

TEST_F(LeaseQueueTest, HeartbeatExtendsTheLeaseAndRecordsProgress) {
  const int64_t r = Create("a", 1);
  Lease l = MustLease("w1");
  clock_.Advance(absl::Seconds(20));
  HeartbeatResult hb = ValueOrDie(store_->Heartbeat(l.token, clock_.Now(), 40));
  EXPECT_EQ(hb.expires, clock_.Now() + kTtl);
  EXPECT_FALSE(hb.cancel_requested);
  EXPECT_EQ(Task(r, 0).taps_done, 40);
  EXPECT_EQ(Task(r, 0).last_heartbeat, clock_.Now());
  EXPECT_EQ(ValueOrDie(store_->GetRun(r)).taps_done, 40);
  // Past the first expiry but within the extended one: nothing expires.
  clock_.Advance(absl::Seconds(20));
  EXPECT_TRUE(ValueOrDie(store_->ExpireLeases(clock_.Now())).empty());
  EXPECT_THAT(store_->Heartbeat(l.token, clock_.Now(), 101).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "taps_done"));
}

TEST_F(LeaseQueueTest, StaleTokenIsAbortedForEveryWrite) {
  const int64_t r = Create("a", 1);
  Lease old = MustLease("w1");
  clock_.Advance(kTtl);
  ASSERT_EQ(ValueOrDie(store_->ExpireLeases(clock_.Now())).size(), 1u);
  Lease fresh = MustLease("w2");
  ASSERT_EQ(fresh.token.attempt, old.token.attempt + 1);

  const auto aborted = StatusIs(absl::StatusCode::kAborted);
  EXPECT_THAT(store_->Heartbeat(old.token, clock_.Now(), std::nullopt).status(), aborted);
  EXPECT_THAT(store_->AppendSamples(old.token, MakeSamples(0, 1, 3)).status(), aborted);
  EXPECT_THAT(store_->SaveCheckpoint(old.token, "stale", 10), aborted);
  EXPECT_THAT(store_->PutSummary(old.token, sim::PointSummary{}), aborted);
  sim::PointSummary with_packing;
  with_packing.final_packing = "stale packing";
  EXPECT_THAT(store_->PutSummary(old.token, with_packing), aborted);
  EXPECT_THAT(store_->CompleteTask(old.token, {}, clock_.Now()), aborted);
  EXPECT_THAT(store_->FailTask(old.token, "boom", FailKind::kTransient, clock_.Now()), aborted);
  EXPECT_THAT(store_->ReleaseTask(old.token, clock_.Now()), aborted);
  // None of it landed; the new holder is untouched.
  EXPECT_TRUE(ValueOrDie(store_->GetSamples(r, {})).samples.empty());
  EXPECT_TRUE(ValueOrDie(store_->GetSummaries(r)).empty());
  EXPECT_THAT(store_->GetPacking(r, 0).status(), StatusIs(absl::StatusCode::kNotFound));
  TaskRecord t = Task(r, 0);
  EXPECT_EQ(t.state, TaskState::kLeased);
  EXPECT_EQ(t.lease_owner, "w2");
  EXPECT_EQ(t.checkpoint_bytes, 0);
  TAPSIM_EXPECT_OK(store_->Heartbeat(fresh.token, clock_.Now(), std::nullopt));

  // A finished task refuses its own last token too; an unknown task is NOT_FOUND.
  TAPSIM_ASSERT_OK(store_->CompleteTask(fresh.token, {}, clock_.Now()));
  EXPECT_THAT(store_->AppendSamples(fresh.token, MakeSamples(0, 1, 1)).status(), aborted);
  EXPECT_THAT(store_->Heartbeat(LeaseToken{r, 7, 1, "", ""}, clock_.Now(), std::nullopt).status(),
              StatusIs(absl::StatusCode::kNotFound));
}

// Every write under `token`, each expected to fail with `code`; then none
// of it may have landed.
void ExpectEveryWriteRefused(RunStore& store, const LeaseToken& token, absl::StatusCode code,
                             absl::Time now) {
  const auto refused = StatusIs(code);
  EXPECT_THAT(store.Heartbeat(token, now, 5).status(), refused);
  EXPECT_THAT(store.AppendSamples(token, MakeSamples(0, 1, 3)).status(), refused);
  EXPECT_THAT(store.AppendSamples(token, {}).status(), refused);
  EXPECT_THAT(store.SaveCheckpoint(token, "forged", 10), refused);
  sim::PointSummary forged;
  forged.final_packing = "forged packing";
  EXPECT_THAT(store.PutSummary(token, forged), refused);
  EXPECT_THAT(store.CompleteTask(token, {forged}, now), refused);
  EXPECT_THAT(store.FailTask(token, "forged", FailKind::kPermanent, now), refused);
  EXPECT_THAT(store.ReleaseTask(token, now), refused);
  EXPECT_TRUE(ValueOrDie(store.GetSamples(token.run_id, {})).samples.empty());
  EXPECT_TRUE(ValueOrDie(store.GetSummaries(token.run_id)).empty());
  TaskRecord t = ValueOrDie(store.ListTasks(token.run_id))[token.task_index];
  EXPECT_EQ(t.state, TaskState::kLeased);
  EXPECT_EQ(t.checkpoint_bytes, 0);
  EXPECT_EQ(t.taps_done, 0);
}

TEST_F(LeaseQueueTest, ATokenWithoutTheLeaseSecretIsAbortedForEveryWrite) {
  const int64_t r = Create("a", 1);
  const Lease lease = MustLease("w1");
  const int64_t seq = ValueOrDie(store_->GetRun(r)).last_event_seq;
  for (const std::string& secret :
       {std::string(), std::string("guess"), lease.token.secret + "0",
        lease.token.secret.substr(0, lease.token.secret.size() - 1)}) {
    LeaseToken forged = lease.token;
    forged.secret = secret;
    ExpectEveryWriteRefused(*store_, forged, absl::StatusCode::kAborted, clock_.Now());
    absl::Status st = store_->Heartbeat(forged, clock_.Now(), 5).status();
    EXPECT_THAT(std::string(st.message()), ::testing::HasSubstr("not held with this lease secret"));
    if (!secret.empty()) {
      EXPECT_THAT(std::string(st.message()), ::testing::Not(::testing::HasSubstr(secret)));
    }
  }
  EXPECT_EQ(ValueOrDie(store_->GetRun(r)).last_event_seq, seq);  // no event either
  TAPSIM_EXPECT_OK(store_->Heartbeat(lease.token, clock_.Now(), 5));
}

TEST_F(LeaseQueueTest, AnotherIdentityWithTheSecretIsDeniedEveryWrite) {
  Create("a", 1);
  const Lease lease = MustLease("w1");
  EXPECT_EQ(lease.token.identity, testing::kIdentity);
  LeaseToken other = lease.token;
  other.identity = "mallory";
  ExpectEveryWriteRefused(*store_, other, absl::StatusCode::kPermissionDenied, clock_.Now());
  TAPSIM_EXPECT_OK(store_->Heartbeat(lease.token, clock_.Now(), 5));
}

TEST_F(LeaseQueueTest, AnOldAttemptIsAbortedEvenWithTheNewSecret) {
  Create("a", 1);
  const Lease old = MustLease("w1");
  TAPSIM_ASSERT_OK(store_->ReleaseTask(old.token, clock_.Now()));
  const Lease fresh = MustLease("w1");
  LeaseToken replay = old.token;
  replay.secret = fresh.token.secret;
  EXPECT_THAT(store_->Heartbeat(replay, clock_.Now(), 1).status(),
              StatusIsWithMessage(absl::StatusCode::kAborted, "no longer holds it"));
  EXPECT_THAT(store_->Heartbeat(old.token, clock_.Now(), 1).status(),
              StatusIs(absl::StatusCode::kAborted));
  TAPSIM_EXPECT_OK(store_->Heartbeat(fresh.token, clock_.Now(), 1));
}

// The queue's gauges count workers and name identities, never worker ids
// (which the workers choose, and which name their host and pid).
TEST_F(LeaseQueueTest, QueueStatsCountWorkersAndNameIdentitiesOnly) {
  Create("a", 4);
  const std::string long_id = "host.example:4242/" + std::string(200, 'w');
  for (const auto& [worker, identity] : std::vector<std::pair<std::string, std::string>>{
           {long_id, "alice"}, {"node2:17/0", "alice"}, {"node3:9/0", "bob"}}) {
    ASSERT_TRUE(
        ValueOrDie(store_->LeaseTask(LeaseFor(worker, identity), kTtl, clock_.Now())).has_value());
  }
  const QueueStats stats = ValueOrDie(store_->GetQueueStats());
  EXPECT_EQ(stats.workers, 3);
  ASSERT_EQ(stats.identities.size(), 2u);
  EXPECT_EQ(stats.identities[0].first, "alice");
  EXPECT_EQ(stats.identities[1].first, "bob");
  EXPECT_EQ(stats.leased.size(), 3u);
}

TEST_F(LeaseQueueTest, AnIdentityHoldsAtMostMaxLeases) {
  Create("a", 4);
  LeaseRequest req = LeaseFor("w1");
  req.max_leases = 2;
  ASSERT_TRUE(ValueOrDie(store_->LeaseTask(req, kTtl, clock_.Now())).has_value());
  const Lease second = *ValueOrDie(store_->LeaseTask(req, kTtl, clock_.Now()));
  EXPECT_THAT(store_->LeaseTask(req, kTtl, clock_.Now()).status(),
              StatusIsWithMessage(absl::StatusCode::kResourceExhausted, "holds 2 leased tasks"));
  LeaseRequest other = LeaseFor("w2", "bob");
  other.max_leases = 2;
  ASSERT_TRUE(ValueOrDie(store_->LeaseTask(other, kTtl, clock_.Now())).has_value());
  TAPSIM_ASSERT_OK(store_->ReleaseTask(second.token, clock_.Now()));
  EXPECT_TRUE(ValueOrDie(store_->LeaseTask(req, kTtl, clock_.Now())).has_value());
  req.secret.clear();
  EXPECT_THAT(store_->LeaseTask(req, kTtl, clock_.Now()).status(),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

TEST_F(LeaseQueueTest, NoEventLogsTheSecretAndQuietWritesLogNothing) {
  const int64_t r = Create("a", 1);
  const Lease lease = MustLease("w1");
  TAPSIM_ASSERT_OK(store_->Heartbeat(lease.token, clock_.Now(), 3));
  const int64_t seq = ValueOrDie(store_->GetRun(r)).last_event_seq;
  for (int i = 0; i < 3; ++i) {
    TAPSIM_ASSERT_OK(store_->Heartbeat(lease.token, clock_.Now(), 3));  // no progress
    TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, {}));
  }
  EXPECT_EQ(ValueOrDie(store_->GetRun(r)).last_event_seq, seq);
  TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, MakeSamples(0, 1, 2)));
  TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, MakeSamples(0, 1, 2)));  // resent
  TAPSIM_ASSERT_OK(store_->FailTask(lease.token, "boom", FailKind::kTransient, clock_.Now()));
  const std::vector<Event> events = ValueOrDie(store_->EventsAfter(r, 0, 100));
  int sample_events = 0;
  for (const Event& e : events) {
    EXPECT_THAT(e.payload, ::testing::Not(::testing::HasSubstr(lease.token.secret)));
    sample_events += e.kind == EventKind::kSamples;
  }
  EXPECT_EQ(sample_events, 1);
}

TEST_F(LeaseQueueTest, ExpiredLeaseRequeuesWithCheckpointAndNextAttempt) {
  const int64_t r = Create("a", 2);
  Lease l = MustLease("w1");
  TAPSIM_ASSERT_OK(store_->SaveCheckpoint(l.token, std::string("state\0at\x01tap 40", 15), 40));
  TAPSIM_ASSERT_OK(store_->Heartbeat(l.token, clock_.Now(), 55));  // past the checkpoint
  EXPECT_EQ(Task(r, 0).checkpoint_bytes, 15);

  clock_.Advance(kTtl - absl::Microseconds(1));
  EXPECT_TRUE(ValueOrDie(store_->ExpireLeases(clock_.Now())).empty());
  clock_.Advance(absl::Microseconds(1));  // expiry is inclusive
  std::vector<TaskRef> expired = ValueOrDie(store_->ExpireLeases(clock_.Now()));
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].run_id, r);
  EXPECT_EQ(expired[0].task_index, 0);

  TaskRecord t = Task(r, 0);
  EXPECT_EQ(t.state, TaskState::kQueued);
  EXPECT_EQ(t.failures, 0);  // a lost lease is not a reported failure
  EXPECT_EQ(t.lease_losses, 1);
  EXPECT_NE(t.error.find("lease of worker w1 expired"), std::string::npos) << t.error;
  EXPECT_EQ(t.taps_done, 40);  // taps after the checkpoint are lost
  EXPECT_TRUE(t.lease_owner.empty());
  EXPECT_EQ(StateOf(r), RunState::kRunning);

  // Re-leased before the never-leased task 1 (it is older), resuming.
  Lease again = MustLease("w2");
  EXPECT_EQ(again.token.task_index, 0);
  EXPECT_EQ(again.token.attempt, 2);
  EXPECT_EQ(again.checkpoint, std::string("state\0at\x01tap 40", 15));
  EXPECT_EQ(again.checkpoint_taps_done, 40);
}

TEST_F(LeaseQueueTest, RetriedBatchesAreStoredExactlyOnce) {
  const int64_t r = Create("a", 1);
  Lease l = MustLease("w1");
  AppendResult first = ValueOrDie(store_->AppendSamples(l.token, MakeSamples(0, 1, 50)));
  EXPECT_EQ(first.inserted, 50);
  EXPECT_EQ(first.duplicates, 0);
  // The same batch again (its ack was lost), then one overlapping it.
  AppendResult retry = ValueOrDie(store_->AppendSamples(l.token, MakeSamples(0, 1, 50)));
  EXPECT_EQ(retry.inserted, 0);
  EXPECT_EQ(retry.duplicates, 50);
  AppendResult overlap = ValueOrDie(store_->AppendSamples(l.token, MakeSamples(0, 41, 20)));
  EXPECT_EQ(overlap.inserted, 10);
  EXPECT_EQ(overlap.duplicates, 10);

  // After an expiry, the next holder replays from its checkpoint.
  clock_.Advance(kTtl);
  TAPSIM_ASSERT_OK(store_->ExpireLeases(clock_.Now()));
  Lease next = MustLease("w2");
  AppendResult replay = ValueOrDie(store_->AppendSamples(next.token, MakeSamples(0, 31, 70)));
  EXPECT_EQ(replay.inserted, 40);
  EXPECT_EQ(replay.duplicates, 30);

  SamplePage all = ValueOrDie(store_->GetSamples(r, {1000, ""}));
  ASSERT_EQ(all.samples.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(all.samples[i].tap, i + 1);
}

TEST_F(LeaseQueueTest, HundredThousandSamplesInOneTransactionPerBatch) {
  const int64_t r = Create("a", 4, 25000);
  constexpr int kBatch = 10000;
  const int64_t commits_before = store_->commits();
  int64_t inserted = 0;
  int batches = 0;
  for (int point = 0; point < 4; ++point) {
    Lease l = MustLease("w1");
    for (int64_t first = 1; first <= 25000; first += kBatch) {
      const int64_t n = std::min<int64_t>(kBatch, 25000 - first + 1);
      inserted += ValueOrDie(store_->AppendSamples(l.token, MakeSamples(point, first, n))).inserted;
      ++batches;
    }
    TAPSIM_ASSERT_OK(store_->CompleteTask(l.token, {}, clock_.Now()));
  }
  EXPECT_EQ(inserted, 100000);
  EXPECT_EQ(batches, 12);
  // 4 leases + 12 batches + 4 completions: one transaction each, not one per sample.
  EXPECT_EQ(store_->commits() - commits_before, 20);
  int64_t stored = 0;
  PageRequest req{kMaxSamplePageSize, ""};
  do {
    SamplePage page = ValueOrDie(store_->GetSamples(r, req));
    stored += static_cast<int64_t>(page.samples.size());
    req.page_token = page.next_page_token;
  } while (!req.page_token.empty());
  EXPECT_EQ(stored, 100000);
  EXPECT_EQ(StateOf(r), RunState::kSucceeded);
}

TEST_F(LeaseQueueTest, RunSucceedsWhenItsLastTaskCompletesWithItsSummary) {
  const int64_t r = Create("a", 2);
  Lease a = MustLease("w1");
  Lease b = MustLease("w2");
  sim::PointSummary s0, s1;
  s0.point = 0;
  s1.point = 1;
  TAPSIM_ASSERT_OK(store_->CompleteTask(b.token, {s1}, clock_.Now()));
  EXPECT_EQ(StateOf(r), RunState::kRunning);
  EXPECT_EQ(Task(r, 1).state, TaskState::kSucceeded);
  EXPECT_EQ(Task(r, 1).taps_done, 100);
  clock_.Advance(absl::Seconds(5));
  TAPSIM_ASSERT_OK(store_->CompleteTask(a.token, {s0}, clock_.Now()));
  RunRecord run = ValueOrDie(store_->GetRun(r));
  EXPECT_EQ(run.state, RunState::kSucceeded);
  EXPECT_EQ(run.finished, clock_.Now());
  EXPECT_EQ(run.taps_done, 200);
  EXPECT_EQ(run.tasks_succeeded, 2);
  EXPECT_EQ(ValueOrDie(store_->GetSummaries(r)).size(), 2u);
  EXPECT_THAT(store_->CancelRun(r, clock_.Now()), StatusIs(absl::StatusCode::kFailedPrecondition));
  EXPECT_THAT(store_->RetryRun(r, clock_.Now()), StatusIs(absl::StatusCode::kFailedPrecondition));
}

TEST_F(LeaseQueueTest, FailuresRetryUpToMaxAttemptsThenFailTheRun) {
  const int64_t r = Create("a", 3);
  Lease other = MustLease("w-other");  // task 0 stays leased meanwhile
  for (int attempt = 1; attempt <= 3; ++attempt) {
    Lease l = MustLease("w1");
    ASSERT_EQ(l.token.task_index, 1);
    ASSERT_EQ(l.token.attempt, attempt);
    TAPSIM_ASSERT_OK(
        store_->FailTask(l.token, absl::StrCat("overlap at try ", attempt),
                                        FailKind::kTransient, clock_.Now()));
    if (attempt < 3) {
      EXPECT_EQ(Task(r, 1).state, TaskState::kQueued);
      EXPECT_EQ(StateOf(r), RunState::kRunning);
    }
  }
  TaskRecord t = Task(r, 1);
  EXPECT_EQ(t.state, TaskState::kFailed);
  EXPECT_EQ(t.failures, 3);
  EXPECT_EQ(t.error, "overlap at try 3");
  RunRecord run = ValueOrDie(store_->GetRun(r));
  EXPECT_EQ(run.state, RunState::kFailed);
  EXPECT_NE(run.error.find("overlap at try 3"), std::string::npos);
  EXPECT_EQ(Task(r, 2).state, TaskState::kCancelled);  // queued: cancelled
  // The leased one hears of it and ends CANCELLED whatever its worker says.
  EXPECT_TRUE(
      ValueOrDie(store_->Heartbeat(other.token, clock_.Now(), std::nullopt)).cancel_requested);
  TAPSIM_ASSERT_OK(store_->CompleteTask(other.token, {}, clock_.Now()));
  EXPECT_EQ(Task(r, 0).state, TaskState::kCancelled);
  EXPECT_EQ(StateOf(r), RunState::kFailed);
}

TEST_F(LeaseQueueTest, PermanentFailureFailsTheRunAtOnce) {
  const int64_t id = Create("h", 2);
  Lease l = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  TAPSIM_ASSERT_OK(
      store_->FailTask(l.token, "model A is not available", FailKind::kPermanent, clock_.Now()));
  RunRecord run = ValueOrDie(store_->GetRun(id));
  EXPECT_EQ(run.state, RunState::kFailed);
  EXPECT_NE(run.error.find("model A is not available"), std::string::npos) << run.error;
  std::vector<TaskRecord> tasks = ValueOrDie(store_->ListTasks(id));
  EXPECT_EQ(tasks[0].state, TaskState::kFailed);
  EXPECT_EQ(tasks[1].state, TaskState::kCancelled);
}

// A task that kills its worker every time, at the same tap: its leases
// expire with no checkpoint progress, max_lease_losses (4) times, and it fails.
TEST_F(LeaseQueueTest, ExpiriesWithoutProgressFailTheTaskAtMaxLeaseLosses) {
  const int64_t r = Create("a", 1);
  for (int i = 1; i <= 4; ++i) {
    Lease l = MustLease("crashy");
    EXPECT_EQ(l.token.attempt, i);
    TAPSIM_ASSERT_OK(store_->SaveCheckpoint(l.token, "ckpt", 20));  // the same tap each time
    clock_.Advance(kTtl);
    ASSERT_EQ(ValueOrDie(store_->ExpireLeases(clock_.Now())).size(), 1u);
    if (i < 4) {
      EXPECT_EQ(Task(r, 0).state, TaskState::kQueued);
    }
  }
  TaskRecord t = Task(r, 0);
  EXPECT_EQ(t.state, TaskState::kFailed);
  EXPECT_EQ(t.failures, 0);
  EXPECT_EQ(t.lease_losses, 4);
  RunRecord run = ValueOrDie(store_->GetRun(r));
  EXPECT_EQ(run.state, RunState::kFailed);
  EXPECT_NE(run.error.find("lost its lease 4 times in a row without progress"), std::string::npos)
      << run.error;
  EXPECT_NE(run.error.find("expired"), std::string::npos) << run.error;
}

// Leases lost to stopped or preempted workers while the task keeps
// checkpointing further: never a failure, however many; the fencing token
// still grows by one a lease.
TEST_F(LeaseQueueTest, ExpiriesWithProgressBetweenThemNeverFailTheTask) {
  const int64_t r = Create("a", 1);
  for (int i = 1; i <= 12; ++i) {
    Lease l = MustLease("stopped");
    EXPECT_EQ(l.token.attempt, i);
    TAPSIM_ASSERT_OK(store_->SaveCheckpoint(l.token, "ckpt", 5 * i));
    clock_.Advance(kTtl);
    ASSERT_EQ(ValueOrDie(store_->ExpireLeases(clock_.Now())).size(), 1u);
    EXPECT_EQ(Task(r, 0).state, TaskState::kQueued) << "lease " << i;
    EXPECT_EQ(Task(r, 0).lease_losses, 1);
  }
  Lease last = MustLease("w");
  EXPECT_EQ(last.token.attempt, 13);
  TAPSIM_ASSERT_OK(store_->CompleteTask(last.token, {}, clock_.Now()));
  EXPECT_EQ(StateOf(r), RunState::kSucceeded);
}

// Reported failures and lost leases have limits of their own: two of each
// leave the task queued (limits 3 and 4).
TEST_F(LeaseQueueTest, FailuresAndLeaseLossesAreCountedApart) {
  const int64_t r = Create("a", 1);
  for (int i = 0; i < 2; ++i) {
    TAPSIM_ASSERT_OK(store_->FailTask(MustLease("w").token, "oops", FailKind::kTransient,
                                      clock_.Now()));
    MustLease("w");
    clock_.Advance(kTtl);
    ASSERT_EQ(ValueOrDie(store_->ExpireLeases(clock_.Now())).size(), 1u);
  }
  TaskRecord t = Task(r, 0);
  EXPECT_EQ(t.state, TaskState::kQueued);
  EXPECT_EQ(t.failures, 2);
  EXPECT_EQ(t.lease_losses, 2);
  EXPECT_EQ(t.attempt, 4);
  // RetryRun of a failed run resets both.
  TAPSIM_ASSERT_OK(store_->FailTask(MustLease("w").token, "oops again", FailKind::kTransient,
                                    clock_.Now()));
  EXPECT_EQ(StateOf(r), RunState::kFailed);
  EXPECT_EQ(Task(r, 0).error, "oops again");
  TAPSIM_ASSERT_OK(store_->RetryRun(r, clock_.Now()));
  t = Task(r, 0);
  EXPECT_EQ(t.failures, 0);
  EXPECT_EQ(t.lease_losses, 0);
  EXPECT_EQ(MustLease("w").token.attempt, 6);
}

TEST_F(LeaseQueueTest, ReleaseRequeuesWithoutCountingAFailure) {
  const int64_t r = Create("a", 1);
  for (int i = 0; i < 5; ++i) {
    Lease l = MustLease("preempted");
    TAPSIM_ASSERT_OK(store_->SaveCheckpoint(l.token, "ckpt", 10 * (i + 1)));
    TAPSIM_ASSERT_OK(store_->ReleaseTask(l.token, clock_.Now()));
  }
  TaskRecord t = Task(r, 0);
  EXPECT_EQ(t.state, TaskState::kQueued);
  EXPECT_EQ(t.failures, 0);
  EXPECT_EQ(t.lease_losses, 0);
  EXPECT_EQ(t.attempt, 5);
  EXPECT_EQ(t.taps_done, 50);
  EXPECT_EQ(MustLease("w").checkpoint_taps_done, 50);
}

TEST_F(LeaseQueueTest, CancelFlagsLeasedTasksAndTheyEndCancelled) {
  const int64_t r = Create("a", 3);
  Lease a = MustLease("w1");
  Lease b = MustLease("w2");
  TAPSIM_ASSERT_OK(store_->CancelRun(r, clock_.Now()));
  EXPECT_EQ(StateOf(r), RunState::kCancelled);
  EXPECT_EQ(Task(r, 2).state, TaskState::kCancelled);
  EXPECT_TRUE(Task(r, 0).cancel_requested);
  EXPECT_EQ(Task(r, 0).state, TaskState::kLeased);
  HeartbeatResult hb = ValueOrDie(store_->Heartbeat(a.token, clock_.Now(), std::nullopt));
  EXPECT_TRUE(hb.cancel_requested);
  // Worker a stops and says so; worker b is never heard from again.
  TAPSIM_ASSERT_OK(store_->FailTask(a.token, "cancelled", FailKind::kTransient, clock_.Now()));
  EXPECT_EQ(Task(r, 0).state, TaskState::kCancelled);
  clock_.Advance(kTtl);
  TAPSIM_ASSERT_OK(store_->ExpireLeases(clock_.Now()));
  EXPECT_EQ(Task(r, 1).state, TaskState::kCancelled);
  EXPECT_FALSE(ValueOrDie(store_->LeaseTask(LeaseFor("w3"), kTtl, clock_.Now())).has_value());
  EXPECT_EQ(StateOf(r), RunState::kCancelled);
  (void)b;
}

TEST_F(LeaseQueueTest, RetryRequeuesFailedAndCancelledTasks) {
  const int64_t r = Create("a", 2);
  Lease a = MustLease("w1");
  TAPSIM_ASSERT_OK(store_->CompleteTask(a.token, {}, clock_.Now()));
  Lease b = MustLease("w1");
  TAPSIM_ASSERT_OK(store_->SaveCheckpoint(b.token, "ckpt", 30));
  TAPSIM_ASSERT_OK(store_->CancelRun(r, clock_.Now()));
  TAPSIM_ASSERT_OK(store_->FailTask(b.token, "stopped", FailKind::kTransient, clock_.Now()));
  EXPECT_THAT(store_->RetryRun(r + 1, clock_.Now()), StatusIs(absl::StatusCode::kNotFound));
  TAPSIM_ASSERT_OK(store_->RetryRun(r, clock_.Now()));
  RunRecord run = ValueOrDie(store_->GetRun(r));
  EXPECT_EQ(run.state, RunState::kRunning);
  EXPECT_FALSE(run.finished.has_value());
  EXPECT_EQ(Task(r, 0).state, TaskState::kSucceeded);  // kept
  Lease again = MustLease("w2");
  EXPECT_EQ(again.token.task_index, 1);
  EXPECT_EQ(again.checkpoint, "ckpt");
  TAPSIM_ASSERT_OK(store_->CompleteTask(again.token, {}, clock_.Now()));
  EXPECT_EQ(StateOf(r), RunState::kSucceeded);
}

}  // namespace
}  // namespace tapsim::store
