// The tapsim worker: leases tasks from a WorkerQueue (worker_queue.proto),
// runs them with the simulation core, and streams their samples, heartbeats
// and checkpoints back. A library, so that `tapsim-worker`, the server's
// embedded mode and `tapsim run` share it; it never assumes a TCP address,
// installs signal handlers or prints (everything goes through `log`).
//
//   WorkerOptions options;
//   options.slots = 4;
//   options.log = [](absl::string_view line) { ... };
//   Worker worker(MakeWorkerChannel("10.0.0.5:7070"), options);
//   worker.Start();
//   ...                  // on SIGTERM, from another thread:
//   worker.Shutdown();   // running tasks are checkpointed and given back
//   worker.Wait();
//
// Each slot is one thread running one task at a time:
//   loop { LeaseTask (long-poll) -> TaskRunner::Run (task_runner.h) }
// LeaseTask errors (server down, deadline, anything else) back off
// exponentially with jitter between min_backoff and max_backoff, reset by a
// successful call; the first failure of an outage and the recovery are logged
// once each.
#ifndef TAPSIM_WORKER_WORKER_H_
#define TAPSIM_WORKER_WORKER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/channel_arguments.h"
#include "proto/tapsim/v1/worker_queue.grpc.pb.h"

namespace tapsim::worker {

class TaskRunner;

struct WorkerOptions {
  // Empty: "<hostname>:<pid>". Slot i leases as "<id>/<i>".
  std::string worker_id;
  // Tasks run at once, each on its own thread; at least 1.
  int slots = 1;
  // How long one LeaseTask call waits for a task (the server caps it).
  absl::Duration lease_wait = absl::Seconds(10);
  // Deadline of every unary call; LeaseTask gets lease_wait plus this. Also
  // the longest wait for the acks of a finished task.
  absl::Duration rpc_deadline = absl::Seconds(10);
  // Buffered samples are sent at least this often, or when max_batch are buffered.
  absl::Duration batch_interval = absl::Milliseconds(200);
  int max_batch = 1000;
  // Wall time between checkpoints of a running task; one is also taken when
  // a task is given back on Shutdown().
  absl::Duration checkpoint_interval = absl::Seconds(60);
  // Backoff bounds after a failed LeaseTask.
  absl::Duration min_backoff = absl::Milliseconds(100);
  absl::Duration max_backoff = absl::Seconds(10);
  // One line per event (lease, done, failure, outage, reconnect), without a
  // trailing newline or timestamp. May be empty. Called from every slot thread
  // and the tasks' stream threads at once: it must be thread-safe, and must
  // not call back into the Worker (it may be called with a lock held).
  std::function<void(absl::string_view)> log;
  // Zero: never. Otherwise the worker stops by itself (as Shutdown()) once
  // none of its slots has run a task for this long: an elastic worker (a
  // Slurm job) gives its cores back when the queue is empty. stop_reason()
  // is then kIdle.
  absl::Duration exit_when_idle = absl::ZeroDuration();
  // Zero: never. Otherwise the worker stops (as Shutdown()) once no task is
  // running and LeaseTask has failed for this long because the server is
  // unreachable (UNAVAILABLE, DEADLINE_EXCEEDED) or refuses the token
  // (UNAUTHENTICATED, PERMISSION_DENIED), with no other answer in between,
  // counted from the first such failure. Other refusals (a busy database,
  // the per-identity lease cap) mean the server is there: they never count.
  // stop_reason() is then kGaveUp.
  absl::Duration give_up_after = absl::ZeroDuration();
  // The worker's access token (a token of role worker), sent on every call;
  // empty: none (a server run with --no-auth, or an in-process one that
  // gave its embedded workers a token of their own).
  std::string token;
};

class Worker {
 public:
  // Counters since construction; a task counts once, by how it ended.
  struct Stats {
    int64_t tasks_completed = 0;  // CompleteTask accepted
    int64_t tasks_released = 0;   // given back on Shutdown (FailTask RELEASED)
    int64_t tasks_failed = 0;     // FailTask PERMANENT or TRANSIENT
    int64_t tasks_cancelled = 0;  // the server cancelled the run
    int64_t tasks_abandoned = 0;  // the lease was lost (ABORTED, stream error) or refused
    int64_t samples_sent = 0;     // samples the server acknowledged
    int64_t leases = 0;           // leases received
  };
  // Why the worker stopped (or kRunning while it has not).
  enum class StopReason { kRunning, kShutdown, kIdle, kGaveUp };

