#include "worker/task_runner.h"

#include <algorithm>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "util/text.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/queue_convert.h"
#include "wire/credentials.h"
#include "wire/status_mapping.h"

namespace tapsim::worker {
namespace {

namespace v1 = ::tapsim::v1;
using Kind = v1::FailTaskRequest::Kind;

// Errors a retry cannot fix fail the task for good.
Kind KindOf(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kUnimplemented:
      return v1::FailTaskRequest::PERMANENT;
    default:
      return v1::FailTaskRequest::TRANSIENT;
  }
}

std::string Describe(const grpc::Status& status) {
  return wire::FromGrpcStatus(status).ToString();
}

}  // namespace

TaskRunner::TaskRunner(v1::WorkerQueue::StubInterface* stub, v1::Lease lease, std::string worker,
                       Options options)
    : stub_(stub),
      lease_(std::move(lease)),
      worker_(std::move(worker)),
      options_(std::move(options)),
      name_(absl::StrCat(lease_.task(), " attempt ", lease_.attempt())),
      heartbeat_interval_(
          std::max(absl::Milliseconds(10), lease_.has_heartbeat_interval()
                                               ? wire::FromProtoDuration(lease_.heartbeat_interval())
                                               : absl::Seconds(1))) {
  absl::MutexLock lock(&mu_);
  taps_done_ = taps_at_start_ = lease_.has_checkpoint() ? lease_.checkpoint().taps_done() : 0;
  current_point_ = lease_.points_size() > 0 ? lease_.points(0) : 0;
  lease_expire_ = wire::FromProtoTime(lease_.expire_time());
}

TaskRunner::~TaskRunner() { TearDown(); }

void TaskRunner::Log(absl::string_view message) const {
  if (options_.log) options_.log(absl::StrCat(name_, ": ", message));
}

void TaskRunner::Release() {
  absl::MutexLock lock(&mu_);
  release_ = true;
}

int64_t TaskRunner::samples_acked() const {
  absl::MutexLock lock(&mu_);
  return samples_acked_;
}

TaskRunner::Outcome TaskRunner::Run() {
  Log(absl::StrCat("leased by ", worker_, ", points ", absl::StrJoin(lease_.points(), ",")));
  absl::StatusOr<sim::SweepSpec> spec = wire::FromProto(lease_.spec());
  if (!spec.ok()) {
    return Fail(v1::FailTaskRequest::PERMANENT,
                absl::StrCat("bad spec: ", spec.status().message()));
  }
  if (lease_.index() < 0 || lease_.index() >= sim::TaskCount(*spec)) {
    return Fail(v1::FailTaskRequest::PERMANENT,
                absl::StrCat("task index ", lease_.index(), " is not in [0, ",
                             sim::TaskCount(*spec), ") for this spec"));
  }
  {
    absl::MutexLock lock(&mu_);
    if (release_) return Fail(v1::FailTaskRequest::RELEASED, "worker shutting down");
  }
  // The stream opens first, so that heartbeats renew the lease while the
  // model builds its initial deposit (as long as a tap for a large bed).
  AddToken(stream_context_);
  stream_ = stub_->TaskStream(&stream_context_);
  sender_ = std::thread([this] { SenderLoop(); });
  reader_ = std::thread([this] { ReaderLoop(); });

  absl::StatusOr<sim::TaskRun> run = StartOrResume(*spec);
  if (!run.ok()) {
    TearDown();
    return Fail(KindOf(run.status()), run.status().ToString());
  }
  Stop stop = Stop::kNone;
  if (absl::Status status = StepLoop(*run, stop); !status.ok()) {
    TearDown();
    return Fail(KindOf(status),
                absl::StrCat("at tap ", run->taps_done() + 1, ": ", status.ToString()));
  }
  return Conclude(*run, stop);
}

