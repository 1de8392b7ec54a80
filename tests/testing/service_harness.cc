#include "tests/testing/service_harness.h"

#include <signal.h>

#include <algorithm>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "report/results_format.h"
#include "sim/sweep/task_run.h"
#include "tests/testing/db_query.h"
#include "tests/testing/health_check.h"

namespace tapsim::testing {
namespace {

std::string LastLine(const std::string& text) {
  std::vector<std::string> lines = absl::StrSplit(text, '\n', absl::SkipEmpty());
  return lines.empty() ? "" : lines.back();
}

}  // namespace

std::vector<std::string> DiskSweep::Flags() const {
  return {"--model",       "C",  "--particles", "40",
          "--width",       "6",  "--eps",       absl::StrJoin(eps, ","),
          "--equilibrate", "10", "--average",   std::to_string(average),
          "--every",       "2",  "--seed",      std::to_string(seed)};
}

sim::SweepSpec DiskSweep::Spec() const {
  sim::SweepSpec s;
  s.model = sim::ModelKind::kC;
  s.container.dim = 2;
  s.container.width = 6;
  s.container.boundary = sim::Boundary::kWalls;
  s.particles = 40;
  s.intensities = eps;
  s.equilibrate = 10;
  s.average = average;
  s.every = 2;
  s.seed = seed;
  return s;
}

std::vector<std::string> DiskSweep::ExpectedCounts() const {
  std::vector<std::string> rows;
  for (size_t p = 0; p < eps.size(); ++p) {
    rows.push_back(absl::StrCat(p, "|", samples_per_point(), "|", samples_per_point()));
  }
  return rows;
}

std::string ReferenceSamplesCsv(const sim::SweepSpec& spec) {
  std::vector<sim::Sample> samples;
  for (int t = 0; t < sim::TaskCount(spec); ++t) {
    EXPECT_TRUE(
        sim::RunTask(spec, t, {[&](const sim::Sample& s) { samples.push_back(s); }, {}}).ok());
  }
  return report::SamplesCsv(samples);
}

std::shared_future<std::string> ReferenceInBackground(const sim::SweepSpec& spec) {
  return std::async(std::launch::async, [spec] { return ReferenceSamplesCsv(spec); }).share();
}

bool WaitUntil(const std::function<bool()>& done, double timeout_seconds) {
  const absl::Time deadline = absl::Now() + absl::Seconds(timeout_seconds);
  while (absl::Now() < deadline) {
    if (done()) return true;
    absl::SleepFor(absl::Milliseconds(20));
  }
  return done();
}

void ServiceHarness::SetUp() {
  dir_ = MakeTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  db_ = dir_ + "/lab.db";
}

void ServiceHarness::TearDown() {
  workers_.clear();
  killed_.clear();
  server_.reset();
  ScopedTempDir::RemoveUnlessFailed(dir_);
}

void ServiceHarness::StartServer(const std::vector<std::string>& extra) {
  const std::string port_file = absl::StrCat(dir_, "/port", ++server_starts_);
  const std::string listen = port_ == 0 ? "127.0.0.1:0" : absl::StrCat("127.0.0.1:", port_);
  // On loopback without tokens: these tests are about the service, not
  // about auth (tests/integration/auth_matrix_test.cc is).
  std::vector<std::string> argv = {TAPSIM_SERVER_BINARY, "--db",   db_,         "--listen",
                                   listen,               "--port-file", port_file, "--no-auth"};
  argv.insert(argv.end(), options_.server_flags.begin(), options_.server_flags.end());
  argv.insert(argv.end(), extra.begin(), extra.end());
  server_ = ChildProcess::Start(argv, absl::StrCat(dir_, "/server", server_starts_));
  ASSERT_NE(server_, nullptr);
  const std::string port = WaitForFile(port_file, options_.start_timeout);
  ASSERT_FALSE(port.empty()) << "server did not start: " << server_->err();
  ASSERT_TRUE(absl::SimpleAtoi(absl::StripAsciiWhitespace(port), &port_));
  address_ = absl::StrCat("127.0.0.1:", port_);
}

void ServiceHarness::StopServer() {
  ASSERT_TRUE(server_->Signal(SIGTERM));
  EXPECT_EQ(server_->Wait(options_.stop_timeout), 0) << server_->err();
}

void ServiceHarness::KillServer() {
  ASSERT_TRUE(server_->Signal(SIGKILL));
  EXPECT_EQ(server_->Wait(10), -1);
}

ChildProcess* ServiceHarness::StartWorker(const std::string& id) {
  std::vector<std::string> argv = {
      TAPSIM_WORKER_BINARY, "--server", address_, "--slots", "1", "--id", id};
  argv.insert(argv.end(), options_.worker_flags.begin(), options_.worker_flags.end());
  auto w = ChildProcess::Start(argv, absl::StrCat(dir_, "/", id));
  EXPECT_NE(w, nullptr);
  if (w == nullptr) return nullptr;
  workers_.push_back(std::move(w));
  return workers_.back().get();
}

std::optional<int> ServiceHarness::KillWorker(ChildProcess* worker) {
  auto it = std::find_if(workers_.begin(), workers_.end(),
                         [&](const std::unique_ptr<ChildProcess>& w) { return w.get() == worker; });
  EXPECT_NE(it, workers_.end()) << "not a worker of this test";
  if (it == workers_.end()) return std::nullopt;
  killed_.push_back(std::move(*it));
  workers_.erase(it);
  if (!worker->Signal(SIGKILL)) return std::nullopt;
  return worker->Wait(10);
}

void ServiceHarness::StopWorkers() {
  for (auto& w : workers_) {
    if (w->running()) w->Signal(SIGTERM);
  }
  for (auto& w : workers_) EXPECT_EQ(w->Wait(options_.stop_timeout), 0) << w->err();
}

ProcessResult ServiceHarness::Cli(std::vector<std::string> args) {
  return Cli(std::move(args), options_.cli_timeout);
}

ProcessResult ServiceHarness::Cli(std::vector<std::string> args, int timeout_seconds) {
  args.insert(args.begin(), TAPSIM_BINARY);
  args.push_back("--server");
  args.push_back(address_);
  return RunProcess(args, timeout_seconds);
}

ProcessResult ServiceHarness::TrySubmit(const DiskSweep& sweep,
                                        const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"submit"};
  const std::vector<std::string> flags = sweep.Flags();
  args.insert(args.end(), flags.begin(), flags.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return Cli(args);
}

std::string ServiceHarness::Submit(const DiskSweep& sweep, const std::vector<std::string>& extra) {
  const ProcessResult r = TrySubmit(sweep, extra);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string run = LastLine(r.out);
  EXPECT_TRUE(absl::StartsWith(run, "runs/")) << r.out;
  return run;
}

void ServiceHarness::WatchToTheEnd(const std::string& run) {
  const ProcessResult watch = Cli({"watch", run});
  EXPECT_EQ(watch.exit_code, 0) << watch.out << watch.err;
}

std::string ServiceHarness::SamplesCsv(const std::string& run) {
  const ProcessResult r = Cli({"results", run, "--samples", "--format", "csv"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

void ServiceHarness::FinishRun(const std::string& run, const std::string& reference,
                               absl::string_view message) {
  WatchToTheEnd(run);
  EXPECT_EQ(SamplesCsv(run), reference) << message;
  StopWorkers();
  StopServer();
}

bool ServiceHarness::AwaitHealth(absl::string_view status, double timeout_seconds) {
  return WaitUntil([&] { return HealthStatus(address_) == status; }, timeout_seconds);
}

std::vector<std::string> ServiceHarness::SampleCounts() {
  return Query(db_,
               "SELECT point, COUNT(*), COUNT(DISTINCT tap) FROM samples "
               "GROUP BY point ORDER BY point");
}

}  // namespace tapsim::testing
