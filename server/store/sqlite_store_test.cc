// Runs, listing, deduplication, cancellation, results and events of
// SqliteStore, on in-memory databases.
#include "server/store/arch_sizes_column.h"
#include "server/store/sqlite_store.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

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
using ::testing::ElementsAre;

class SqliteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { store_ = ValueOrDie(SqliteStore::Open(":memory:")); }

  int64_t Create(const NewRun& run, bool force = false) {
    CreateRunResult r = ValueOrDie(store_->CreateRun(run, {force}, clock_.Now()));
    clock_.Advance(absl::Seconds(1));
    return r.run_id;
  }
  std::vector<int64_t> Ids(const RunPage& page) {
    std::vector<int64_t> ids;
    for (const RunRecord& r : page.runs) ids.push_back(r.id);
    return ids;
  }

  FakeClock clock_;
  std::unique_ptr<SqliteStore> store_;
};

TEST_F(SqliteStoreTest, CreateThenGetReturnsEverythingStored) {
  NewRun run = MakeRun("h1", 3, 50);
  run.request_id = "req-1";
  run.tags = {"b", "a", "b"};
  const absl::Time created = clock_.Now();
  CreateRunResult c = ValueOrDie(store_->CreateRun(run, {}, created));
  EXPECT_EQ(c.outcome, CreateRunResult::Outcome::kCreated);

  RunRecord r = ValueOrDie(store_->GetRun(c.run_id));
  EXPECT_EQ(r.id, c.run_id);
  EXPECT_EQ(r.spec, run.spec);
  EXPECT_EQ(r.spec_hash, "h1");
  EXPECT_EQ(r.owner, "alice");
  EXPECT_EQ(r.label, "lab");
  EXPECT_THAT(r.tags, ElementsAre("a", "b"));  // sorted, deduplicated
  EXPECT_EQ(r.request_id, "req-1");
  EXPECT_EQ(r.code_version, "0.1.0");
  EXPECT_EQ(r.state, RunState::kQueued);
  EXPECT_EQ(r.created, created);
  EXPECT_FALSE(r.started.has_value());
  EXPECT_FALSE(r.finished.has_value());
  EXPECT_EQ(r.taps_done, 0);
  EXPECT_EQ(r.taps_total, 150);
  EXPECT_EQ(r.tasks_total, 3);
  EXPECT_GT(r.last_event_seq, 0);

  std::vector<TaskRecord> tasks = ValueOrDie(store_->ListTasks(c.run_id));
  ASSERT_EQ(tasks.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(tasks[i].task_index, i);
    EXPECT_EQ(tasks[i].state, TaskState::kQueued);
    EXPECT_EQ(tasks[i].attempt, 0);
    EXPECT_EQ(tasks[i].taps_total, 50);
  }
}