TaskRunner::Outcome TaskRunner::Conclude(const sim::TaskRun& run, Stop stop) {
  switch (stop) {
    case Stop::kCancelled:
      TearDown();
      return Cancelled();
    case Stop::kBroken:
      return EndBroken(TearDown(), run);
    case Stop::kReleased:
      if (run.taps_done() != checkpoint_taps_) QueueCheckpoint(run);
      break;
    case Stop::kNone:
      break;
  }
  const bool acked = CloseStream();
  const grpc::Status final_status = TearDown();
  {
    absl::MutexLock lock(&mu_);
    if (cancel_) return Cancelled();
  }
  if (final_status.error_code() == grpc::StatusCode::ABORTED) return Abandon(final_status);
  if (stop == Stop::kReleased) {
    if (!acked) Log("not every sample was acknowledged before release");
    std::string why;
    {
      absl::MutexLock lock(&mu_);
      why = release_reason_.empty() ? "worker shutting down" : release_reason_;
    }
    return Fail(v1::FailTaskRequest::RELEASED, absl::StrCat(why, ", at tap ", run.taps_done()));
  }
  if (!acked) {
    if (!final_status.ok() && !cancelled_call_) return EndBroken(final_status, run);
    return Fail(v1::FailTaskRequest::TRANSIENT,
                absl::StrCat("samples not acknowledged within ",
                             absl::FormatDuration(options_.rpc_deadline)));
  }
  return Complete(run.taps_done());
}

absl::StatusOr<sim::TaskRun> TaskRunner::StartOrResume(const sim::SweepSpec& spec) {
  if (lease_.has_checkpoint()) {
    v1::TaskCheckpointState state;
    absl::Status why = absl::DataLossError("not a TaskCheckpointState");
    if (state.ParseFromString(lease_.checkpoint().state())) {
      absl::StatusOr<sim::TaskRun> run =
          sim::TaskRun::Resume(spec, lease_.index(), state.run_state());
      if (run.ok()) {
        summaries_.assign(state.summaries().begin(), state.summaries().end());
        checkpoint_taps_ = run->taps_done();
        Log(absl::StrCat("resumed at tap ", run->taps_done(), " of ", run->taps_total()));
        return run;
      }
      why = run.status();
    }
    Log(absl::StrCat("checkpoint unusable (", why.ToString(), "): starting from scratch"));
  }
  summaries_.clear();
  absl::StatusOr<sim::TaskRun> run = sim::TaskRun::Start(spec, lease_.index());
  if (run.ok()) Log(absl::StrCat("started, ", run->taps_total(), " taps"));
  return run;
}

absl::Status TaskRunner::StepLoop(sim::TaskRun& run, Stop& stop) {
  const sim::SweepSink sink{
      [this](const sim::Sample& s) {
        absl::MutexLock lock(&mu_);
        if (pending_.empty()) pending_since_ = absl::Now();
        pending_.push_back(wire::ToProto(s));
      },
      [this](const sim::PointSummary& p) {
        summaries_.push_back(wire::ToProto(p));
        QueuePointFinished(p);
      }};
  {
    absl::MutexLock lock(&mu_);
    taps_done_ = taps_at_start_ = run.taps_done();
    current_point_ = run.current_point();
    stepping_since_ = absl::Now();
  }
  last_checkpoint_time_ = absl::Now();
  while (!run.done()) {
    {
      absl::MutexLock lock(&mu_);
      stop = StopReasonLocked();
    }
    if (stop != Stop::kNone) return absl::OkStatus();
    // The simulation has no mid-tap interrupt: a Cancel or Release() that
    // arrives now is seen when this tap ends.
    if (absl::Status status = run.Step(sink); !status.ok()) return status;
    {
      absl::MutexLock lock(&mu_);
      taps_done_ = run.taps_done();
      current_point_ = run.current_point();
    }
    if (!run.done() && absl::Now() - last_checkpoint_time_ >= options_.checkpoint_interval) {
      QueueCheckpoint(run);
    }
  }
  return absl::OkStatus();
}

v1::TaskStreamRequest TaskRunner::StreamRequest() const {
  v1::TaskStreamRequest request;
  request.set_task(lease_.task());
  request.set_attempt(lease_.attempt());
  request.set_lease_secret(lease_.lease_secret());
  return request;
}

void TaskRunner::QueueCheckpoint(const sim::TaskRun& run) {
  v1::TaskCheckpointState state;
  state.set_run_state(run.Checkpoint());
  for (const v1::PointSummary& s : summaries_) *state.add_summaries() = s;
  v1::TaskStreamRequest request = StreamRequest();
  v1::Checkpoint* checkpoint = request.mutable_checkpoint();
  checkpoint->set_task(lease_.task());
  checkpoint->set_attempt(lease_.attempt());
  checkpoint->set_taps_done(run.taps_done());
  checkpoint->set_state(state.SerializeAsString());
  checkpoint_taps_ = run.taps_done();
  last_checkpoint_time_ = absl::Now();
  absl::MutexLock lock(&mu_);
  BatchPendingLocked();  // the samples of the checkpointed taps go first
  outbox_.push_back(std::move(request));
}

