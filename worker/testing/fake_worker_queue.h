// A small in-memory WorkerQueue for the worker's tests: a queue of leases,
// fencing by attempt and lease secret (a write without the live lease's
// secret is refused as stale), samples stored once per (point, tap), acks for every
// message, and knobs for the server behaviours a worker must survive
// (Cancel in answer to a heartbeat, a stream ended with ABORTED).
//
//   FakeWorkerQueue fake;
//   fake.AddTask(lease);
//   FakeServer server(&fake);                  // 127.0.0.1, a free port
//   Worker worker(MakeWorkerChannel(server.address()), options);
//   fake.Await([](const FakeWorkerQueue::State& s) { return s.completed.size() == 1; },
//              absl::Seconds(10));
#ifndef TAPSIM_WORKER_TESTING_FAKE_WORKER_QUEUE_H_
#define TAPSIM_WORKER_TESTING_FAKE_WORKER_QUEUE_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "grpcpp/server.h"
#include "proto/tapsim/v1/worker_queue.grpc.pb.h"

namespace tapsim::worker::testing {

class FakeWorkerQueue final : public tapsim::v1::WorkerQueue::Service {
 public:
  struct Options {
    absl::Duration heartbeat_interval = absl::Milliseconds(100);  // told to the worker
    bool cancel_on_heartbeat = false;  // answer the first heartbeat with Cancel
    // N >= 0: the first stream handles N messages, then ends with ABORTED on
    // the next one, and its task is queued again (as if its lease had expired).
    int abort_first_stream_after = -1;
    // How that stream ends. ABORTED: a stale lease (the task is requeued);
    // any other code: the server refused a write, and the lease stays the
    // worker's.
    grpc::StatusCode abort_code = grpc::StatusCode::ABORTED;
    // Not OK: the first CompleteTask is refused with this code (the lease
    // stays the worker's unless it is ABORTED).
    grpc::StatusCode refuse_first_complete = grpc::StatusCode::OK;
    // Not OK: once the queue is empty, LeaseTask is refused with this code
    // (RESOURCE_EXHAUSTED: the server's cap of leases per identity).
    grpc::StatusCode refuse_leases_when_empty = grpc::StatusCode::OK;
  };

  // Everything the fake saw. Read it with Await() or Snapshot().
  struct State {
    std::deque<tapsim::v1::Lease> queue;      // waiting to be leased
    std::map<std::string, int64_t> attempts;  // task -> attempts granted so far
    std::map<std::string, int64_t> live;      // task -> the attempt that may write; absent: none
    std::map<std::string, std::string> secrets;  // task -> the secret of its latest lease
    std::map<std::string, tapsim::v1::Lease> base;  // task -> the lease as added
    // task -> (point, tap) -> the stored sample
    std::map<std::string, std::map<std::pair<int, int64_t>, tapsim::v1::Sample>> samples;
    std::map<std::string, tapsim::v1::Checkpoint> checkpoints;  // the last one per task
    // task -> point -> the stored PointFinished (the first one sent), and how
    // many PointFinished messages arrived for it (resent ones included).
    std::map<std::string, std::map<int, tapsim::v1::PointFinished>> points;
    std::map<std::string, std::map<int, int>> point_messages;
    std::map<std::string, tapsim::v1::CompleteTaskRequest> completed;
    std::vector<tapsim::v1::FailTaskRequest> failed;
    tapsim::v1::Heartbeat last_heartbeat;
    std::vector<std::string> events;  // "lease T 1", "checkpoint T 1", "fail T 1 RELEASED", ...
    int lease_calls = 0, leases = 0, heartbeats = 0, batches = 0, acks = 0, streams = 0,
        streams_ended = 0;
    int64_t duplicates = 0;
    int wrong_secrets = 0;  // writes refused for a secret that was not the live lease's
    bool ids_increasing = true;       // message ids increased along every stream
    bool checkpoints_ordered = true;  // each checkpoint came after the samples of its taps
    // Each checkpoint came after the PointFinished of every point its taps finished.
    bool checkpoints_after_points = true;
    absl::Time cancel_sent = absl::InfiniteFuture();
    absl::Time stream_ended_after_cancel = absl::InfiniteFuture();
  };

  FakeWorkerQueue() : FakeWorkerQueue(Options{}) {}
  explicit FakeWorkerQueue(Options options) : options_(options) {}

  // Queues a task. Its attempt is the number of leases granted for lease.task() plus one.
  void AddTask(tapsim::v1::Lease lease);
  // Marks `attempts` leases as already granted for `task` (a resumed task's history).
  void SetAttempts(const std::string& task, int64_t attempts);
  // Stores samples as if an earlier attempt had sent them.
  void StoreSamples(const std::string& task, const std::vector<tapsim::v1::Sample>& samples);
  // Stores a finished point as if an earlier attempt had sent it.
  void StorePoint(const std::string& task, const tapsim::v1::PointFinished& point);

  // Waits until `done(state)` holds or `timeout` passes; returns whether it held.
  bool Await(const std::function<bool(const State&)>& done, absl::Duration timeout);
  State Snapshot() const;
  // The stored samples of a task, by (point, tap).
  std::vector<tapsim::v1::Sample> Samples(const std::string& task) const;
  // Wakes pending LeaseTask calls so that the server can shut down.
  void Stop();

  grpc::Status LeaseTask(grpc::ServerContext* context, const tapsim::v1::LeaseTaskRequest* request,
                         tapsim::v1::LeaseTaskResponse* response) override;
  grpc::Status TaskStream(grpc::ServerContext* context,
                          grpc::ServerReaderWriter<tapsim::v1::TaskStreamResponse,
                                                   tapsim::v1::TaskStreamRequest>* stream) override;
  grpc::Status CompleteTask(grpc::ServerContext* context,
                            const tapsim::v1::CompleteTaskRequest* request,
                            tapsim::v1::CompleteTaskResponse* response) override;
  grpc::Status FailTask(grpc::ServerContext* context, const tapsim::v1::FailTaskRequest* request,
                        tapsim::v1::FailTaskResponse* response) override;

 private:
  // Handles one stream message; false: end the stream with `*end`.
  bool Handle(const tapsim::v1::TaskStreamRequest& request, int messages,
              tapsim::v1::TaskStreamResponse* response, grpc::Status* end)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Whether a write under (attempt, secret) must be refused as stale.
  bool Fenced(const std::string& task, int64_t attempt, const std::string& secret)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const Options options_;
  mutable absl::Mutex mu_;
  State state_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  bool aborted_once_ ABSL_GUARDED_BY(mu_) = false;
  bool refused_complete_ ABSL_GUARDED_BY(mu_) = false;
  bool cancelled_once_ ABSL_GUARDED_BY(mu_) = false;
};

// A gRPC server on 127.0.0.1 serving `service`; port 0 picks a free port.
class FakeServer {
 public:
  explicit FakeServer(FakeWorkerQueue* service, int port = 0);
  ~FakeServer();
  std::string address() const;
  int port() const { return port_; }

 private:
  FakeWorkerQueue* service_;
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
};

}  // namespace tapsim::worker::testing

#endif  // TAPSIM_WORKER_TESTING_FAKE_WORKER_QUEUE_H_