TEST_F(SqliteStoreTest, UnknownRunIsNotFound) {
  EXPECT_THAT(store_->GetRun(42).status(), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(store_->ListTasks(42).status(), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(store_->CancelRun(42, clock_.Now()), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(store_->GetSamples(42, {}).status(), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(store_->GetSummaries(42).status(), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(store_->EventsAfter(42, 0, 10).status(), StatusIs(absl::StatusCode::kNotFound));
}

TEST_F(SqliteStoreTest, BadRunIsRefusedAndNothingStored) {
  NewRun none = MakeRun("h", 0);
  EXPECT_THAT(store_->CreateRun(none, {}, clock_.Now()).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "taps_per_task"));
  NewRun zero = MakeRun("h", 2, 0);
  EXPECT_THAT(store_->CreateRun(zero, {}, clock_.Now()).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "taps_per_task[0]"));
  EXPECT_TRUE(ValueOrDie(store_->ListRuns({}, {})).runs.empty());
}

TEST_F(SqliteStoreTest, IdenticalSpecReturnsExistingRunUnlessForced) {
  const int64_t first = Create(MakeRun("same"));
  CreateRunResult again = ValueOrDie(store_->CreateRun(MakeRun("same"), {}, clock_.Now()));
  EXPECT_EQ(again.run_id, first);
  EXPECT_EQ(again.outcome, CreateRunResult::Outcome::kSameSpec);

  CreateRunResult forced = ValueOrDie(store_->CreateRun(MakeRun("same"), {true}, clock_.Now()));
  EXPECT_NE(forced.run_id, first);
  EXPECT_EQ(forced.outcome, CreateRunResult::Outcome::kCreated);
  // The newest identical run is the one returned from now on.
  EXPECT_EQ(ValueOrDie(store_->CreateRun(MakeRun("same"), {}, clock_.Now())).run_id, forced.run_id);
  EXPECT_NE(Create(MakeRun("other")), first);
}

TEST_F(SqliteStoreTest, CancelledRunIsNotReusedForAnIdenticalSpec) {
  const int64_t first = Create(MakeRun("same"));
  TAPSIM_ASSERT_OK(store_->CancelRun(first, clock_.Now()));
  CreateRunResult again = ValueOrDie(store_->CreateRun(MakeRun("same"), {}, clock_.Now()));
  EXPECT_NE(again.run_id, first);
  EXPECT_EQ(again.outcome, CreateRunResult::Outcome::kCreated);
}

TEST_F(SqliteStoreTest, RequestIdMakesSubmitIdempotent) {
  NewRun run = MakeRun("h");
  run.request_id = "retry-me";
  const int64_t first = Create(run, /*force=*/true);
  // A retried submit, even a forced one, returns the same run.
  CreateRunResult again = ValueOrDie(store_->CreateRun(run, {true}, clock_.Now()));
  EXPECT_EQ(again.run_id, first);
  EXPECT_EQ(again.outcome, CreateRunResult::Outcome::kSameRequest);
  EXPECT_EQ(ValueOrDie(store_->ListRuns({}, {})).runs.size(), 1u);

  // Another owner's request id is another request.
  NewRun bob = run;
  bob.owner = "bob";
  EXPECT_NE(ValueOrDie(store_->CreateRun(bob, {true}, clock_.Now())).run_id, first);

  // The same request id with another spec is a client bug.
  NewRun changed = MakeRun("different");
  changed.request_id = "retry-me";
  EXPECT_THAT(store_->CreateRun(changed, {}, clock_.Now()).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "request_id"));
}

TEST_F(SqliteStoreTest, ListFiltersByStateLabelTagOwnerAndTime) {
  NewRun a = MakeRun("a");
  a.label = "sweep-1";
  a.tags = {"paper"};
  NewRun b = MakeRun("b");
  b.label = "sweep-2";
  b.tags = {"scratch"};
  b.owner = "bob";
  NewRun c = MakeRun("c");
  c.label = "sweep-1";
  c.tags = {"paper", "scratch"};
  const absl::Time t0 = clock_.Now();
  const int64_t ia = Create(a);  // at t0
  const int64_t ib = Create(b);  // at t0 + 1 s
  const int64_t ic = Create(c);  // at t0 + 2 s
  TAPSIM_ASSERT_OK(store_->CancelRun(ib, clock_.Now()));

  auto list = [&](const RunFilter& f) { return Ids(ValueOrDie(store_->ListRuns(f, {}))); };
  EXPECT_THAT(list({}), ElementsAre(ic, ib, ia));  // newest first
  RunFilter f;
  f.label = "sweep-1";
  EXPECT_THAT(list(f), ElementsAre(ic, ia));
  f = {};
  f.tag = "scratch";
  EXPECT_THAT(list(f), ElementsAre(ic, ib));
  f = {};
  f.owner = "bob";
  EXPECT_THAT(list(f), ElementsAre(ib));
  f = {};
  f.state = RunState::kCancelled;
  EXPECT_THAT(list(f), ElementsAre(ib));
  f = {};
  f.state = RunState::kQueued;
  f.tag = "paper";
  EXPECT_THAT(list(f), ElementsAre(ic, ia));
  f = {};
  f.created_after = t0;  // exclusive
  EXPECT_THAT(list(f), ElementsAre(ic, ib));
  f.created_before = t0 + absl::Seconds(2);  // exclusive
  EXPECT_THAT(list(f), ElementsAre(ib));
  f = {};
  f.label = "nobody";
  EXPECT_TRUE(list(f).empty());
}

TEST_F(SqliteStoreTest, PageTokenResumesExactlyEvenWhileRunsAreAdded) {
  std::vector<int64_t> ids;
  for (int i = 0; i < 7; ++i) ids.push_back(Create(MakeRun(absl::StrCat("h", i))));
  RunPage p1 = ValueOrDie(store_->ListRuns({}, {3, ""}));
  EXPECT_THAT(Ids(p1), ElementsAre(ids[6], ids[5], ids[4]));
  ASSERT_FALSE(p1.next_page_token.empty());

  Create(MakeRun("newcomer"));  // must not shift the pages that follow
  RunPage p2 = ValueOrDie(store_->ListRuns({}, {3, p1.next_page_token}));
  EXPECT_THAT(Ids(p2), ElementsAre(ids[3], ids[2], ids[1]));
  RunPage p3 = ValueOrDie(store_->ListRuns({}, {3, p2.next_page_token}));
  EXPECT_THAT(Ids(p3), ElementsAre(ids[0]));
  EXPECT_TRUE(p3.next_page_token.empty());

  // Exactly one page's worth left: no empty extra page.
  RunPage all = ValueOrDie(store_->ListRuns({}, {8, ""}));
  EXPECT_EQ(all.runs.size(), 8u);
  EXPECT_TRUE(all.next_page_token.empty());
}

TEST_F(SqliteStoreTest, PageTokenIsCheckedAgainstTheFilter) {
  for (int i = 0; i < 4; ++i) Create(MakeRun(absl::StrCat("h", i)));
  RunPage p1 = ValueOrDie(store_->ListRuns({}, {2, ""}));
  RunFilter other;
  other.label = "lab";
  EXPECT_THAT(store_->ListRuns(other, {2, p1.next_page_token}).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "page_token"));
  EXPECT_THAT(store_->ListRuns({}, {2, "garbage!"}).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "page_token"));
  EXPECT_THAT(store_->ListRuns({}, {-1, ""}).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "page_size"));
}

