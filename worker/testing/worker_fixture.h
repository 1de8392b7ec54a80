// The opening of most worker tests: a FakeWorkerQueue served on 127.0.0.1 (a
// free port), a Worker on it with TestOptions() and its log collected.
//
//   WorkerFixture f({.cancel_on_heartbeat = true});  // the fake's options
//   f.Start({LeaseFor(TinySpec(), 0)});  // or f.Start(tasks, options), from f.Options()
//   ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 1; }))
//       << f.log().All();
//   const State state = f.Stop();
//   EXPECT_EQ(f.worker().stats().tasks_completed, 1);
#ifndef TAPSIM_WORKER_TESTING_WORKER_FIXTURE_H_
#define TAPSIM_WORKER_TESTING_WORKER_FIXTURE_H_

#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "proto/tapsim/v1/worker_queue.pb.h"
#include "worker/testing/fake_worker_queue.h"
#include "worker/testing/test_util.h"
#include "worker/worker.h"

namespace tapsim::worker::testing {

class WorkerFixture {
 public:
  explicit WorkerFixture(FakeWorkerQueue::Options fake_options = {}) : fake_(fake_options) {}
  WorkerFixture(const WorkerFixture&) = delete;
  WorkerFixture& operator=(const WorkerFixture&) = delete;

  // TestOptions() with this fixture's log, for a test to change before Start.
  WorkerOptions Options() { return TestOptions(log_); }
  // Queues `tasks` on the fake, serves it, then starts a worker on it. Call
  // it once, after the fake holds any earlier attempt's state.
  void Start(std::vector<tapsim::v1::Lease> tasks = {}) { Start(std::move(tasks), Options()); }
  void Start(std::vector<tapsim::v1::Lease> tasks, WorkerOptions options);
  // fake().Await(done, kPatience).
  bool Await(const std::function<bool(const FakeWorkerQueue::State&)>& done) {
    return fake_.Await(done, kPatience);
  }
  // Shuts the worker down and waits for it; what the fake saw then. Fails
  // the test if a write under a live lease lacked its secret, or a secret
  // was logged.
  FakeWorkerQueue::State Stop();

  FakeWorkerQueue& fake() { return fake_; }
  LogLines& log() { return log_; }
  // REQUIRES: Start() was called.
  Worker& worker() { return *worker_; }

 private:
  FakeWorkerQueue fake_;
  LogLines log_;
  // Destroyed first: the worker (its destructor stops it), then the server.
  std::unique_ptr<FakeServer> server_;
  std::unique_ptr<Worker> worker_;
};

}  // namespace tapsim::worker::testing

#endif  // TAPSIM_WORKER_TESTING_WORKER_FIXTURE_H_
