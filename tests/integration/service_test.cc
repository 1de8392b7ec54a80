// End to end: a real tapsim-server on 127.0.0.1 (an OS-chosen port, a
// temporary database), real tapsim-worker processes and the real tapsim CLI.
// Every process is stopped by its pid.
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "client/packing_file.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "report/results_format.h"
#include "sim/sweep/task_run.h"
#include "tests/testing/db_query.h"
#include "tests/testing/service_harness.h"
#include "tests/testing/subprocess.h"

namespace tapsim {
namespace {

using ::tapsim::testing::ProcessResult;
using ::tapsim::testing::Query;
using ::testing::HasSubstr;

// A 4-point model-C sweep, a few seconds of work in all (with average 40).
::tapsim::testing::DiskSweep FourPoints(int average = 40, int seed = 11) {
  return {.eps = {0.5, 1, 1.5, 2}, .average = average, .seed = seed};
}

class ServiceTest : public ::tapsim::testing::ServiceHarness {
 protected:
  ServiceTest() : ServiceHarness({.server_flags = {"--lease-ttl", "3"}}) {}
};

// The final packing of one point of the sweep run by sim directly.
std::string DirectPacking(int point) {
  const sim::SweepSpec spec = FourPoints().Spec();
  std::string packing;
  EXPECT_TRUE(sim::RunTask(spec, point,
                           {{}, [&](const sim::PointSummary& p) { packing = p.final_packing; }})
                  .ok());
  return packing;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_F(ServiceTest, SweepThroughServerAndTwoWorkersMatchesTheDirectRunner) {
  StartServer();
  StartWorker("w1");
  StartWorker("w2");
  // Both workers long-poll before the submit, so both get work.
  absl::SleepFor(absl::Seconds(1));
  const std::string run = Submit(FourPoints(), {"--label", "e2e", "--tag", "ci"});
  WatchToTheEnd(run);

  ProcessResult summary = Cli({"results", run, "--format", "csv"});
  ASSERT_EQ(summary.exit_code, 0) << summary.err;
  std::vector<std::string> rows = absl::StrSplit(summary.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(rows.size(), 5u) << summary.out;
  EXPECT_TRUE(absl::StartsWith(rows[0], report::kSummaryCsvHeader)) << rows[0];
  for (int p = 0; p < 4; ++p) {
    std::vector<std::string> cols = absl::StrSplit(rows[p + 1], ',');
    EXPECT_EQ(cols[0], std::to_string(p));
    EXPECT_EQ(cols[14], "20") << "samples of point " << p;  // average 40, every 2
  }

  ProcessResult samples = Cli({"results", run, "--samples", "--format", "csv"});
  ASSERT_EQ(samples.exit_code, 0) << samples.err;
  EXPECT_EQ(samples.out, ::tapsim::testing::ReferenceSamplesCsv(FourPoints().Spec()))
      << "service and sweep runner differ";

  ProcessResult json = Cli({"results", run, "--format", "json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  google::protobuf::Struct parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json.out, &parsed).ok()) << json.out;
  const auto& points = parsed.fields().at("points").list_value().values();
  ASSERT_EQ(points.size(), 4);
  EXPECT_THAT(json.out, ::testing::Not(HasSubstr("Lattice")));  // results carry no packings

  // Each point's final packing, as the worker sent it with the summary: the
  // bytes sim's own runner makes, readable as a packing of the 40 disks.
  const std::string xyz = dir_ + "/point-1.xyz";
  ProcessResult packing = Cli({"packing", run, "--point", "1", "-o", xyz});
  ASSERT_EQ(packing.exit_code, 0) << packing.out << packing.err;
  EXPECT_EQ(ReadText(xyz), DirectPacking(1));
  absl::StatusOr<client::Packing> read = client::ReadPacking(xyz);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->pos.size(), 40u);
  EXPECT_EQ(read->dim, 2);
  EXPECT_EQ(read->lattice_width, 6.0);
  ProcessResult arches =
      ::tapsim::testing::RunProcess({TAPSIM_BINARY, "arches", xyz, "--format", "csv"}, 60);
  EXPECT_EQ(arches.exit_code, 0) << arches.err;
  EXPECT_THAT(arches.out, HasSubstr("\n40,"));
  ProcessResult all = Cli({"packing", run, "--dir", dir_ + "/beds"});
  ASSERT_EQ(all.exit_code, 0) << all.out << all.err;
  for (int p = 0; p < 4; ++p) {
    EXPECT_THAT(all.out, HasSubstr(absl::StrCat(dir_, "/beds/point-", p, ".xyz\n")));
    EXPECT_TRUE(absl::StartsWith(ReadText(absl::StrCat(dir_, "/beds/point-", p, ".xyz")),
                                 absl::StrCat("40\nLattice=\"6 0 0 0 1 0 0 0 ")));
  }
  EXPECT_EQ(Cli({"packing", run, "--point", "4"}).exit_code, 2);  // no such point

  StopWorkers();
  StopServer();
  // The database agrees: 20 samples per point, each once; both workers leased.
  EXPECT_THAT(SampleCounts(), ::testing::ElementsAre("0|20|20", "1|20|20", "2|20|20", "3|20|20"));
  const std::vector<std::string> phis = Query(db_, "SELECT phi_mean FROM summaries ORDER BY point");
  ASSERT_EQ(phis.size(), 4u);
  for (int p = 0; p < 4; ++p) {
    const double json_phi = points[p].struct_value().fields().at("phi").number_value();
    double db_phi = 0;
    ASSERT_TRUE(absl::SimpleAtod(phis[p], &db_phi));
    // SQLite prints 15 significant digits; JSON holds the double exactly.
    EXPECT_NEAR(json_phi, db_phi, 1e-13) << "point " << p;
  }
  std::vector<std::string> leases =
      Query(db_, "SELECT DISTINCT substr(payload, instr(payload, 'worker=') + 7) FROM events "
                 "WHERE kind = 3 AND payload LIKE 'state=LEASED%' ORDER BY 1");
  EXPECT_EQ(leases.size(), 2u) << absl::StrJoin(leases, ", ");
  EXPECT_THAT(Query(db_, "SELECT state, label FROM runs"), ::testing::ElementsAre("3|e2e"));
  EXPECT_THAT(Query(db_, "SELECT point, format, substr(data, 1, 3) FROM packings ORDER BY point"),
              ::testing::ElementsAre("0|extxyz|40\n", "1|extxyz|40\n", "2|extxyz|40\n",
                                     "3|extxyz|40\n"));
  // One summary event per point, though each summary arrived twice.
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM events WHERE kind = 7"),
              ::testing::ElementsAre("4"));
}

TEST_F(ServiceTest, BadSpecIsRefusedWithTheFieldNamedAndNothingStored) {
  StartServer();
  ProcessResult r = Cli({"submit", "--model", "C", "--particles", "0", "--eps", "1"});
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("particles"));
  ProcessResult list = Cli({"list", "--format", "csv"});
  EXPECT_EQ(list.exit_code, 0) << list.err;
  StopServer();
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM runs"), ::testing::ElementsAre("0"));
}

TEST_F(ServiceTest, CancelStopsARunningSweepWithinTwoSeconds) {
  StartServer();
  StartWorker("w1");
  // Long enough to be running when cancelled: 4 points of 2000 taps.
  const std::string run = Submit(FourPoints(2000, 12));
  for (int i = 0; i < 100; ++i) {
    ProcessResult s = Cli({"status", run, "--format", "json"});
    if (s.out.find("RUNNING") != std::string::npos) break;
    absl::SleepFor(absl::Milliseconds(100));
  }
  absl::SleepFor(absl::Milliseconds(500));
  ProcessResult cancel = Cli({"cancel", run});
  EXPECT_EQ(cancel.exit_code, 0) << cancel.out << cancel.err;
  const absl::Time cancelled = absl::Now();
  ProcessResult watch = Cli({"watch", run});
  EXPECT_EQ(watch.exit_code, 1) << "a cancelled run's watch fails: " << watch.out << watch.err;
  // The worker hears it at its next heartbeat and stops after the current tap.
  std::string task_states;
  while (absl::Now() - cancelled < absl::Seconds(2)) {
    task_states = absl::StrJoin(Query(db_, "SELECT state FROM tasks ORDER BY task_index"), ",");
    if (task_states == "5,5,5,5") break;
    absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_EQ(task_states, "5,5,5,5") << "tasks not all CANCELLED 2 s after the cancel";
  ProcessResult again = Cli({"cancel", run});
  EXPECT_EQ(again.exit_code, 1) << "cancelling a finished run is refused";
  StopWorkers();
  StopServer();
}

// A run cancelled before any worker took it is retried and then runs to the
// end: every point, every sample, the same bytes as sim's own runner.
TEST_F(ServiceTest, RetryOfACancelledRunCompletesIt) {
  StartServer();
  const std::string run = Submit(FourPoints());
  ProcessResult cancel = Cli({"cancel", run});
  ASSERT_EQ(cancel.exit_code, 0) << cancel.out << cancel.err;
  EXPECT_THAT(cancel.out, HasSubstr(": CANCELLED"));
  ProcessResult retry = Cli({"retry", run});
  ASSERT_EQ(retry.exit_code, 0) << retry.out << retry.err;
  EXPECT_EQ(retry.out, absl::StrCat(run, ": QUEUED (0/200 taps done)\n"));
  ProcessResult again = Cli({"retry", run});
  EXPECT_EQ(again.exit_code, 1) << "a queued run cannot be retried: " << again.out;
  EXPECT_THAT(again.err, HasSubstr("only a FAILED or CANCELLED run can be retried"));
  EXPECT_EQ(Cli({"retry", "runs/999"}).exit_code, 1);  // not found

  StartWorker("w1");
  WatchToTheEnd(run);
  ProcessResult samples = Cli({"results", run, "--samples", "--format", "csv"});
  ASSERT_EQ(samples.exit_code, 0) << samples.err;
  EXPECT_EQ(samples.out, ::tapsim::testing::ReferenceSamplesCsv(FourPoints().Spec()));
  ProcessResult done = Cli({"retry", run});
  EXPECT_EQ(done.exit_code, 1) << "a succeeded run cannot be retried";
  StopWorkers();
  StopServer();
  EXPECT_THAT(Query(db_, "SELECT state FROM runs"), ::testing::ElementsAre("3"));
  EXPECT_THAT(SampleCounts(), ::testing::ElementsAre("0|20|20", "1|20|20", "2|20|20", "3|20|20"));
}

TEST_F(ServiceTest, GracefulServerRestartLosesNothing) {
  StartServer();
  StartWorker("w1");
  StartWorker("w2");
  const std::string run = Submit(FourPoints(400));
  for (int i = 0; i < 200; ++i) {
    if (!Query(db_, "SELECT 1 FROM samples LIMIT 1").empty()) break;
    absl::SleepFor(absl::Milliseconds(50));
  }
  StopServer();
  StartServer();  // same port, same database; the workers reconnect
  ProcessResult watch = Cli({"watch", run}, 300);
  EXPECT_EQ(watch.exit_code, 0) << watch.out << watch.err;
  StopWorkers();
  StopServer();
  EXPECT_THAT(Query(db_, "SELECT point, COUNT(*) FROM samples GROUP BY point"),
              ::testing::ElementsAre("0|200", "1|200", "2|200", "3|200"));
  EXPECT_THAT(Query(db_, "SELECT state FROM runs"), ::testing::ElementsAre("3"));
}

}  // namespace
}  // namespace tapsim