void TaskRunner::QueuePointFinished(const sim::PointSummary& summary) {
  v1::TaskStreamRequest request = StreamRequest();
  *request.mutable_point_finished() = wire::PointFinishedToProto(summary);
  const int64_t bytes = static_cast<int64_t>(summary.final_packing.size());
  if (bytes > options_.max_packing_bytes) {
    request.mutable_point_finished()->clear_final_packing_xyz();
    Log(absl::StrFormat("point %d: its packing (%d bytes) is larger than %d bytes; not sent",
                        summary.point, bytes, options_.max_packing_bytes));
  }
  absl::MutexLock lock(&mu_);
  BatchPendingLocked();  // the point's last samples go first
  outbox_.push_back(std::move(request));
}

bool TaskRunner::CloseStream() {
  absl::MutexLock lock(&mu_);
  closing_ = true;
  // The server may end the stream (read_done_) before WritesDone() returns:
  // what counts is that the sender took the last message and all were acked.
  auto all_acked = [this]()
                       ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return flushed_ && unacked_.empty(); };
  auto over = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return all_acked() || read_done_ || write_failed_ || cancel_;
  };
  mu_.AwaitWithTimeout(absl::Condition(&over), options_.rpc_deadline);
  const bool acked = all_acked();
  // After our half-close the server ends the stream once it has acked everything.
  if (acked) mu_.AwaitWithTimeout(absl::Condition(&read_done_), options_.rpc_deadline);
  return acked;
}

grpc::Status TaskRunner::TearDown() {
  if (stream_ == nullptr) return grpc::Status::OK;
  bool cancel;
  {
    absl::MutexLock lock(&mu_);
    stop_sender_ = true;
    // A failed write means the call is over (the server ended it, or the
    // transport broke): the read side sees that at once. Waiting for it keeps
    // the server's status (ABORTED, RESOURCE_EXHAUSTED, ...) from being
    // replaced by our own CANCELLED.
    if (write_failed_ && !read_done_) {
      mu_.AwaitWithTimeout(absl::Condition(&read_done_), absl::Seconds(1));
    }
    // Once the server has ended the stream, a write fails at once and Finish()
    // returns the server's status; cancelling now would replace it.
    cancel = !read_done_;
  }
  // Unblocks a Read waiting for the server and a Write held by flow control.
  if (cancel) {
    stream_context_.TryCancel();
    cancelled_call_ = true;
  }
  sender_.join();
  reader_.join();
  grpc::Status status = stream_->Finish();
  stream_.reset();
  return status;
}

TaskRunner::Outcome TaskRunner::Cancelled() {
  std::string message;
  {
    absl::MutexLock lock(&mu_);
    message =
        absl::StrCat("cancelled by the server (", cancel_reason_, "), stopped at tap ", taps_done_);
  }
  Log(message);
  return Outcome::kCancelled;
}

TaskRunner::Outcome TaskRunner::Abandon(const grpc::Status& status) {
  absl::Time expiry;
  {
    absl::MutexLock lock(&mu_);
    expiry = lease_expire_;
  }
  Log(absl::StrCat(
      status.error_code() == grpc::StatusCode::ABORTED ? "lease lost" : "stream ended", " (",
      Describe(status), "): abandoning the task",
      expiry == absl::UnixEpoch()
          ? ""
          : absl::StrCat("; its lease ends ",
                         absl::FormatTime("%H:%M:%E3S UTC", expiry, absl::UTCTimeZone()))));
  return Outcome::kAbandoned;
}

bool TaskRunner::LeaseMayStillBeOurs(const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::OK:
    case grpc::StatusCode::ABORTED:            // fenced out: another attempt holds it
    case grpc::StatusCode::UNAVAILABLE:        // server down, or its database busy
    case grpc::StatusCode::DEADLINE_EXCEEDED:  // no answer: nothing is known
    case grpc::StatusCode::CANCELLED:
    case grpc::StatusCode::UNKNOWN:  // what the transport says of a stream cut short
      return false;
    case grpc::StatusCode::INTERNAL:
      // The transport's too (a reset stream), unless the server's database
      // said it (server/store/sqlite_db.cc names the file first).
      return absl::StartsWith(status.error_message(), "database ");
    default:
      return true;
  }
}

