// One leased task, run to its end: adapts sim::TaskRun to the WorkerQueue's
// TaskStream (worker_queue.proto).
//
// Run() opens the task's stream, builds (or resumes) the TaskRun and steps it
// on the calling thread. Two helper threads live for the length of Run():
//   - the sender, the stream's only writer: heartbeats every
//     lease.heartbeat_interval (even while one tap takes many seconds),
//     sample batches every batch_interval or max_batch samples, and the
//     finished points (PointFinished: summary and final packing) and
//     checkpoints the task thread queues, in the order they were queued;
//   - the reader: acks (an acked message is dropped from the unacked list)
//     and Cancel.
// The server handles a stream's messages in order, so a checkpoint queued
// after the samples of its taps is never stored without them, nor one taken
// after a point ended without that point's packing: checkpoints keep the
// finished points' summaries (small; CompleteTask needs them all) but never
// their packings (large), and a resumed attempt sends PointFinished only for
// the points it finishes itself (a replayed one again, identical: the server
// stores it once). A broken
// stream is never reopened (the task is abandoned), so a sent batch is kept
// only as its sample count until its ack arrives.
//
// Every message names the lease with its secret (Lease.lease_secret), which
// is never logged. Every unary call (CompleteTask, FailTask) has
// options.rpc_deadline. The stream has none: it lives as long as the task
// (hours for a paper-size sweep); a dead server shows up as a failed read or
// write, and the channel's keepalive pings (MakeWorkerChannel) find a silent
// one.
//
// How a run ends (Outcome):
//   kCompleted  every sample and finished point acked, then
//               CompleteTask{summaries, taps_done}.
//   kReleased   Release() was called, or the server sent Release (it is
//               draining): stopped after the tap in progress, checkpoint,
//               samples acked, FailTask RELEASED.
//   kFailed     a bad spec or a sim error: FailTask PERMANENT (INVALID_ARGUMENT,
//               FAILED_PRECONDITION, UNIMPLEMENTED) or TRANSIENT (anything else,
//               and samples that were never acked).
//   kCancelled  the server sent Cancel: stopped, no CompleteTask/FailTask.
//   kAbandoned  the stream or CompleteTask ended with ABORTED (a stale lease:
//               another attempt holds the task) or with the server unreachable
//               (UNAVAILABLE, DEADLINE_EXCEEDED, a transport error): stopped,
//               nothing more is sent; the lease expires on the server. Any
//               other refusal of a write (RESOURCE_EXHAUSTED: the database is
//               full; INTERNAL from the database; INVALID_ARGUMENT ...) is
//               reported instead, with FailTask TRANSIENT (PERMANENT for
//               INVALID_ARGUMENT) and the server's message, so the run shows
//               the real error (kFailed).
//
//   TaskRunner runner(stub, lease, "host:42/0", options);
//   TaskRunner::Outcome outcome = runner.Run();   // blocks for the task's length
//
// The simulation has no mid-tap interrupt: Cancel and Release() take effect
// when the tap in progress ends (a paper-size model-C tap takes ~14 s).
#ifndef TAPSIM_WORKER_TASK_RUNNER_H_
#define TAPSIM_WORKER_TASK_RUNNER_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/sync_stream.h"
#include "proto/tapsim/v1/worker_queue.grpc.pb.h"
#include "sim/sweep/task_run.h"

namespace tapsim::worker {

class TaskRunner {
 public:
  enum class Outcome { kCompleted, kReleased, kFailed, kCancelled, kAbandoned };

  struct Options {
    absl::Duration rpc_deadline = absl::Seconds(10);  // each unary call; the final ack wait
    absl::Duration batch_interval = absl::Milliseconds(200);
    int max_batch = 1000;                                    // samples per SampleBatch, at most
    absl::Duration checkpoint_interval = absl::Seconds(60);  // wall time between checkpoints
    // A finished point's packing larger than this is not sent (its summary
    // is): the server takes messages of up to 64 MiB.
    int64_t max_packing_bytes = int64_t{48} << 20;
    std::function<void(absl::string_view)> log;              // may be empty; called from any thread
    std::string token;  // sent as `authorization: Bearer` on every call; empty: none
  };

  // `stub` must outlive the runner. `worker` names the slot ("host:pid/0") in logs.
  TaskRunner(tapsim::v1::WorkerQueue::StubInterface* stub, tapsim::v1::Lease lease,
             std::string worker, Options options);
  ~TaskRunner();
  TaskRunner(const TaskRunner&) = delete;
  TaskRunner& operator=(const TaskRunner&) = delete;

  // Runs the task to one of the ends above, on the calling thread. Call once.
  Outcome Run();
  // Asks Run() to stop after the tap in progress, checkpoint, and give the
  // task back (kReleased). Thread-safe, idempotent, returns at once. Called
  // before Run(), it makes Run() give the task straight back unbuilt.
  void Release();

  // Samples the server has acknowledged as stored (new or duplicate). Thread-safe.
  int64_t samples_acked() const;
  // "runs/3/tasks/1 attempt 2", the prefix of every log line about this task.
  const std::string& name() const { return name_; }

 private:
  using Stream = grpc::ClientReaderWriterInterface<tapsim::v1::TaskStreamRequest,
                                                   tapsim::v1::TaskStreamResponse>;
  enum class Stop { kNone, kCancelled, kBroken, kReleased };