TEST_F(SqliteStoreTest, CancelQueuedRunCancelsItsTasks) {
  const int64_t id = Create(MakeRun("h", 3));
  const absl::Time when = clock_.Now();
  TAPSIM_ASSERT_OK(store_->CancelRun(id, when));
  RunRecord r = ValueOrDie(store_->GetRun(id));
  EXPECT_EQ(r.state, RunState::kCancelled);
  EXPECT_EQ(r.finished, when);
  for (const TaskRecord& t : ValueOrDie(store_->ListTasks(id))) {
    EXPECT_EQ(t.state, TaskState::kCancelled);
  }
  // Nothing left to lease; a second cancel is refused.
  EXPECT_FALSE(ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now())).has_value());
  EXPECT_THAT(store_->CancelRun(id, clock_.Now()),
              StatusIsWithMessage(absl::StatusCode::kFailedPrecondition, "already finished"));
}

TEST_F(SqliteStoreTest, SamplesRoundTripBitForBitIncludingNaN) {
  const int64_t id = Create(MakeRun("h", 1));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  std::vector<sim::Sample> in = MakeSamples(0, 1, 3);
  in[1].arches = std::numeric_limits<double>::quiet_NaN();  // a model without arches
  in[2].phi = 0.1 + 0.2;                                    // not a short decimal
  TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, in));
  SamplePage page = ValueOrDie(store_->GetSamples(id, {}));
  ASSERT_EQ(page.samples.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const sim::Sample& a = in[i];
    const sim::Sample& b = page.samples[i];
    EXPECT_EQ(b.point, a.point);
    EXPECT_EQ(b.tap, a.tap);
    EXPECT_EQ(b.phi, a.phi);
    EXPECT_EQ(b.phi_half, a.phi_half);
    EXPECT_EQ(b.epsilon, a.epsilon);
    EXPECT_EQ(b.expansion, a.expansion);
    EXPECT_EQ(b.bed_height, a.bed_height);
    EXPECT_EQ(b.cm_height, a.cm_height);
    EXPECT_EQ(std::isnan(b.arches), std::isnan(a.arches));
    if (!std::isnan(a.arches)) {
      EXPECT_EQ(b.arches, a.arches);
    }
    EXPECT_EQ(b.mean_arch_size, a.mean_arch_size);
    EXPECT_EQ(b.in_arches, a.in_arches);
    EXPECT_EQ(b.deposition_sweeps, a.deposition_sweeps);
    EXPECT_EQ(b.capped, a.capped);
  }
}

