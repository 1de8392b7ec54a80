#include "client/output/watch_view.h"

#include "absl/strings/str_split.h"
#include "client/output/run_format.h"
#include "client/testing/fake_tapsim.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;
using ::testing::HasSubstr;
using testing::MakeRun;
using ::testing::Not;
using testing::ProgressEvent;
using testing::RunEvent;
using testing::SnapshotEvent;
using testing::SummaryEvent;

const absl::Time kT0 = absl::FromUnixSeconds(1767225600);

v1::WatchRunEvent At(v1::WatchRunEvent e, absl::Time t) {
  e.mutable_time()->set_seconds(absl::ToUnixSeconds(t));
  return e;
}

v1::WatchRunEvent WithHeartbeat(v1::WatchRunEvent e, absl::Time t) {
  e.mutable_progress()->mutable_last_heartbeat_time()->set_seconds(absl::ToUnixSeconds(t));
  return e;
}

TEST(WatchViewTest, MeasuresRatesFromProgressEvents) {
  WatchView view("runs/1");
  view.Apply(At(SnapshotEvent(1, MakeRun(1, v1::Run::RUNNING, 2), 2), kT0 - absl::Seconds(60)),
             kT0);
  view.Apply(At(ProgressEvent(2, 0, 10, 110), kT0), kT0);
  view.Apply(At(ProgressEvent(3, 0, 30, 110), kT0 + absl::Seconds(10)), kT0);
  // 20 taps in 10 s of event time (the snapshot is older than the window).
  EXPECT_DOUBLE_EQ(view.TaskRate("runs/1/tasks/0"), 2.0);
  // The server's own measurement wins.
  view.Apply(At(ProgressEvent(4, 1, 5, 110, 4.5), kT0 + absl::Seconds(10)), kT0);
  EXPECT_DOUBLE_EQ(view.TaskRate("runs/1/tasks/1"), 4.5);
  const WatchView::Totals t = view.ComputeTotals();
  EXPECT_EQ(t.done, 35);
  EXPECT_EQ(t.total, 220);
  EXPECT_EQ(t.running, 2);
  EXPECT_DOUBLE_EQ(t.rate, 6.5);
  // Not 185 taps at 6.5 taps/s: task 0 alone needs 80 more at 2 taps/s.
  EXPECT_DOUBLE_EQ(t.eta_seconds, 80 / 2.0);
  // Taps going back (resumed from a checkpoint) restart the measurement.
  view.Apply(At(ProgressEvent(5, 0, 20, 110), kT0 + absl::Seconds(11)), kT0);
  EXPECT_DOUBLE_EQ(view.TaskRate("runs/1/tasks/0"), 0);
}

TEST(WatchViewTest, FrameShowsBarsWorkersHeartbeatsAndThePhiTable) {
  WatchView view("runs/1");
  view.Apply(SnapshotEvent(1, MakeRun(1, v1::Run::RUNNING, 2), 2), kT0);
  view.Apply(WithHeartbeat(ProgressEvent(2, 1, 2, 4, 10), kT0), kT0);
  view.Apply(SummaryEvent(3, 0), kT0);
  const std::string frame = view.Frame(kT0 + absl::Milliseconds(1500), 200);
  EXPECT_THAT(frame, HasSubstr("runs/1  RUNNING  model C, 40 disks"));
  EXPECT_THAT(frame, HasSubstr("\"label, 1\""));
  EXPECT_THAT(frame, HasSubstr("[##########..........]   50%           2/4"));  // task 1
  EXPECT_THAT(frame, HasSubstr("node1:4121"));
  EXPECT_THAT(frame, HasSubstr("1.5s ago"));
  EXPECT_THAT(frame, HasSubstr("(queued)"));  // task 0
  EXPECT_THAT(frame, HasSubstr("1 of 2 points finished"));
  EXPECT_THAT(frame, HasSubstr("0.30000 +- 0.00003"));
  for (absl::string_view line : absl::StrSplit(frame, '\n')) EXPECT_LE(line.size(), 200u);
}

