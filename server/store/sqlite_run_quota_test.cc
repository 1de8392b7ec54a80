// The per-owner limit on unfinished runs (CreateOptions::max_active_per_owner)
// and the query that counts them (CountActiveRuns).
#include <string>

#include "server/store/sqlite_store.h"
#include "server/store/testing/store_test_util.h"

namespace tapsim::store {
namespace {

using ::tapsim::store::testing::FakeClock;
using ::tapsim::store::testing::MakeRun;
using ::tapsim::store::testing::StatusIsWithMessage;
using ::tapsim::store::testing::ValueOrDie;

class RunQuotaTest : public ::testing::Test {
 protected:
  void SetUp() override { store_ = ValueOrDie(SqliteStore::Open(":memory:")); }

  absl::StatusOr<CreateRunResult> Create(const std::string& hash, const std::string& owner,
                                         int limit, const std::string& request_id = "") {
    NewRun run = MakeRun(hash, 1, 10);
    run.owner = owner;
    run.request_id = request_id;
    clock_.Advance(absl::Seconds(1));
    return store_->CreateRun(run, {false, limit}, clock_.Now());
  }
  int64_t Runs() {
    return ValueOrDie(store_->ListRuns(RunFilter{}, PageRequest{kMaxRunPageSize, ""})).runs.size();
  }

  FakeClock clock_;
  std::unique_ptr<SqliteStore> store_;
};

TEST_F(RunQuotaTest, CountsQueuedAndRunningRunsOfOneOwnerOnly) {
  const int64_t a1 = ValueOrDie(Create("a1", "alice", 0)).run_id;
  ValueOrDie(Create("a2", "alice", 0));
  const int64_t a3 = ValueOrDie(Create("a3", "alice", 0)).run_id;
  ValueOrDie(Create("b1", "bob", 0));
  EXPECT_EQ(ValueOrDie(store_->CountActiveRuns("alice")), 3);
  EXPECT_EQ(ValueOrDie(store_->CountActiveRuns("bob")), 1);
  EXPECT_EQ(ValueOrDie(store_->CountActiveRuns("nobody")), 0);
  // A leased task makes its run RUNNING: still counted.
  ASSERT_TRUE(ValueOrDie(store_->LeaseTask(testing::LeaseFor("w"), absl::Seconds(30), clock_.Now())).has_value());
  EXPECT_EQ(ValueOrDie(store_->GetRun(a1)).state, RunState::kRunning);
  EXPECT_EQ(ValueOrDie(store_->CountActiveRuns("alice")), 3);
  // A finished run is not.
  TAPSIM_ASSERT_OK(store_->CancelRun(a3, clock_.Now()));
  EXPECT_EQ(ValueOrDie(store_->CountActiveRuns("alice")), 2);
  // An owner name is a bound value, never SQL.
  EXPECT_EQ(ValueOrDie(store_->CountActiveRuns("alice' OR '1'='1")), 0);
}

TEST_F(RunQuotaTest, TheRunPastTheLimitIsRefusedAndNothingIsStored) {
  ASSERT_TRUE(Create("a1", "alice", 2).ok());
  ASSERT_TRUE(Create("a2", "alice", 2).ok());
  const auto refused = Create("a3", "alice", 2);
  EXPECT_THAT(refused.status(),
              StatusIsWithMessage(absl::StatusCode::kResourceExhausted, "--max-queued-runs 2"));
  EXPECT_THAT(refused.status(), StatusIsWithMessage(absl::StatusCode::kResourceExhausted,
                                                    "alice already has 2 runs"));
  EXPECT_EQ(Runs(), 2);
  // Not a storage error: the next write goes through.
  TAPSIM_EXPECT_OK(store_->WriteError());
  // Another owner has a limit of its own.
  EXPECT_TRUE(Create("b1", "bob", 2).ok());
  EXPECT_EQ(Runs(), 3);
}

TEST_F(RunQuotaTest, ARepeatedRequestOrIdenticalSpecStillReturnsItsRun) {
  const int64_t first = ValueOrDie(Create("a1", "alice", 2, "req-1")).run_id;
  ASSERT_TRUE(Create("a2", "alice", 2).ok());
  // At the limit: a retried submit and a submit of the same spec are answered
  // with their existing runs, not refused.
  const CreateRunResult again = ValueOrDie(Create("a1", "alice", 2, "req-1"));
  EXPECT_EQ(again.outcome, CreateRunResult::Outcome::kSameRequest);
  EXPECT_EQ(again.run_id, first);
  const CreateRunResult same = ValueOrDie(Create("a2", "alice", 2));
  EXPECT_EQ(same.outcome, CreateRunResult::Outcome::kSameSpec);
  EXPECT_EQ(Runs(), 2);
}

TEST_F(RunQuotaTest, AFinishedRunFreesItsPlace) {
  const int64_t a1 = ValueOrDie(Create("a1", "alice", 1)).run_id;
  EXPECT_FALSE(Create("a2", "alice", 1).ok());
  TAPSIM_ASSERT_OK(store_->CancelRun(a1, clock_.Now()));
  EXPECT_TRUE(Create("a2", "alice", 1).ok());
}

}  // namespace
}  // namespace tapsim::store