TEST_F(SqliteStoreTest, SamplePagesCoverEverySampleOnceInOrder) {
  const int64_t id = Create(MakeRun("h", 1));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  for (int point = 2; point >= 0; --point) {  // stored out of order
    TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, MakeSamples(point, 1, 10)));
  }
  std::vector<std::pair<int, int64_t>> seen;
  PageRequest req{7, ""};
  int pages = 0;
  do {
    SamplePage page = ValueOrDie(store_->GetSamples(id, req));
    for (const sim::Sample& s : page.samples) seen.emplace_back(s.point, s.tap);
    req.page_token = page.next_page_token;
    ++pages;
  } while (!req.page_token.empty());
  EXPECT_EQ(pages, 5);
  ASSERT_EQ(seen.size(), 30u);
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].first, static_cast<int>(i / 10));
    EXPECT_EQ(seen[i].second, static_cast<int64_t>(i % 10) + 1);
  }
  const int64_t other = Create(MakeRun("h2", 1));
  SamplePage p = ValueOrDie(store_->GetSamples(id, {7, ""}));
  EXPECT_THAT(store_->GetSamples(other, {7, p.next_page_token}).status(),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

TEST_F(SqliteStoreTest, SummariesRoundTripAndAreReplacedNotDuplicated) {
  const int64_t id = Create(MakeRun("h", 1));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  sim::PointSummary s;
  s.point = 1;
  s.epsilon = {0.5, 0, 0};
  s.expansion = 1.25;
  s.gamma = std::numeric_limits<double>::quiet_NaN();
  s.phi = {0.81, 0.002, 100, 25, true};
  s.phi_half = {0.8, 0.003, 100, 12, false};
  s.arches = {12.5, 0.4, 100};
  s.mean_arch_size = {3.25, 0.1, 100};
  s.in_arches = {40, 1, 100};
  s.samples = 100;
  s.capped_taps = 2;
  s.arch_sizes = {{2, 640}, {3, 410}, {11, 1}};
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  s.phi.mean = 0.82;
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  std::vector<sim::PointSummary> out = ValueOrDie(store_->GetSummaries(id));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].point, 1);
  EXPECT_EQ(out[0].phi.mean, 0.82);
  EXPECT_EQ(out[0].phi.err, 0.002);
  EXPECT_EQ(out[0].phi.n, 100);
  EXPECT_EQ(out[0].phi_half.err, 0.003);
  // The blocking of each error is kept (issue 21).
  EXPECT_EQ(out[0].phi.blocks, 25);
  EXPECT_TRUE(out[0].phi.converged);
  EXPECT_EQ(out[0].phi_half.blocks, 12);
  EXPECT_FALSE(out[0].phi_half.converged);
  EXPECT_EQ(out[0].arches.blocks, 0);
  EXPECT_EQ(out[0].arches.mean, 12.5);
  EXPECT_EQ(out[0].mean_arch_size.mean, 3.25);
  EXPECT_EQ(out[0].in_arches.n, 100);
  EXPECT_EQ(out[0].expansion, 1.25);
  EXPECT_TRUE(std::isnan(out[0].gamma));
  EXPECT_EQ(out[0].samples, 100);
  EXPECT_EQ(out[0].capped_taps, 2);
  EXPECT_EQ(out[0].arch_sizes, s.arch_sizes);
}

