// End to end: a real tapsim-server on 127.0.0.1 (an OS-chosen port, a
// temporary database), real tapsim-worker processes and the real tapsim CLI.
// Every process is stopped by its pid.
#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "client/packing_file.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "proto/tapsim/v1/worker_queue.grpc.pb.h"
#include "report/results_format.h"
#include "sim/sweep/task_run.h"
#include "tests/testing/db_query.h"
#include "tests/testing/service_harness.h"
#include "tests/testing/subprocess.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim {
namespace {

namespace v1 = ::tapsim::v1;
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

// --- Issue 15: workers are trusted only for what they leased ---------------

// A deadline for each call of the test's own worker-queue client.
std::unique_ptr<grpc::ClientContext> CallContext() {
  auto c = std::make_unique<grpc::ClientContext>();
  c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return c;
}

// One task-stream message under `lease` with `secret`; the stream's end.
grpc::Status SendOnStream(v1::WorkerQueue::Stub& queue, const v1::Lease& lease,
                          const std::string& secret, v1::TaskStreamRequest req) {
  req.set_task(lease.task());
  req.set_attempt(lease.attempt());
  req.set_lease_secret(secret);
  req.set_message_id(1);
  auto ctx = CallContext();
  auto stream = queue.TaskStream(ctx.get());
  stream->Write(req);
  stream->WritesDone();
  v1::TaskStreamResponse resp;
  while (stream->Read(&resp)) {
  }
  return stream->Finish();
}

// A sample of FourPoints at `tap` of `point`, in range (model C sets
// epsilon and A = 1 + epsilon^2, and measures no arches).
v1::Sample InRangeSample(int point, int64_t tap) {
  v1::Sample s;
  s.set_point(point);
  s.set_tap(tap);
  s.set_epsilon(0.5 * (point + 1));
  s.set_expansion(1 + s.epsilon() * s.epsilon());
  s.set_phi(0.8);
  s.set_phi_half(0.8);
  s.set_bed_height(8);
  s.set_cm_height(4);
  s.set_arches(std::nan(""));
  s.set_mean_arch_size(std::nan(""));
  s.set_in_arches(std::nan(""));
  return s;
}

// The test takes a lease as a worker would. A forger who knows what any
// watcher sees (the task and its attempt) writes samples, a checkpoint, a
// made-up CompleteTask and a 512 KB failure into it: each is refused as
// stale. The holder's own out-of-range sample, made-up summaries and n(s)
// are refused naming the field; an empty batch and an unchanged heartbeat
// write no event. Nothing of it is stored, and the secret shows up in no
// watch event, REST reply, /metrics, database row or server log, and
// neither does the worker id's host. Then a real worker runs the sweep to
// the samples of sim's own runner.
// The test holds its lease through calls that take seconds (the watch):
// longer leases than ServiceTest's.
class LeaseFencingTest : public ::tapsim::testing::ServiceHarness {
 protected:
  LeaseFencingTest() : ServiceHarness({.server_flags = {"--lease-ttl", "60"}}) {}
};

TEST_F(LeaseFencingTest, OnlyTheLeaseHolderWritesAndItsSecretGoesNowhere) {
  StartServer({"--http", "127.0.0.1:0", "--http-port-file", dir_ + "/http-port"});
  const std::string http_port = ::tapsim::testing::WaitForFile(dir_ + "/http-port", 30);
  int http = 0;
  ASSERT_TRUE(absl::SimpleAtoi(absl::StripAsciiWhitespace(http_port), &http)) << http_port;
  const ::tapsim::testing::DiskSweep sweep = FourPoints();
  const std::string run = Submit(sweep);
  auto channel = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
  auto queue = v1::WorkerQueue::NewStub(channel);

  v1::LeaseTaskRequest lease_req;
  lease_req.set_worker(std::string(1 << 20, 'w'));  // a 1 MB worker id
  v1::LeaseTaskResponse leased;
  grpc::Status st = queue->LeaseTask(CallContext().get(), lease_req, &leased);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("worker"));
  lease_req.set_worker("forge-host.example:4242/0");
  ASSERT_TRUE(queue->LeaseTask(CallContext().get(), lease_req, &leased).ok());
  ASSERT_TRUE(leased.has_lease());
  const v1::Lease lease = leased.lease();
  const std::string secret = lease.lease_secret();
  ASSERT_EQ(secret.size(), 32u);
  EXPECT_EQ(secret.find_first_not_of("0123456789abcdef"), std::string::npos) << secret;
  const int point = lease.points(0);
  const int64_t first_tap = 12;  // equilibrate 10, a sample every 2

