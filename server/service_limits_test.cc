// Issue 15, "limits with clear errors", in the service core: the size limits
// of a run (run_limits.h) at Submit and at the API's SubmitSweep, the text a
// client sends beside the physics, the owner names stored, the per-user
// limit on unfinished runs, the cap on open watches (watch_slots.h), the
// paged watch snapshot, and the cost of a run at the points limit.
#include <algorithm>
#include <atomic>
#include <functional>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/api.h"
#include "server/run_limits.h"
#include "server/service_core.h"
#include "server/store/sqlite_store.h"
#include "server/store/testing/store_test_util.h"
#include "server/watch_slots.h"
#include "sim/sweep/presets.h"
#include "sim/sweep/task_run.h"
#include "wire/spec_convert.h"

namespace tapsim::server {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

wire::SubmittedSpec MakeSpec(int points, int particles = 20, int equilibrate = 2, int average = 3) {
  wire::SubmittedSpec s;
  s.spec.model = sim::ModelKind::kC;
  s.spec.container.dim = 2;
  s.spec.container.width = 5;
  s.spec.container.boundary = sim::Boundary::kWalls;
  s.spec.particles = particles;
  for (int i = 0; i < points; ++i) s.spec.intensities.push_back(0.5 + 0.001 * i);
  s.spec.equilibrate = equilibrate;
  s.spec.average = average;
  s.spec.seed = 7;
  return s;
}

std::string Message(const absl::Status& st) { return std::string(st.message()); }

// --- RunLimits ---------------------------------------------------------------

// Every built-in preset at the paper's size (Table I) passes the default
// limits, and so does a denser sweep of the paper's range (30 points).
TEST(RunLimitsTest, EveryPresetAtPaperSizeIsAccepted) {
  ASSERT_EQ(sim::PresetNames().size(), 5u);
  for (const std::string& name : sim::PresetNames()) {
    SCOPED_TRACE(name);
    absl::StatusOr<sim::SweepSpec> spec = sim::Preset(name);
    ASSERT_TRUE(spec.ok()) << spec.status();
    ASSERT_TRUE(sim::Validate(*spec).ok());
    EXPECT_TRUE(CheckRunLimits(*spec, RunLimits{}).ok()) << CheckRunLimits(*spec, RunLimits{});
    sim::SweepSpec dense = *spec;
    dense.intensities.clear();
    for (int i = 1; i <= 30; ++i) dense.intensities.push_back(spec->intensities.back() * i / 30);
    EXPECT_TRUE(CheckRunLimits(dense, RunLimits{}).ok()) << CheckRunLimits(dense, RunLimits{});
  }
}

TEST(RunLimitsTest, EachLimitNamesTheFieldTheValueAndTheLimit) {
  const RunLimits limits;
  const absl::Status points = CheckRunLimits(MakeSpec(10001).spec, limits);
  EXPECT_EQ(points.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(Message(points), AllOf(HasSubstr("intensities: 10001 points"),
                                     HasSubstr("at most 10000"), HasSubstr("--max-points")));

  const absl::Status particles = CheckRunLimits(MakeSpec(1, 100001).spec, limits);
  EXPECT_EQ(particles.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(Message(particles), AllOf(HasSubstr("particles: 100001"), HasSubstr("at most 100000"),
                                        HasSubstr("--max-particles")));

  // The spec of the issue: average = 1e8 (sim::Validate's ceiling lets it in).
  const sim::SweepSpec huge = MakeSpec(1, 20, 100, 100000000).spec;
  ASSERT_TRUE(sim::Validate(huge).ok());
  const absl::Status taps = CheckRunLimits(huge, limits);
  EXPECT_EQ(taps.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(Message(taps), AllOf(HasSubstr("average: equilibrate + average = 100 + 100000000"),
                                   HasSubstr("100000100 taps per point"),
                                   HasSubstr("at most 1000000"), HasSubstr("--max-taps")));

  // Each factor within its own limit, the product not: 1e5 x 1e6 x 10.
  const absl::Status work = CheckRunLimits(MakeSpec(10, 100000, 0, 1000000).spec, limits);
  EXPECT_EQ(work.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(Message(work), AllOf(HasSubstr("spec: particles x taps per point x points = "
                                             "100000 x 1000000 x 10"),
                                   HasSubstr("at most 100000000000"), HasSubstr("--max-work")));
  // Just at every limit: accepted.
  EXPECT_TRUE(CheckRunLimits(MakeSpec(10000, 10, 0, 1000000).spec, limits).ok());
  EXPECT_TRUE(CheckRunLimits(MakeSpec(1, 100000, 0, 1000000).spec, limits).ok());
}

TEST(RunLimitsTest, ZeroLiftsALimitAndSmallerLimitsBite) {
  EXPECT_TRUE(CheckRunLimits(MakeSpec(1, 20, 100, 100000000).spec, RunLimits::None()).ok());
  EXPECT_TRUE(CheckRunLimits(MakeSpec(20000).spec, RunLimits::None()).ok());
  RunLimits small;
  small.max_points = 3;
  EXPECT_TRUE(CheckRunLimits(MakeSpec(3).spec, small).ok());
  EXPECT_THAT(Message(CheckRunLimits(MakeSpec(4).spec, small)), HasSubstr("at most 3 per run"));
  small = RunLimits::None();
  small.max_work = 1000;
  EXPECT_TRUE(CheckRunLimits(MakeSpec(2, 100, 2, 3).spec, small).ok());  // 100 x 5 x 2
  EXPECT_THAT(Message(CheckRunLimits(MakeSpec(3, 100, 2, 3).spec, small)),
              HasSubstr("100 x 5 x 3 = 1500"));
}

// --- ServiceCore and the API -------------------------------------------------

class ServiceLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override { Start(ServiceOptions{}); }
  void Start(ServiceOptions opt) {
    opt.code_version = "test";
    core_.reset();
    core_ = std::make_unique<ServiceCore>(std::move(*store::SqliteStore::Open(":memory:")), opt);
  }
  size_t StoredRuns() {
    auto page = core_->ListRuns("", store::PageRequest{store::kMaxRunPageSize, ""});
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? page->runs.size() : 0;
  }
  absl::StatusOr<v1::SubmitSweepResponse> ApiSubmit(const tapsim::v1::SweepSpec& spec,
                                                    const std::string& user = "ada") {
    v1::SubmitSweepRequest req;
    *req.mutable_spec() = spec;
    return api::SubmitSweep(*core_, req, Principal{user, Role::kSubmitter});
  }

  std::unique_ptr<ServiceCore> core_;
};

TEST_F(ServiceLimitsTest, EveryPresetAtPaperSizeIsAcceptedBySubmitSweep) {
  for (const std::string& name : sim::PresetNames()) {
    SCOPED_TRACE(name);
    sim::SweepSpec spec = *sim::Preset(name);
    auto r = ApiSubmit(wire::ToProto(spec));
    EXPECT_TRUE(r.ok()) << r.status();
  }
  EXPECT_EQ(StoredRuns(), sim::PresetNames().size());
}

TEST_F(ServiceLimitsTest, ARunPastALimitIsRefusedAndNothingIsStored) {
  auto points = ApiSubmit(wire::ToProto(MakeSpec(10001)));
  EXPECT_EQ(points.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(Message(points.status()), HasSubstr("--max-points"));
  auto taps = core_->Submit({MakeSpec(1, 20, 100, 100000000), "ada", "", false});
  EXPECT_EQ(taps.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(Message(taps.status()), HasSubstr("--max-taps"));
  EXPECT_EQ(StoredRuns(), 0u);

  ServiceOptions opt;
  opt.limits.max_particles = 10;
  Start(opt);
  auto particles = core_->Submit({MakeSpec(1, 11), "ada", "", false});
  EXPECT_THAT(Message(particles.status()),
              HasSubstr("particles: 11; this server takes at most 10"));
  EXPECT_TRUE(core_->Submit({MakeSpec(1, 10), "ada", "", false}).ok());
  EXPECT_EQ(StoredRuns(), 1u);
}

// Label, tags and preset from a client: valid UTF-8, no control characters.
// Each refused spec stores nothing, and listing keeps working.
TEST_F(ServiceLimitsTest, LabelsTagsAndPresetsMustBePrintableUtf8) {
  struct Case {
    const char* what;
    std::function<void(v1::SweepSpec&)> set;
    const char* field;
  };
  const std::string cut = std::string(255, 'a') + std::string("\xc3\xa9").substr(0, 1);
  const std::vector<Case> cases = {
      {"invalid UTF-8 label", [](v1::SweepSpec& s) { s.set_label("run \xff\xfe"); }, "label: "},
      {"label cut mid-character", [&](v1::SweepSpec& s) { s.set_label(cut); }, "label: "},
      {"OSC 52 label", [](v1::SweepSpec& s) { s.set_label("ok\x1b]52;c;SGVsbG8=\x07"); },
       "label: "},
      {"newline in label", [](v1::SweepSpec& s) { s.set_label("a\nb"); }, "label: "},
      {"C1 control in label",
       [](v1::SweepSpec& s) {
         s.set_label(
             "a\xc2\x9b"
             "31m");
       },
       "label: "},
      {"escape in tag", [](v1::SweepSpec& s) { s.add_tags("t\x1b[2J"); }, "tags: "},
      {"invalid UTF-8 tag", [](v1::SweepSpec& s) { s.add_tags("t\xc3"); }, "tags: "},
      {"escape in preset", [](v1::SweepSpec& s) { s.set_preset("paper-A\x1b]0;x\x07"); },
       "preset: "},
      {"long preset", [](v1::SweepSpec& s) { s.set_preset(std::string(65, 'p')); }, "preset: "},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    v1::SweepSpec spec = wire::ToProto(MakeSpec(1));
    c.set(spec);
    auto r = ApiSubmit(spec);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
    EXPECT_THAT(Message(r.status()), HasSubstr(c.field));
  }
  EXPECT_EQ(StoredRuns(), 0u);
  // Printable text beyond ASCII is welcome.
  v1::SweepSpec fine = wire::ToProto(MakeSpec(1));
  fine.set_label(std::string(254, 'a') + "\xc3\xa9");  // 256 bytes, whole characters
  fine.add_tags("r\xc3\xa9sum\xc3\xa9");
  fine.set_preset("paper-C2");
  auto ok = ApiSubmit(fine);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->run().label(), fine.label());
  v1::ListRunsRequest list;
  auto listed = api::ListRuns(*core_, list, Principal{"vera", Role::kViewer});
  ASSERT_TRUE(listed.ok()) << listed.status();
  EXPECT_EQ(listed->runs_size(), 1);
}

TEST_F(ServiceLimitsTest, EveryStoredOwnerIsAUserName) {
  for (const std::string& bad : {std::string("ev\xff"), std::string("a b"),
                                 std::string("x\x1b]52;c;e\x07"), std::string(65, 'u')}) {
    auto r = core_->Submit({MakeSpec(1), bad, "", false});
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
    EXPECT_THAT(Message(r.status()), HasSubstr("owner: not a user name"));
  }
  EXPECT_EQ(StoredRuns(), 0u);
  auto anonymous = core_->Submit({MakeSpec(1), "", "", false});
  ASSERT_TRUE(anonymous.ok()) << anonymous.status();
  EXPECT_EQ(anonymous->run.owner, "anonymous");
  auto request = core_->Submit({MakeSpec(2), "ada", "id\x1b", false});
  EXPECT_THAT(Message(request.status()), HasSubstr("request_id: control character"));
}

TEST_F(ServiceLimitsTest, QueuedRunsPerOwnerAreCappedAdminsIncluded) {
  ServiceOptions opt;
  opt.max_queued_runs = 2;
  Start(opt);
  const Principal admin{"ada", Role::kAdmin};
  auto submit = [&](int points, const Principal& who, const std::string& request_id = "") {
    v1::SubmitSweepRequest req;
    *req.mutable_spec() = wire::ToProto(MakeSpec(points));
    req.set_request_id(request_id);
    return api::SubmitSweep(*core_, req, who);
  };
  ASSERT_TRUE(submit(1, admin, "first").ok());
  ASSERT_TRUE(submit(2, admin).ok());
  auto third = submit(3, admin);
  EXPECT_EQ(third.status().code(), absl::StatusCode::kResourceExhausted) << third.status();
  EXPECT_THAT(Message(third.status()), AllOf(HasSubstr("ada already has 2 runs queued or running"),
                                             HasSubstr("--max-queued-runs 2")));
  // A retried submit is still answered with its run.
  auto retried = submit(1, admin, "first");
  ASSERT_TRUE(retried.ok()) << retried.status();
  EXPECT_TRUE(retried->existing());
  // Another user has places of their own; a finished run frees one.
  EXPECT_TRUE(submit(3, Principal{"sam", Role::kSubmitter}).ok());
  ASSERT_TRUE(api::CancelRun(*core_, retried->run().name(), admin).ok());
  auto after = submit(4, admin);  // (3 points is sam's spec now: that run would come back)
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_FALSE(after->existing());
  EXPECT_EQ(StoredRuns(), 4u);
}

// The first snapshot of a run with many tasks carries the first page; the
// rest follow as progress updates of the same seq, each task exactly once.
TEST_F(ServiceLimitsTest, TheWatchSnapshotIsPaged) {
  auto run = core_->Submit({MakeSpec(2500), "ada", "", false});
  ASSERT_TRUE(run.ok()) << run.status();
  auto watch = core_->Watch(run->run.id, 0, false);
  ASSERT_TRUE(watch.ok());
  auto updates = (*watch)->Next(absl::Now() + absl::Seconds(1));
  ASSERT_TRUE(updates.ok()) << updates.status();
  ASSERT_FALSE(updates->empty());
  const WatchUpdate& snap = updates->front();
  ASSERT_EQ(snap.kind, WatchUpdate::Kind::kSnapshot);
  EXPECT_EQ(snap.snapshot.tasks.size(), 1000u);
  std::set<int> tasks;
  for (const TaskProgressInfo& t : snap.snapshot.tasks) tasks.insert(t.task.task_index);
  for (size_t i = 1; i < updates->size(); ++i) {
    const WatchUpdate& u = (*updates)[i];
    EXPECT_EQ(u.kind, WatchUpdate::Kind::kProgress);
    EXPECT_EQ(u.seq, snap.seq);
    EXPECT_TRUE(tasks.insert(u.progress.task.task_index).second) << u.progress.task.task_index;
  }
  EXPECT_EQ(updates->size(), 1u + 1500u);
  EXPECT_EQ(tasks.size(), 2500u);
  EXPECT_EQ(*tasks.begin(), 0);
  EXPECT_EQ(*tasks.rbegin(), 2499);
}

TEST_F(ServiceLimitsTest, TheWatchSnapshotPagesSummariesToo) {
  const wire::SubmittedSpec spec = MakeSpec(250);
  auto run = core_->Submit({spec, "ada", "", false});
  ASSERT_TRUE(run.ok()) << run.status();
  for (int i = 0; i < 250; ++i) {
    // One identity each: an identity holds at most 16 leases.
    auto g = core_->LeaseTask(absl::StrCat("w", i), absl::StrCat("w", i), absl::Milliseconds(100));
    ASSERT_TRUE(g.ok() && g->has_value());
    // The server keeps only summaries of stored samples: an honest point's
    // samples (taps 3 to 5 of equilibrate 2 + average 3) and their summary.
    const int point = (*g)->points.front();
    std::vector<sim::Sample> samples;
    for (int64_t tap = 3; tap <= 5; ++tap) {
      sim::Sample x;
      x.point = point;
      x.tap = tap;
      x.epsilon = spec.spec.intensities[point];
      x.expansion = 1 + x.epsilon;
      x.phi = 0.8;
      x.phi_half = 0.79;
      x.bed_height = 6.5;
      x.cm_height = 3.25;
      x.arches = x.mean_arch_size = x.in_arches = std::numeric_limits<double>::quiet_NaN();
      samples.push_back(x);
    }
    ASSERT_TRUE(core_->AppendSamples((*g)->lease.token, samples).ok());
    const absl::Status finished = core_->FinishPoint(
        (*g)->lease.token, sim::Summarize(spec.spec, point, samples));
    ASSERT_TRUE(finished.ok()) << finished;
  }
  auto watch = core_->Watch(run->run.id, 0, false);
  ASSERT_TRUE(watch.ok());
  auto updates = (*watch)->Next(absl::Now() + absl::Seconds(1));
  ASSERT_TRUE(updates.ok()) << updates.status();
  ASSERT_EQ(updates->front().kind, WatchUpdate::Kind::kSnapshot);
  EXPECT_EQ(updates->front().snapshot.summaries.size(), 200u);
  std::set<int> points;
  for (const sim::PointSummary& s : updates->front().snapshot.summaries) points.insert(s.point);
  for (size_t i = 1; i < updates->size(); ++i) {
    ASSERT_EQ((*updates)[i].kind, WatchUpdate::Kind::kSummary);
    EXPECT_TRUE(points.insert((*updates)[i].summary.point).second);
  }
  EXPECT_EQ(points.size(), 250u);
}

// Issue 15: "large runs are created without stalling other calls". A run at
// the points limit (10000 tasks) is created in one transaction; a GetRun of
// another run meanwhile waits at most about that long. The times go to the
// test's log (the helper's report quotes them).
TEST(ServiceLimitsTimingTest, ARunAtThePointsLimitDoesNotStallOtherCalls) {
  store::testing::TempDbPath db;
  ServiceOptions opt;
  opt.code_version = "test";
  ServiceCore core(std::move(*store::SqliteStore::Open(db.path())), opt);
  auto small = core.Submit({MakeSpec(1), "ada", "", false});
  ASSERT_TRUE(small.ok());
  std::atomic<bool> stop{false};
  std::atomic<int64_t> worst_us{0}, reads{0};
  std::thread reader([&] {
    while (!stop.load()) {
      const absl::Time t0 = absl::Now();
      EXPECT_TRUE(core.GetRun(small->run.id).ok());
      const int64_t us = absl::ToInt64Microseconds(absl::Now() - t0);
      if (us > worst_us.load()) worst_us = us;
      ++reads;
    }
  });
  absl::SleepFor(absl::Milliseconds(50));
  const absl::Time t0 = absl::Now();
  auto big = core.Submit({MakeSpec(10000), "ada", "", false});
  const absl::Duration submit = absl::Now() - t0;
  absl::SleepFor(absl::Milliseconds(50));
  stop = true;
  reader.join();
  ASSERT_TRUE(big.ok()) << big.status();
  EXPECT_EQ(big->run.tasks_total, 10000);
  std::cout << "[timing] submit of 10000 points: " << absl::FormatDuration(submit)
            << "; worst concurrent GetRun: " << worst_us.load() / 1000.0 << " ms over "
            << reads.load() << " reads\n";
  // Loose bounds (a shared machine): the point is seconds, not milliseconds.
  EXPECT_LT(submit, absl::Seconds(5));
  EXPECT_LT(worst_us.load(), 2000000);
}

// --- WatchSlots --------------------------------------------------------------

TEST(WatchSlotsTest, RefusesPastTheCapAndGivesPlacesBack) {
  WatchSlots slots(2);
  auto a = slots.Acquire("--max-x");
  auto b = slots.Acquire("--max-x");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(slots.open(), 2);
  auto c = slots.Acquire("--max-x");
  EXPECT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(Message(c.status()),
              AllOf(HasSubstr("2 watch streams are open"), HasSubstr("--max-x 2")));
  {
    WatchSlots::Slot moved = std::move(*a);
    EXPECT_EQ(slots.open(), 2);
  }
  EXPECT_EQ(slots.open(), 1);
  EXPECT_TRUE(slots.Acquire("--max-x").ok());  // taken and given back at once
  EXPECT_EQ(slots.open(), 1);
}

TEST(WatchSlotsTest, ZeroIsNoCap) {
  WatchSlots slots(0);
  std::vector<WatchSlots::Slot> held;
  for (int i = 0; i < 100; ++i) {
    auto s = slots.Acquire("--max-x");
    ASSERT_TRUE(s.ok());
    held.push_back(std::move(*s));
  }
  EXPECT_EQ(slots.open(), 100);
  held.clear();
  EXPECT_EQ(slots.open(), 0);
}

}  // namespace
}  // namespace tapsim::server