  void Log(absl::string_view message) const;
  // Builds the run from the lease's checkpoint if it has a usable one, else afresh.
  absl::StatusOr<sim::TaskRun> StartOrResume(const sim::SweepSpec& spec);
  // Steps until done or told to stop; queues samples, summaries and checkpoints.
  absl::Status StepLoop(sim::TaskRun& run, Stop& stop);
  // After StepLoop: closes the stream and ends the task as `stop` says.
  Outcome Conclude(const sim::TaskRun& run, Stop stop);
  // A stream message naming the lease (task, attempt, secret), payload unset.
  tapsim::v1::TaskStreamRequest StreamRequest() const;
  // Queues the pending samples and then a checkpoint of `run`.
  void QueueCheckpoint(const sim::TaskRun& run);
  // Queues the pending samples and then the finished point (PointFinished).
  void QueuePointFinished(const sim::PointSummary& summary);
  // Flushes everything, WritesDone, waits for the acks and the stream's end.
  // Returns whether every batch and checkpoint was acked.
  bool CloseStream();
  // Stops both helper threads (cancelling the call if needed) and returns the
  // stream's final status.
  grpc::Status TearDown();

  Outcome Cancelled();
  Outcome Abandon(const grpc::Status& status);
  // The stream ended with `status` before the task did: abandoned if the
  // lease may be another's now or the server is unreachable (ABORTED,
  // UNAVAILABLE, DEADLINE_EXCEEDED, CANCELLED, UNKNOWN, and INTERNAL from the
  // transport); otherwise the server refused a write and the attempt is
  // failed with its error (PERMANENT for INVALID_ARGUMENT, else TRANSIENT).
  Outcome EndBroken(const grpc::Status& status, const sim::TaskRun& run);
  // Whether a call that ended with `status` was answered by a server that
  // still holds our lease and can record a failure (false for OK too).
  static bool LeaseMayStillBeOurs(const grpc::Status& status);
  Outcome Fail(tapsim::v1::FailTaskRequest::Kind kind, absl::string_view error);
  Outcome Complete(int64_t taps_done);
  // A unary call with a deadline, retried twice on UNAVAILABLE.
  void AddToken(grpc::ClientContext& context) const;
  grpc::Status CallWithRetry(const std::function<grpc::Status(grpc::ClientContext*)>& call) const;

  void SenderLoop();
  void ReaderLoop();
  bool SenderShouldWake() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void BatchPendingLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  tapsim::v1::TaskStreamRequest HeartbeatLocked(absl::Time now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  Stop StopReasonLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  tapsim::v1::WorkerQueue::StubInterface* const stub_;
  const tapsim::v1::Lease lease_;
  const std::string worker_;
  const Options options_;
  const std::string name_;
  const absl::Duration heartbeat_interval_;

  // Task thread only.
  std::vector<tapsim::v1::PointSummary> summaries_;  // finished points, in order
  int64_t checkpoint_taps_ = -1;                     // taps of the last checkpoint stored or queued
  absl::Time last_checkpoint_time_;
  grpc::ClientContext stream_context_;
  std::unique_ptr<Stream> stream_;
  std::thread sender_, reader_;
  bool cancelled_call_ = false;  // we called TryCancel on the stream

  mutable absl::Mutex mu_;
  std::vector<tapsim::v1::Sample> pending_ ABSL_GUARDED_BY(mu_);  // not yet in a batch
  absl::Time pending_since_ ABSL_GUARDED_BY(mu_);                 // oldest pending sample
  bool batch_timer_set_ ABSL_GUARDED_BY(mu_) = false;  // the sender's wake-up covers pending_
  std::vector<tapsim::v1::TaskStreamRequest> outbox_ ABSL_GUARDED_BY(mu_);  // queued, unwritten
  std::map<int64_t, int> unacked_ ABSL_GUARDED_BY(mu_);  // message id -> samples in it
  int64_t next_message_id_ ABSL_GUARDED_BY(mu_) = 1;
  int64_t samples_acked_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t taps_done_ ABSL_GUARDED_BY(mu_) = 0;  // for heartbeats
  int64_t taps_at_start_ ABSL_GUARDED_BY(mu_) = 0;
  int current_point_ ABSL_GUARDED_BY(mu_) = 0;
  absl::Time stepping_since_ ABSL_GUARDED_BY(mu_) = absl::InfiniteFuture();
  absl::Time lease_expire_ ABSL_GUARDED_BY(mu_);  // from the lease, then from each ack
  bool release_ ABSL_GUARDED_BY(mu_) = false;     // Release() called, or Release received
  std::string release_reason_ ABSL_GUARDED_BY(mu_);  // from the server's Release
  bool cancel_ ABSL_GUARDED_BY(mu_) = false;      // Cancel received
  std::string cancel_reason_ ABSL_GUARDED_BY(mu_);
  bool closing_ ABSL_GUARDED_BY(mu_) = false;      // flush, then WritesDone
  bool stop_sender_ ABSL_GUARDED_BY(mu_) = false;  // quit without writing more
  bool flushed_ ABSL_GUARDED_BY(mu_) = false;      // the sender took the last message to write
  bool write_failed_ ABSL_GUARDED_BY(mu_) = false;
  bool read_done_ ABSL_GUARDED_BY(mu_) = false;  // the server ended the stream (or we cancelled)
};

}  // namespace tapsim::worker

#endif  // TAPSIM_WORKER_TASK_RUNNER_H_