  // The forger: no secret, or a guessed one.
  for (const std::string& forged : {std::string(), std::string(32, '0')}) {
    v1::TaskStreamRequest samples;
    *samples.mutable_samples()->add_samples() = InRangeSample(point, first_tap);
    EXPECT_EQ(SendOnStream(*queue, lease, forged, samples).error_code(),
              grpc::StatusCode::ABORTED);
    v1::TaskStreamRequest checkpoint;
    v1::TaskCheckpointState state;
    state.set_run_state("forged");
    checkpoint.mutable_checkpoint()->set_task(lease.task());
    checkpoint.mutable_checkpoint()->set_attempt(lease.attempt());
    checkpoint.mutable_checkpoint()->set_taps_done(20);
    checkpoint.mutable_checkpoint()->set_state(state.SerializeAsString());
    EXPECT_EQ(SendOnStream(*queue, lease, forged, checkpoint).error_code(),
              grpc::StatusCode::ABORTED);
    v1::CompleteTaskRequest complete;
    complete.set_task(lease.task());
    complete.set_attempt(lease.attempt());
    complete.set_lease_secret(forged);
    complete.set_taps_done(50);
    v1::PointSummary* made_up = complete.add_summaries();
    made_up->set_point(point);
    made_up->set_samples(20);
    made_up->mutable_phi()->set_mean(0.99);
    v1::CompleteTaskResponse completed;
    EXPECT_EQ(queue->CompleteTask(CallContext().get(), complete, &completed).error_code(),
              grpc::StatusCode::ABORTED);
    v1::FailTaskRequest fail;
    fail.set_task(lease.task());
    fail.set_attempt(lease.attempt());
    fail.set_lease_secret(forged);
    fail.set_kind(v1::FailTaskRequest::PERMANENT);
    fail.set_error(std::string(512 << 10, 'x'));
    v1::FailTaskResponse failed;
    EXPECT_EQ(queue->FailTask(CallContext().get(), fail, &failed).error_code(),
              grpc::StatusCode::ABORTED);
  }

  // The holder, with the secret: bad values are refused naming the field.
  v1::TaskStreamRequest bad;
  *bad.mutable_samples()->add_samples() = InRangeSample(point, first_tap);
  v1::Sample* phi5 = bad.mutable_samples()->add_samples();
  *phi5 = InRangeSample(point, first_tap + 2);
  phi5->set_phi(5);
  st = SendOnStream(*queue, lease, secret, bad);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("].phi: must be finite and in [0, 1], got 5"));
  v1::TaskStreamRequest histogram;
  v1::PointSummary* summary = histogram.mutable_point_finished()->mutable_summary();
  summary->set_point(point);
  summary->set_samples(20);
  (*summary->mutable_arch_size_distribution())[0] = 5;
  st = SendOnStream(*queue, lease, secret, histogram);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("summary[point"));
  v1::CompleteTaskRequest complete;
  complete.set_task(lease.task());
  complete.set_attempt(lease.attempt());
  complete.set_lease_secret(secret);
  complete.set_taps_done(50);
  *complete.add_summaries() = *summary;
  complete.mutable_summaries(0)->clear_arch_size_distribution();
  v1::CompleteTaskResponse completed;
  st = queue->CompleteTask(CallContext().get(), complete, &completed);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("send every sample before the summary"));
  // Nothing new to store: no event row.
  const std::vector<std::string> events_before = Query(db_, "SELECT COUNT(*) FROM events");
  v1::TaskStreamRequest empty;
  empty.mutable_samples();
  EXPECT_TRUE(SendOnStream(*queue, lease, secret, empty).ok());
  v1::TaskStreamRequest unchanged;
  unchanged.mutable_heartbeat()->set_taps_done(0);
  unchanged.mutable_heartbeat()->set_current_point(point);
  EXPECT_TRUE(SendOnStream(*queue, lease, secret, unchanged).ok());
  EXPECT_TRUE(SendOnStream(*queue, lease, secret, unchanged).ok());
  EXPECT_EQ(Query(db_, "SELECT COUNT(*) FROM events"), events_before);
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM samples"), ::testing::ElementsAre("0"));
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM summaries"), ::testing::ElementsAre("0"));
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM checkpoints"), ::testing::ElementsAre("0"));

  // Where the secret must not be: the watch (with samples), the REST face,
  // /metrics, the database, the server's log.
  std::string seen;
  {
    auto tapsim = v1::TapSim::NewStub(channel);
    v1::WatchRunRequest watch_req;
    watch_req.set_name(run);
    watch_req.set_include_samples(true);
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
    auto reader = tapsim->WatchRun(&ctx, watch_req);
    v1::WatchRunEvent event;
    int events = 0;
    while (reader->Read(&event)) {
      absl::StrAppend(&seen, event.DebugString());
      ++events;
    }
    EXPECT_GE(events, 1);  // the snapshot
    (void)reader->Finish();  // DEADLINE_EXCEEDED: the run goes on
  }
  httplib::Client rest("127.0.0.1", http);
  const std::string id = run.substr(std::string("runs/").size());
  std::string metrics;
  for (const std::string& path :
       std::vector<std::string>{"/v1/runs/" + id, "/v1/runs/" + id + "/points", "/v1/runs",
                                "/metrics"}) {
    auto r = rest.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path << ": " << r->body;
    absl::StrAppend(&seen, r->body);
    if (path == "/metrics") metrics = r->body;
  }
  EXPECT_THAT(seen, ::testing::Not(HasSubstr(secret)));
  // /metrics names the identity holding the lease, not the worker's host.
  EXPECT_THAT(metrics, HasSubstr("tapsim_worker_heartbeat_age_seconds{identity=\"anonymous\"}"));
  EXPECT_THAT(metrics, HasSubstr("tapsim_workers 1"));
  EXPECT_THAT(metrics, ::testing::Not(HasSubstr("forge-host")));
  const std::string like = absl::StrCat("'%", secret, "%'");
  EXPECT_THAT(Query(db_, absl::StrCat("SELECT COUNT(*) FROM tasks WHERE lease_owner LIKE ", like,
                                      " OR error LIKE ", like, " OR lease_secret_hash LIKE ",
                                      like)),
              ::testing::ElementsAre("0"));
  EXPECT_THAT(Query(db_, absl::StrCat("SELECT COUNT(*) FROM events WHERE payload LIKE ", like)),
              ::testing::ElementsAre("0"));

  // The holder gives the task back; a real worker runs the sweep.
  v1::FailTaskRequest release;
  release.set_task(lease.task());
  release.set_attempt(lease.attempt());
  release.set_lease_secret(secret);
  release.set_kind(v1::FailTaskRequest::RELEASED);
  v1::FailTaskResponse released;
  ASSERT_TRUE(queue->FailTask(CallContext().get(), release, &released).ok());
  EXPECT_TRUE(released.requeued());
  StartWorker("w1");
  FinishRun(run, ::tapsim::testing::ReferenceSamplesCsv(sweep.Spec()), "a forged write was stored");
  EXPECT_THAT(server_->err(), ::testing::Not(HasSubstr(secret)));
  EXPECT_THAT(Query(db_, "SELECT state, error FROM runs"), ::testing::ElementsAre("3|"));
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM events WHERE payload LIKE '%xxxx%'"),
              ::testing::ElementsAre("0"));
  EXPECT_THAT(SampleCounts(), ::testing::ElementsAreArray(sweep.ExpectedCounts()));
}