// A summary event names its point in the typed field; no other event has one.
TEST_F(SqliteStoreTest, SummaryEventsCarryTheirPoint) {
  const int64_t id = Create(MakeRun("h", 1));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, MakeSamples(3, 1, 2)));
  sim::PointSummary s;
  s.point = 3;
  s.phi = {0.81, 0.002, 100};
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  TAPSIM_ASSERT_OK(store_->CompleteTask(lease.token, {}, clock_.Now()));
  int summaries = 0;
  for (const Event& e : ValueOrDie(store_->EventsAfter(id, 0, 1000))) {
    if (e.kind == EventKind::kSummary) {
      ++summaries;
      EXPECT_EQ(e.point, 3);
    } else {
      EXPECT_EQ(e.point, std::nullopt) << EventKindName(e.kind);
    }
  }
  EXPECT_EQ(summaries, 1);
}

// A stored n(s) entry this build cannot read (a forged {0: 5}, written before
// the core checked histograms, or garbage) is skipped and logged: the run's
// other summaries and the rest of its n(s) stay readable.
TEST(SqliteStoreLogTest, UnreadableArchSizeEntriesAreSkippedAndLogged) {
  std::vector<std::string> log;
  SqliteStore::Options opt;
  opt.log = [&log](absl::string_view line) { log.emplace_back(line); };
  auto store = ValueOrDie(SqliteStore::Open(":memory:", opt));
  FakeClock clock;
  const int64_t id = ValueOrDie(store->CreateRun(MakeRun("h", 1), {}, clock.Now())).run_id;
  Lease lease = *ValueOrDie(store->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock.Now()));
  sim::PointSummary s;
  s.point = 0;
  s.arch_sizes = {{0, 5}, {1, 2}, {2, 7}, {5, -3}};  // the store itself checks nothing
  TAPSIM_ASSERT_OK(store->PutSummary(lease.token, s));
  s.point = 1;
  s.arch_sizes = {{3, 4}};
  TAPSIM_ASSERT_OK(store->PutSummary(lease.token, s));
  std::vector<sim::PointSummary> out = ValueOrDie(store->GetSummaries(id));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].arch_sizes, (std::map<int, int64_t>{{2, 7}}));
  EXPECT_EQ(out[1].arch_sizes, (std::map<int, int64_t>{{3, 4}}));
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0],
            "run 1 point 0: skipped unreadable entries of arch_sizes: '0:5' '1:2' '5:-3'");
}

TEST(ArchSizesColumnTest, ParsingSkipsWhatFormattingCannotWrite) {
  std::string skipped;
  EXPECT_EQ(internal::ParseArchSizes("2:7 x 3:1:1 3:2 3:9 4: :5 \x1b[2J:1", &skipped),
            (std::map<int, int64_t>{{2, 7}, {3, 2}}));
  EXPECT_EQ(skipped, "'x' '3:1:1' '3:9' '4:' ':5' '[2J:1'");
  skipped.clear();
  EXPECT_EQ(internal::ParseArchSizes("\x1b]52;c;Zm9v\x07:1", &skipped).size(), 0u);
  EXPECT_EQ(skipped, "']52;c;Zm9v:1'");  // nothing a terminal would act on
  const std::map<int, int64_t> sizes = {{2, 640}, {3, 410}, {11, 1}};
  skipped.clear();
  EXPECT_EQ(internal::ParseArchSizes(internal::FormatArchSizes(sizes), &skipped), sizes);
  EXPECT_EQ(skipped, "");
}