TEST(WatchViewTest, FrameFitsTheTerminal) {
  v1::Run run = MakeRun(1, v1::Run::RUNNING, 30);
  WatchView view("runs/1");
  view.Apply(SnapshotEvent(1, run, 30), kT0);
  for (int p = 0; p < 30; ++p) view.Apply(SummaryEvent(2 + p, p), kT0);
  view.SetNotice("reconnecting");
  const std::string frame = view.Frame(kT0, 60, 12);
  const std::vector<std::string> lines = absl::StrSplit(frame, '\n', absl::SkipEmpty());
  EXPECT_LE(lines.size(), 12u);
  EXPECT_EQ(lines.back(), "reconnecting");
  EXPECT_THAT(frame, HasSubstr("earlier points"));
  EXPECT_THAT(frame, HasSubstr("more tasks"));
  for (const std::string& line : lines) EXPECT_LE(line.size(), 60u);
}

TEST(WatchViewTest, LogLinesForChangesAndPeriodicProgress) {
  WatchView view("runs/1");
  view.Apply(SnapshotEvent(1, MakeRun(1, v1::Run::RUNNING, 2), 2), kT0);
  view.Apply(ProgressEvent(2, 0, 1, 4, 2), kT0);
  std::vector<std::string> lines = view.TakeLogLines(kT0, absl::Seconds(5));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_THAT(lines[0], HasSubstr("RUNNING; 0 of 2 points finished; 0/8 taps"));
  EXPECT_THAT(lines[1], HasSubstr("task 0 (point epsilon 0.5): LEASED by node1:4121"));
  view.Apply(ProgressEvent(3, 0, 2, 4, 2), kT0);
  EXPECT_TRUE(view.TakeLogLines(kT0 + absl::Seconds(1), absl::Seconds(5)).empty());
  lines = view.TakeLogLines(kT0 + absl::Seconds(6), absl::Seconds(5));
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_THAT(lines[0], HasSubstr("runs/1: 2/8 taps (25.0%), 2 taps/s, ETA 3s"));
  // Nothing done since: no line.
  EXPECT_TRUE(view.TakeLogLines(kT0 + absl::Seconds(12), absl::Seconds(5)).empty());
  EXPECT_THAT(view.Frame(kT0), Not(HasSubstr("\x1b")));
}

// Two tasks side by side: the fast one is nearly done, the slow one is not.
// The run ends with the slow one, not when the summed rate says.
TEST(WatchViewTest, EtaIsThatOfTheSlowestUnfinishedTask) {
  WatchView view("runs/1");
  view.Apply(SnapshotEvent(1, MakeRun(1, v1::Run::RUNNING, 2), 2), kT0);
  view.Apply(ProgressEvent(2, 0, 90, 100, 10), kT0);  // 10 left at 10 taps/s: 1 s
  view.Apply(ProgressEvent(3, 1, 20, 100, 1), kT0);   // 80 left at 1 tap/s: 80 s
  const WatchView::Totals t = view.ComputeTotals();
  EXPECT_DOUBLE_EQ(t.rate, 11);
  EXPECT_DOUBLE_EQ(t.eta_seconds, 80);  // not 90 / 11 = 8.2 s
  EXPECT_THAT(view.Frame(kT0, 200), HasSubstr("ETA 1m20s"));
}

// `tapsim run` prints the table after the run: its last frame has none.
TEST(WatchViewTest, FinalFrameLeavesTheTableToTheCallerAndCountsInWords) {
  WatchView view("runs/1");
  view.Apply(SnapshotEvent(1, MakeRun(1, v1::Run::RUNNING, 1), 1), kT0);
  view.Apply(SummaryEvent(2, 0), kT0);
  EXPECT_THAT(view.Frame(kT0, 200), HasSubstr("1 of 1 point finished"));
  view.Apply(RunEvent(3, MakeRun(1, v1::Run::RUNNING, 1), v1::Run::SUCCEEDED), kT0);
  EXPECT_THAT(view.Frame(kT0, 200), HasSubstr("0.30000 +- 0.00003"));
  view.set_points_when_final(false);
  const std::string frame = view.Frame(kT0, 200);
  EXPECT_THAT(frame, HasSubstr("SUCCEEDED"));
  EXPECT_THAT(frame, Not(HasSubstr("+-")));
  EXPECT_THAT(frame, Not(HasSubstr("points finished")));
  EXPECT_EQ(Count(1, "point"), "1 point");
  EXPECT_EQ(Count(2, "point"), "2 points");
  EXPECT_EQ(Count(0, "sample"), "0 samples");
}

TEST(WatchViewTest, BarFillsByFraction) {
  EXPECT_EQ(Bar(0, 4), "[....]");
  EXPECT_EQ(Bar(0.5, 4), "[##..]");
  EXPECT_EQ(Bar(2, 4), "[####]");
}

}  // namespace
}  // namespace tapsim::client
