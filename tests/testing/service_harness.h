// The service harness of the integration tests: a real tapsim-server, real
// tapsim-worker processes and the real CLI, as child processes on 127.0.0.1
// (an OS-chosen port, a temporary database), every one stopped by its pid;
// waiting for a server's health and for a run's end; the samples a run must
// equal, computed by sim's own sweep runner; and the check that every sample
// was stored exactly once.
//
//   class MyTest : public ServiceHarness {
//    protected:
//     MyTest() : ServiceHarness({.server_flags = {"--lease-ttl", "3"}}) {}
//   };
//
//   TEST_F(MyTest, TheServiceMatchesTheSweepRunner) {
//     const DiskSweep sweep;
//     StartServer();
//     StartWorker("w1");
//     FinishRun(Submit(sweep), ReferenceSamplesCsv(sweep.Spec()), "service and runner differ");
//     EXPECT_THAT(SampleCounts(), ::testing::ElementsAreArray(sweep.ExpectedCounts()));
//   }
//
// Each test works in a directory of its own under the test temporary
// directory (dir_), removed when the test passes and kept, with every
// process's log, when it fails.
#ifndef TAPSIM_TESTS_TESTING_SERVICE_HARNESS_H_
#define TAPSIM_TESTS_TESTING_SERVICE_HARNESS_H_

#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "gtest/gtest.h"
#include "sim/sweep/sweep_spec.h"
#include "tests/testing/child_process.h"
#include "tests/testing/subprocess.h"

namespace tapsim::testing {

// A small model-C sweep of disks, as `tapsim submit` flags and as the spec
// they make: 40 disks in a box 6 wide with walls, 10 taps to settle, then
// `average` taps at each intensity with a sample every 2. By default one
// point of 600 taps, about 4 s of work.
struct DiskSweep {
  std::vector<double> eps = {1};
  int average = 600;
  int seed = 21;

  std::vector<std::string> Flags() const;
  sim::SweepSpec Spec() const;
  int samples_per_point() const { return average / 2; }
  // "point|samples|distinct taps" for each point, as the database should
  // hold them once the run is done (SampleCounts()).
  std::vector<std::string> ExpectedCounts() const;
};

// The samples of `spec` run by sim directly (sim::RunTask, task by task), in
// the contract's CSV: doubles in shortest round-trip form, so equal text is
// equal bits. A task that fails is a test failure.
std::string ReferenceSamplesCsv(const sim::SweepSpec& spec);
// The same, computed on another thread while the service runs the sweep.
std::shared_future<std::string> ReferenceInBackground(const sim::SweepSpec& spec);

// Polls `done` every 20 ms; whether it held within timeout_seconds.
bool WaitUntil(const std::function<bool()>& done, double timeout_seconds);

// How the harness runs the binaries under test: this build's tapsim-server,
// tapsim-worker and tapsim (built before the harness).
struct ServiceOptions {
  // Flags of every server after --db, --listen and --port-file, and of every
  // worker after --server, --slots 1 and --id.
  std::vector<std::string> server_flags = {}, worker_flags = {};
  // Seconds a server has to write its port file; a server or worker to exit
  // after SIGTERM; a CLI call, unless told otherwise.
  double start_timeout = 30, stop_timeout = 30;
  int cli_timeout = 120;
};

class ServiceHarness : public ::testing::Test {
 protected:
  explicit ServiceHarness(ServiceOptions options = {}) : options_(std::move(options)) {}

  // dir_ (named after the test) and db_ in it.
  void SetUp() override;
  // Every process still running killed (by pid); dir_ removed unless the
  // test failed.
  void TearDown() override;

  // tapsim-server on db_, listening on 127.0.0.1 at the port of its previous
  // start if there was one (so that workers reconnect), else at one the OS
  // picks; options_.server_flags, then `extra`. Sets port_ and address_.
  void StartServer(const std::vector<std::string>& extra = {});
  void StopServer();  // SIGTERM; it must exit 0
  void KillServer();  // SIGKILL
  // A worker of one slot, named `id`, on address_; its log is dir_/id.err.
  // Null (a test failure) if it cannot be started.
  ChildProcess* StartWorker(const std::string& id);
  // SIGKILLs `worker` (one of StartWorker's) and waits up to 10 s: -1 once
  // it is gone, nullopt if it could not be signalled or outlived the wait.
  // StopWorkers() leaves it out.
  std::optional<int> KillWorker(ChildProcess* worker);
  // SIGTERM to every worker still running; each one not killed by
  // KillWorker() must exit 0.
  void StopWorkers();

  // The CLI with `args`, then --server address_.
  ProcessResult Cli(std::vector<std::string> args);
  ProcessResult Cli(std::vector<std::string> args, int timeout_seconds);
  // `tapsim submit` of `sweep`, then `extra`; TrySubmit as it came out,
  // Submit expecting success and returning the run's name ("runs/N").
  ProcessResult TrySubmit(const DiskSweep& sweep, const std::vector<std::string>& extra = {});
  std::string Submit(const DiskSweep& sweep, const std::vector<std::string>& extra = {});
  // `tapsim watch` of `run`, which must end with the run succeeded (exit 0).
  void WatchToTheEnd(const std::string& run);
  // The run's samples as the CLI prints them in CSV.
  std::string SamplesCsv(const std::string& run);
  // Watches `run` to its end and expects its samples to be `reference`
  // (`message` says what differs if they are not), then stops the workers
  // and the server.
  void FinishRun(const std::string& run, const std::string& reference, absl::string_view message);

  // Whether the server's gRPC health turns `status` within timeout_seconds.
  bool AwaitHealth(absl::string_view status, double timeout_seconds);
  // "point|samples|distinct taps" of every point stored in db_, by point:
  // each sample once means samples == distinct taps == the expected count.
  std::vector<std::string> SampleCounts();

  const ServiceOptions options_;
  std::string dir_, db_, address_;
  int port_ = 0, server_starts_ = 0;
  std::unique_ptr<ChildProcess> server_;
  std::vector<std::unique_ptr<ChildProcess>> workers_;

 private:
  std::vector<std::unique_ptr<ChildProcess>> killed_;  // by KillWorker()
};

}  // namespace tapsim::testing

#endif  // TAPSIM_TESTS_TESTING_SERVICE_HARNESS_H_