// The packing rides with its summary: one transaction, one row per point,
// one event; resending either changes nothing; results never carry it.
TEST_F(SqliteStoreTest, PackingIsStoredWithItsSummaryExactlyOnce) {
  const int64_t id = Create(MakeRun("h", 1));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  sim::PointSummary s;
  s.point = 0;
  s.phi = {0.81, 0.002, 100};
  s.final_packing = "1\nLattice=\"5 0 0 0 1 0 0 0 1\" pbc=\"F F F\"\nP 2.5 0 0.5 0.5\n";
  auto summary_events = [&] {
    int n = 0;
    for (const Event& e : ValueOrDie(store_->EventsAfter(id, 0, 1000)))
      n += e.kind == EventKind::kSummary;
    return n;
  };
  EXPECT_THAT(store_->GetPacking(id, 0).status(), StatusIs(absl::StatusCode::kNotFound));
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  PackingRecord p = ValueOrDie(store_->GetPacking(id, 0));
  EXPECT_EQ(p.point, 0);
  EXPECT_EQ(p.task_index, 0);
  EXPECT_EQ(p.format, "extxyz");
  EXPECT_EQ(p.data, s.final_packing);
  EXPECT_EQ(summary_events(), 1);

  // A resent summary (the same values): acknowledged, nothing new.
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  EXPECT_EQ(summary_events(), 1);
  // The summaries CompleteTask carries have no packing: the stored one stays.
  sim::PointSummary without = s;
  without.final_packing.clear();
  TAPSIM_ASSERT_OK(store_->CompleteTask(lease.token, {without}, clock_.Now()));
  EXPECT_EQ(summary_events(), 1);
  EXPECT_EQ(ValueOrDie(store_->GetPacking(id, 0)).data, s.final_packing);

  std::vector<sim::PointSummary> out = ValueOrDie(store_->GetSummaries(id));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].phi.mean, 0.81);
  EXPECT_EQ(out[0].final_packing, "");  // results never carry packings
}

TEST_F(SqliteStoreTest, ANewSummaryReplacesThePackingWithIt) {
  const int64_t id = Create(MakeRun("h", 1));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  sim::PointSummary s;
  s.point = 0;
  s.final_packing = "first";
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  s.phi.mean = 0.8;
  s.final_packing = "second";
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  EXPECT_EQ(ValueOrDie(store_->GetPacking(id, 0)).data, "second");
  EXPECT_EQ(ValueOrDie(store_->GetSummaries(id))[0].phi.mean, 0.8);
}

TEST_F(SqliteStoreTest, PackingsAreOnlyFoundForTheirRunAndPoint) {
  const int64_t id = Create(MakeRun("h", 2));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  sim::PointSummary s;
  s.point = lease.token.task_index;
  s.final_packing = "xyz";
  TAPSIM_ASSERT_OK(store_->PutSummary(lease.token, s));
  EXPECT_EQ(ValueOrDie(store_->GetPacking(id, s.point)).data, "xyz");
  EXPECT_THAT(store_->GetPacking(id, s.point + 1).status(),
              StatusIsWithMessage(absl::StatusCode::kNotFound, "no packing of point"));
  EXPECT_THAT(store_->GetPacking(id + 1, s.point).status(),
              StatusIsWithMessage(absl::StatusCode::kNotFound, "not found"));
}

TEST_F(SqliteStoreTest, ListFiltersByModel) {
  NewRun b = MakeRun("hb");
  b.model = "B";
  const int64_t c_run = Create(MakeRun("hc"));
  const int64_t b_run = Create(b);
  RunFilter f;
  f.model = "B";
  EXPECT_THAT(Ids(ValueOrDie(store_->ListRuns(f, {}))), ElementsAre(b_run));
  f.model = "C";
  EXPECT_THAT(Ids(ValueOrDie(store_->ListRuns(f, {}))), ElementsAre(c_run));
  EXPECT_EQ(ValueOrDie(store_->GetRun(b_run)).model, "B");
}