  // `channel` is typically MakeWorkerChannel(address) or a server's
  // InProcessChannel(WorkerChannelArguments()).
  Worker(std::shared_ptr<grpc::Channel> channel, WorkerOptions options);
  // Shutdown() and Wait().
  ~Worker();
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // Spawns the slot threads and returns at once. Only the first call counts.
  void Start();
  // Graceful stop: no more leases (a LeaseTask in flight is cancelled); each
  // running task stops after its current tap, uploads a checkpoint, has its
  // samples acked and is given back with FailTask RELEASED; then the slots
  // exit. Returns at once; idempotent; callable from any thread, but not
  // from a signal handler.
  void Shutdown();
  // Blocks until every slot thread has exited (that is, after Shutdown()).
  // Returns at once if Start() was never called.
  void Wait();

  Stats stats() const;
  StopReason stop_reason() const;
  // Worker id as used in leases (without the "/slot" suffix).
  const std::string& id() const { return id_; }

 private:
  void SlotLoop(int slot);
  void RunLease(int slot, const std::string& worker, const tapsim::v1::Lease& lease);
  // Sleeps `d`, or less if Shutdown() comes first. Returns false on shutdown.
  bool SleepUnlessShutdown(absl::Duration d);
  void Log(absl::string_view message) const;
  // Runs while the worker does when exit_when_idle or give_up_after is set:
  // stops it when either limit is reached.
  void WatchdogLoop();
  // Shutdown() with a reason; the first reason wins.
  void StopFor(StopReason reason, absl::string_view why);

  const std::unique_ptr<tapsim::v1::WorkerQueue::Stub> stub_;
  const WorkerOptions options_;
  const std::string id_;

  mutable absl::Mutex mu_;
  bool started_ ABSL_GUARDED_BY(mu_) = false;
  bool shutting_down_ ABSL_GUARDED_BY(mu_) = false;
  bool outage_ ABSL_GUARDED_BY(mu_) = false;  // the last LeaseTask of any slot failed
  StopReason stop_reason_ ABSL_GUARDED_BY(mu_) = StopReason::kRunning;
  // For the watchdog: slots running a task now; since when none has (set
  // at Start and whenever the count drops to 0); whether the last LeaseTask
  // answered failed as unreachable (give_up_after), and since when.
  int busy_slots_ ABSL_GUARDED_BY(mu_) = 0;
  absl::Time idle_since_ ABSL_GUARDED_BY(mu_);
  bool failing_ ABSL_GUARDED_BY(mu_) = false;
  absl::Time failing_since_ ABSL_GUARDED_BY(mu_);
  // Per slot: the LeaseTask call in flight and the task running, or null.
  std::vector<grpc::ClientContext*> lease_calls_ ABSL_GUARDED_BY(mu_);
  std::vector<TaskRunner*> runners_ ABSL_GUARDED_BY(mu_);
  Stats stats_ ABSL_GUARDED_BY(mu_);

  absl::Mutex join_mu_;  // serializes Wait()
  std::vector<std::thread> threads_ ABSL_GUARDED_BY(join_mu_);  // slots, then the watchdog
};

// The code version a worker reports in LeaseTask, and the server records as
// Run.code_version:
// "tapsim <version>" and each available model with its version, e.g.
// "tapsim 0.1.0 C1".
std::string WorkerCodeVersion();

// Channel arguments for a worker's channel: keepalive pings every 20 s even
// without calls (the server must permit that rate), reconnection backoff
// from 100 ms capped at `max_backoff` (the same bound as
// WorkerOptions::max_backoff: a restarted server is found within it), and no
// 4 MB cap on received messages (a lease may carry a large checkpoint).
grpc::ChannelArguments WorkerChannelArguments(absl::Duration max_backoff = absl::Seconds(10));
// A channel to "host:port" with WorkerChannelArguments(max_backoff): TLS
// trusting the PEM CA `tls_ca_pem`, or (empty, or the first form) plaintext.
std::shared_ptr<grpc::Channel> MakeWorkerChannel(const std::string& address,
                                                 const std::string& tls_ca_pem,
                                                 absl::Duration max_backoff = absl::Seconds(10));
std::shared_ptr<grpc::Channel> MakeWorkerChannel(const std::string& address,
                                                 absl::Duration max_backoff = absl::Seconds(10));

}  // namespace tapsim::worker

#endif  // TAPSIM_WORKER_WORKER_H_