TaskRunner::Outcome TaskRunner::EndBroken(const grpc::Status& status, const sim::TaskRun& run) {
  if (!LeaseMayStillBeOurs(status)) return Abandon(status);
  // The server answered and refused a write (its database full, a message it
  // found invalid, ...): it can still record why, so the run shows the real
  // error rather than an expired lease later.
  Log(absl::StrCat("the server refused a write (", Describe(status), ")"));
  return Fail(status.error_code() == grpc::StatusCode::INVALID_ARGUMENT
                  ? v1::FailTaskRequest::PERMANENT
                  : v1::FailTaskRequest::TRANSIENT,
              absl::StrCat("at tap ", run.taps_done(), " the server refused a write: ",
                           Describe(status)));
}

TaskRunner::Outcome TaskRunner::Fail(Kind kind, absl::string_view error) {
  if (kind != v1::FailTaskRequest::RELEASED) {
    Log(absl::StrCat("failed (", v1::FailTaskRequest::Kind_Name(kind), "): ", error));
  }
  v1::FailTaskRequest request;
  request.set_task(lease_.task());
  request.set_attempt(lease_.attempt());
  request.set_lease_secret(lease_.lease_secret());
  request.set_kind(kind);
  // The server takes text without control characters (newlines aside).
  request.set_error(TerminalSafe(error, /*keep_newlines=*/true));
  v1::FailTaskResponse response;
  const grpc::Status status = CallWithRetry(
      [&](grpc::ClientContext* context) { return stub_->FailTask(context, request, &response); });
  if (!status.ok()) {
    Log(absl::StrCat("FailTask failed (", Describe(status), "); the lease will expire"));
    return Outcome::kAbandoned;
  }
  if (kind == v1::FailTaskRequest::RELEASED) {
    Log(absl::StrCat("released (", error, ")", response.requeued() ? ", requeued" : ""));
    return Outcome::kReleased;
  }
  return Outcome::kFailed;
}

TaskRunner::Outcome TaskRunner::Complete(int64_t taps_done) {
  v1::CompleteTaskRequest request;
  request.set_task(lease_.task());
  request.set_attempt(lease_.attempt());
  request.set_lease_secret(lease_.lease_secret());
  for (const v1::PointSummary& s : summaries_) *request.add_summaries() = s;
  request.set_taps_done(taps_done);
  v1::CompleteTaskResponse response;
  const grpc::Status status = CallWithRetry([&](grpc::ClientContext* context) {
    return stub_->CompleteTask(context, request, &response);
  });
  if (!status.ok()) {
    if (!LeaseMayStillBeOurs(status)) {
      Log(absl::StrCat("CompleteTask failed (", Describe(status), "): abandoning the task"));
      return Outcome::kAbandoned;
    }
    // Refused for a reason the server can record (not a stale lease, not an
    // unreachable server): fail the attempt with that reason.
    Log(absl::StrCat("CompleteTask refused (", Describe(status), ")"));
    return Fail(status.error_code() == grpc::StatusCode::INVALID_ARGUMENT
                    ? v1::FailTaskRequest::PERMANENT
                    : v1::FailTaskRequest::TRANSIENT,
                absl::StrCat("CompleteTask refused: ", Describe(status)));
  }
  double tps;
  int64_t samples;
  {
    absl::MutexLock lock(&mu_);
    tps = (taps_done - taps_at_start_) /
          std::max(1e-9, absl::ToDoubleSeconds(absl::Now() - stepping_since_));
    samples = samples_acked_;
  }
  Log(absl::StrFormat("done: %d taps, %d samples, %.3g taps/s", taps_done, samples, tps));
  return Outcome::kCompleted;
}

void TaskRunner::AddToken(grpc::ClientContext& context) const {
  wire::AddToken(wire::ClientCredentials{options_.token, ""}, context);
}

grpc::Status TaskRunner::CallWithRetry(
    const std::function<grpc::Status(grpc::ClientContext*)>& call) const {
  constexpr int kAttempts = 3;
  for (int attempt = 1;; ++attempt) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + options_.rpc_deadline));
    AddToken(context);
    grpc::Status status = call(&context);
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE || attempt == kAttempts) {
      return status;
    }
    absl::SleepFor(absl::Milliseconds(200) * attempt);
  }
}

// --- The helper threads ---

TaskRunner::Stop TaskRunner::StopReasonLocked() const {
  if (cancel_) return Stop::kCancelled;
  if (read_done_ || write_failed_) return Stop::kBroken;
  if (release_) return Stop::kReleased;
  return Stop::kNone;
}