// Runs `sql` on the database at `path` (the server stopped), as an older
// server, or a forger with a lease before the checks, could have left it.
void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
      << sql << ": " << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

// Issue 15: one PointFinished with n(s) {0: 5} made its run's points, CSV,
// plot and watch fail with DATA_LOSS for good. The core refuses such an
// n(s) now; one already stored is skipped and logged, and the run stays
// readable, the rest of its n(s) included.
TEST_F(ServiceTest, AnUnreadableStoredArchHistogramLeavesTheRunReadable) {
  StartServer();
  StartWorker("w1");
  const ::tapsim::testing::DiskSweep sweep = FourPoints();
  const std::string run = Submit(sweep);
  FinishRun(run, ::tapsim::testing::ReferenceSamplesCsv(sweep.Spec()), "service and runner differ");
  ExecSql(db_, "UPDATE summaries SET arch_sizes = '0:5 2:3' WHERE point = 0");
  StartServer();
  ProcessResult points = Cli({"results", run, "--format", "csv"});
  EXPECT_EQ(points.exit_code, 0) << points.out << points.err;
  const std::vector<std::string> rows = absl::StrSplit(points.out, '\n', absl::SkipEmpty());
  EXPECT_EQ(rows.size(), 5u) << points.out;  // the header and every point
  ProcessResult json = Cli({"results", run, "--format", "json"});
  EXPECT_EQ(json.exit_code, 0) << json.err;
  ProcessResult watch = Cli({"watch", run});
  EXPECT_EQ(watch.exit_code, 0) << watch.out << watch.err;
  StopServer();
  EXPECT_THAT(server_->err(), HasSubstr("skipped unreadable entries of arch_sizes: '0:5'"));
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

namespace tapsim {
namespace {

// `tapsim reproduce --server`: the sweeps go to a lab server and its
// workers, tagged for the dashboard; the report says which server; the same
// command again reuses the run.
TEST_F(ServiceTest, ReproduceSendsItsSweepsToTheServer) {
  StartServer();
  StartWorker("w1");
  StartWorker("w2");
  const std::string out = dir_ + "/lab-fig6";
  const std::vector<std::string> args = {"reproduce", "--scale", "quick", "--only", "fig6",
                                         "--out", out};
  const ProcessResult first = Cli(args, 300);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.err, ::testing::HasSubstr("1 new run, 0 reused"));
  EXPECT_THAT(first.out, ::testing::HasSubstr("arch-size-3d-low"));
  const std::string json = ReadText(out + "/report.json");
  EXPECT_THAT(json, ::testing::HasSubstr(absl::StrCat("\"server\": \"", address_, "\"")));
  EXPECT_FALSE(ReadText(out + "/fig6.png").empty());
  const ProcessResult listed = Cli({"list", "--tag", "report:lab-fig6", "--format", "csv"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_THAT(listed.out, ::testing::HasSubstr("tapsim reproduce (quick): model A, Figs. 3, 6, 7"));
  const ProcessResult again = Cli(args, 60);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, ::testing::HasSubstr("0 new runs, 1 reused"));
}

}  // namespace
}  // namespace tapsim