TEST_F(SqliteStoreTest, SamplesAfterReturnsOnlyThePointsNewerTaps) {
  const int64_t id = Create(MakeRun("h", 1));
  Lease lease = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, MakeSamples(0, 1, 10)));
  TAPSIM_ASSERT_OK(store_->AppendSamples(lease.token, MakeSamples(1, 1, 5)));
  std::vector<sim::Sample> got = ValueOrDie(store_->SamplesAfter(id, 0, 7, 100));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].tap, 8);
  EXPECT_EQ(got[2].tap, 10);
  EXPECT_EQ(got[0].point, 0);
  EXPECT_EQ(ValueOrDie(store_->SamplesAfter(id, 0, 1, 2)).size(), 2u);
  EXPECT_TRUE(ValueOrDie(store_->SamplesAfter(id, 1, 5, 100)).empty());
  EXPECT_THAT(store_->SamplesAfter(id + 1, 0, 0, 10).status(), StatusIs(absl::StatusCode::kNotFound));
}

TEST_F(SqliteStoreTest, EventSeqIsMonotonicAndEventsAfterResumesWithoutGaps) {
  const int64_t a = Create(MakeRun("a", 2));
  const int64_t b = Create(MakeRun("b", 1));
  Lease l1 = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  TAPSIM_ASSERT_OK(store_->AppendSamples(l1.token, MakeSamples(0, 1, 5)));
  TAPSIM_ASSERT_OK(store_->CancelRun(b, clock_.Now()));
  TAPSIM_ASSERT_OK(store_->CompleteTask(l1.token, {}, clock_.Now()));

  // Everything, read in pages of 2, equals everything read at once.
  std::vector<Event> all = ValueOrDie(store_->EventsAfter(0, 0, 1000));
  ASSERT_GE(all.size(), 6u);
  for (size_t i = 1; i < all.size(); ++i) EXPECT_GT(all[i].seq, all[i - 1].seq);
  std::vector<int64_t> paged;
  int64_t after = 0;
  while (true) {
    std::vector<Event> page = ValueOrDie(store_->EventsAfter(0, after, 2));
    if (page.empty()) break;
    for (const Event& e : page) paged.push_back(e.seq);
    after = page.back().seq;
  }
  ASSERT_EQ(paged.size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(paged[i], all[i].seq);

  // Per run: only that run's events, and the snapshot's last_event_seq is
  // where a watcher resumes.
  std::vector<Event> of_a = ValueOrDie(store_->EventsAfter(a, 0, 1000));
  for (const Event& e : of_a) EXPECT_EQ(e.run_id, a);
  EXPECT_EQ(of_a.front().kind, EventKind::kRunCreated);
  std::set<EventKind> kinds;
  for (const Event& e : of_a) kinds.insert(e.kind);
  EXPECT_TRUE(kinds.count(EventKind::kTaskState));
  EXPECT_TRUE(kinds.count(EventKind::kSamples));
  RunRecord snap = ValueOrDie(store_->GetRun(a));
  EXPECT_EQ(snap.last_event_seq, of_a.back().seq);
  EXPECT_TRUE(ValueOrDie(store_->EventsAfter(a, snap.last_event_seq, 10)).empty());
  Lease l2 = *ValueOrDie(store_->LeaseTask(LeaseFor("w"), absl::Seconds(10), clock_.Now()));
  std::vector<Event> fresh = ValueOrDie(store_->EventsAfter(a, snap.last_event_seq, 10));
  ASSERT_EQ(fresh.size(), 1u);
  EXPECT_EQ(fresh[0].kind, EventKind::kTaskState);
  EXPECT_EQ(fresh[0].task_index, l2.token.task_index);
  EXPECT_THAT(store_->EventsAfter(a, 0, 0).status(), StatusIs(absl::StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace tapsim::store