bool TaskRunner::SenderShouldWake() const {
  return stop_sender_ || cancel_ || read_done_ || closing_ || !outbox_.empty() ||
         static_cast<int>(pending_.size()) >= options_.max_batch ||
         (!pending_.empty() && !batch_timer_set_);  // a first sample: wake to set its timer
}

void TaskRunner::BatchPendingLocked() {
  for (size_t begin = 0; begin < pending_.size(); begin += options_.max_batch) {
    const size_t end = std::min(pending_.size(), begin + static_cast<size_t>(options_.max_batch));
    v1::TaskStreamRequest request = StreamRequest();
    v1::SampleBatch* batch = request.mutable_samples();
    for (size_t i = begin; i < end; ++i) *batch->add_samples() = std::move(pending_[i]);
    outbox_.push_back(std::move(request));
  }
  pending_.clear();
}

v1::TaskStreamRequest TaskRunner::HeartbeatLocked(absl::Time now) {
  v1::TaskStreamRequest request = StreamRequest();
  v1::Heartbeat* heartbeat = request.mutable_heartbeat();
  heartbeat->set_taps_done(taps_done_);
  heartbeat->set_current_point(current_point_);
  const double seconds = absl::ToDoubleSeconds(now - stepping_since_);
  heartbeat->set_taps_per_second(seconds > 0 ? (taps_done_ - taps_at_start_) / seconds : 0.0);
  return request;
}

void TaskRunner::SenderLoop() {
  absl::Time next_heartbeat = absl::Now() + heartbeat_interval_;
  absl::MutexLock lock(&mu_);
  while (true) {
    absl::Time wake = next_heartbeat;
    batch_timer_set_ = !pending_.empty();
    if (batch_timer_set_) wake = std::min(wake, pending_since_ + options_.batch_interval);
    mu_.AwaitWithDeadline(absl::Condition(this, &TaskRunner::SenderShouldWake), wake);
    if (stop_sender_ || cancel_ || read_done_) break;  // after Cancel, send nothing more
    const absl::Time now = absl::Now();
    if (!pending_.empty() && (closing_ || static_cast<int>(pending_.size()) >= options_.max_batch ||
                              now >= pending_since_ + options_.batch_interval)) {
      BatchPendingLocked();
    }
    std::vector<v1::TaskStreamRequest> writes;
    if (now >= next_heartbeat) {
      writes.push_back(HeartbeatLocked(now));
      next_heartbeat = now + heartbeat_interval_;
    }
    for (v1::TaskStreamRequest& request : outbox_) writes.push_back(std::move(request));
    outbox_.clear();
    // Ids are given in write order, so they increase along the stream.
    for (v1::TaskStreamRequest& request : writes) {
      request.set_message_id(next_message_id_++);
      if (!request.has_heartbeat()) {
        unacked_[request.message_id()] = request.samples().samples_size();
      }
    }
    const bool close = closing_;  // everything is in `writes` now
    flushed_ = close;
    bool ok = true;
    {
      // One writer: this thread. The lock is not held across the blocking writes.
      mu_.Unlock();
      for (const v1::TaskStreamRequest& request : writes) {
        if (!(ok = stream_->Write(request))) break;
      }
      if (ok && close) ok = stream_->WritesDone();
      mu_.Lock();
    }
    if (!ok) {
      write_failed_ = true;
      break;
    }
    if (close) break;
  }
}

void TaskRunner::ReaderLoop() {
  v1::TaskStreamResponse response;
  while (stream_->Read(&response)) {
    absl::MutexLock lock(&mu_);
    if (response.has_ack()) {
      const v1::Ack& ack = response.ack();
      if (auto it = unacked_.find(ack.message_id()); it != unacked_.end()) {
        samples_acked_ += it->second;
        unacked_.erase(it);
      }
      if (ack.has_lease_expire_time()) lease_expire_ = wire::FromProtoTime(ack.lease_expire_time());
    } else if (response.has_cancel()) {
      cancel_ = true;
      cancel_reason_ = response.cancel().reason();
    } else if (response.has_release() && !release_) {
      release_ = true;  // as Release(): checkpoint and give the task back
      release_reason_ = response.release().reason();
    }
  }
  absl::MutexLock lock(&mu_);
  read_done_ = true;
}

}  // namespace tapsim::worker
