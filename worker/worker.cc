#include "worker/worker.h"

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <utility>

#include "absl/random/random.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "wire/result_convert.h"
#include "wire/credentials.h"
#include "wire/status_mapping.h"
#include "sim/models/model_params.h"
#include "worker/task_runner.h"

#ifndef TAPSIM_VERSION
#define TAPSIM_VERSION "0.1.0"
#endif

namespace tapsim::worker {
namespace {

namespace v1 = ::tapsim::v1;

std::string DefaultWorkerId() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0 || host[0] == '\0') {
    absl::SNPrintF(host, sizeof(host), "localhost");
  }
  return absl::StrCat(host, ":", getpid());
}

// Exponential backoff with jitter: each delay is drawn from [b/2, b], where b
// doubles from min to max after every failure.
class Backoff {
 public:
  Backoff(absl::Duration min, absl::Duration max) : min_(min), max_(std::max(min, max)) {}
  absl::Duration Next() {
    const absl::Duration bound = current_;
    current_ = std::min(max_, current_ * 2);
    return std::max(min_, bound * absl::Uniform(gen_, 0.5, 1.0));
  }
  void Reset() { current_ = min_; }

 private:
  const absl::Duration min_, max_;
  absl::Duration current_ = min_;
  absl::BitGen gen_;
};

bool IsUnreachable(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::DEADLINE_EXCEEDED;
}

// Whether a failed LeaseTask counts towards --give-up-after: the server not
// reached, or refusing who we are. A server that answers otherwise (its
// database busy, our identity at its lease cap) is there: no reason to stop.
bool CountsAsUnreachable(const grpc::Status& status) {
  if (absl::StartsWith(status.error_message(), "database ")) return false;
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
      return true;
    default:
      return false;
  }
}

}  // namespace

Worker::Worker(std::shared_ptr<grpc::Channel> channel, WorkerOptions options)
    : stub_(v1::WorkerQueue::NewStub(std::move(channel))),
      options_(std::move(options)),
      id_(options_.worker_id.empty() ? DefaultWorkerId() : options_.worker_id) {
  absl::MutexLock lock(&mu_);
  const int slots = std::max(1, options_.slots);
  lease_calls_.assign(slots, nullptr);
  runners_.assign(slots, nullptr);
}

Worker::~Worker() {
  Shutdown();
  Wait();
}

void Worker::Start() {
  absl::MutexLock join_lock(&join_mu_);
  {
    absl::MutexLock lock(&mu_);
    if (started_) return;
    started_ = true;
    idle_since_ = absl::Now();
  }
  for (int slot = 0; slot < static_cast<int>(runners_.size()); ++slot) {
    threads_.emplace_back([this, slot] { SlotLoop(slot); });
  }
  if (options_.exit_when_idle > absl::ZeroDuration() ||
      options_.give_up_after > absl::ZeroDuration()) {
    threads_.emplace_back([this] { WatchdogLoop(); });
  }
}

void Worker::Shutdown() { StopFor(StopReason::kShutdown, ""); }

Worker::StopReason Worker::stop_reason() const {
  absl::MutexLock lock(&mu_);
  return stop_reason_;
}

void Worker::WatchdogLoop() {
  const absl::Duration idle_limit = options_.exit_when_idle;
  const absl::Duration give_up = options_.give_up_after;
  while (true) {
    absl::Time next = absl::InfiniteFuture();
    StopReason reason = StopReason::kRunning;
    {
      absl::MutexLock lock(&mu_);
      if (shutting_down_) return;
      const absl::Time now = absl::Now();
      if (idle_limit > absl::ZeroDuration() && busy_slots_ == 0) {
        if (now - idle_since_ >= idle_limit) reason = StopReason::kIdle;
        next = std::min(next, idle_since_ + idle_limit);
      }
      // A running task streams to the server: it is reachable.
      if (give_up > absl::ZeroDuration() && failing_ && busy_slots_ == 0) {
        if (now - failing_since_ >= give_up) reason = StopReason::kGaveUp;
        next = std::min(next, failing_since_ + give_up);
      }
    }
    if (reason == StopReason::kIdle) {
      StopFor(reason, absl::StrCat("idle for ", absl::FormatDuration(idle_limit),
                                   " (--exit-when-idle)"));
      return;
    }
    if (reason == StopReason::kGaveUp) {
      StopFor(reason, absl::StrCat("server unreachable (or refusing this worker's token) for ",
                                   absl::FormatDuration(give_up),
                                   " (--give-up-after; see the errors above)"));
      return;
    }
    // State changes are polled (at most a second late): a slot that turns
    // busy or a call that succeeds pushes `next` later.
    SleepUnlessShutdown(std::clamp(next - absl::Now(), absl::Milliseconds(10), absl::Seconds(1)));
  }
}

void Worker::StopFor(StopReason reason, absl::string_view why) {
  absl::MutexLock lock(&mu_);
  if (shutting_down_) return;
  stop_reason_ = reason;
  if (!why.empty()) Log(absl::StrCat(why, ": stopping"));
  // Logged before any slot can see the flag, so it precedes the slots' exit.
  Log("shutting down: no more leases; running tasks are checkpointed and released");
  shutting_down_ = true;
  for (grpc::ClientContext* call : lease_calls_) {
    if (call != nullptr) call->TryCancel();
  }
  for (TaskRunner* runner : runners_) {
    if (runner != nullptr) runner->Release();
  }
}

void Worker::Wait() {
  absl::MutexLock join_lock(&join_mu_);
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

Worker::Stats Worker::stats() const {
  absl::MutexLock lock(&mu_);
  return stats_;
}

void Worker::Log(absl::string_view message) const {
  if (options_.log) options_.log(message);
}

bool Worker::SleepUnlessShutdown(absl::Duration d) {
  absl::MutexLock lock(&mu_);
  mu_.AwaitWithTimeout(absl::Condition(&shutting_down_), d);
  return !shutting_down_;
}

void Worker::SlotLoop(int slot) {
  const std::string worker = absl::StrCat(id_, "/", slot);
  Backoff backoff(options_.min_backoff, options_.max_backoff);
  v1::LeaseTaskRequest request;
  request.set_worker(worker);
  *request.mutable_wait() = wire::ToProtoDuration(options_.lease_wait);
  request.set_code_version(WorkerCodeVersion());
  while (true) {
    grpc::ClientContext context;
    context.set_deadline(
        absl::ToChronoTime(absl::Now() + options_.lease_wait + options_.rpc_deadline));
    wire::AddToken(wire::ClientCredentials{options_.token, ""}, context);
    {
      absl::MutexLock lock(&mu_);
      if (shutting_down_) return;
      lease_calls_[slot] = &context;
    }
    const absl::Time called = absl::Now();
    v1::LeaseTaskResponse response;
    const grpc::Status status = stub_->LeaseTask(&context, request, &response);
    absl::Duration retry_in = absl::ZeroDuration();
    std::string event;  // logged after the lock is released
    {
      absl::MutexLock lock(&mu_);
      lease_calls_[slot] = nullptr;
      if (status.ok() || !CountsAsUnreachable(status)) {
        failing_ = false;
      } else if (!shutting_down_ && !failing_) {
        failing_ = true;  // the outage starts with the first failed call
        failing_since_ = called;
      }
      // A lease that arrived anyway is run: its runner sees the shutdown and
      // gives it straight back.
      if (shutting_down_ && !(status.ok() && response.has_lease())) return;
      if (!status.ok()) {
        retry_in = backoff.Next();
        if (!outage_) {
          // A server that answers with its database's trouble is not unreachable.
          const bool database = absl::StartsWith(status.error_message(), "database ");
          event = absl::StrCat(
              IsUnreachable(status.error_code()) && !database ? "server unreachable"
                                                              : "LeaseTask failed",
              " (",
              wire::FromGrpcStatus(status).ToString(), "), retrying in ",
              absl::FormatDuration(retry_in), " (", worker, ")");
        }
      } else if (outage_) {
        event = absl::StrCat("server reachable again (", worker, ")");
      }
      outage_ = !status.ok();
    }
    if (!event.empty()) Log(event);
    if (!status.ok()) {
      if (!SleepUnlessShutdown(retry_in)) return;
      continue;
    }
    backoff.Reset();
    if (response.has_lease()) {
      RunLease(slot, worker, response.lease());
    } else if (absl::Now() - called < options_.min_backoff) {
      // A server that answers "no task" without waiting must not make us spin.
      if (!SleepUnlessShutdown(options_.min_backoff)) return;
    }
  }
}

void Worker::RunLease(int slot, const std::string& worker, const v1::Lease& lease) {
  TaskRunner::Options runner_options;
  runner_options.rpc_deadline = options_.rpc_deadline;
  runner_options.batch_interval = options_.batch_interval;
  runner_options.max_batch = std::max(1, options_.max_batch);
  runner_options.checkpoint_interval = options_.checkpoint_interval;
  runner_options.log = options_.log;
  runner_options.token = options_.token;
  TaskRunner runner(stub_.get(), lease, worker, std::move(runner_options));
  {
    absl::MutexLock lock(&mu_);
    ++stats_.leases;
    ++busy_slots_;
    runners_[slot] = &runner;
    if (shutting_down_) runner.Release();
  }
  const TaskRunner::Outcome outcome = runner.Run();
  absl::MutexLock lock(&mu_);
  runners_[slot] = nullptr;
  if (--busy_slots_ == 0) idle_since_ = absl::Now();
  stats_.samples_sent += runner.samples_acked();
  switch (outcome) {
    case TaskRunner::Outcome::kCompleted:
      ++stats_.tasks_completed;
      break;
    case TaskRunner::Outcome::kReleased:
      ++stats_.tasks_released;
      break;
    case TaskRunner::Outcome::kFailed:
      ++stats_.tasks_failed;
      break;
    case TaskRunner::Outcome::kCancelled:
      ++stats_.tasks_cancelled;
      break;
    case TaskRunner::Outcome::kAbandoned:
      ++stats_.tasks_abandoned;
      break;
  }
}

std::string WorkerCodeVersion() {
  std::string version = absl::StrCat("tapsim ", TAPSIM_VERSION);
  for (sim::ModelKind m :
       {sim::ModelKind::kA, sim::ModelKind::kB, sim::ModelKind::kC, sim::ModelKind::kD}) {
    if (sim::ModelAvailable(m))
      absl::StrAppend(&version, " ", sim::ModelName(m), sim::ModelVersion(m));
  }
  return version;
}

grpc::ChannelArguments WorkerChannelArguments(absl::Duration max_backoff) {
  const int max_ms = static_cast<int>(
      std::clamp<int64_t>(absl::ToInt64Milliseconds(max_backoff), 100, 3600 * 1000));
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 20000);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, max_ms);
  args.SetMaxReceiveMessageSize(INT_MAX);
  return args;
}

std::shared_ptr<grpc::Channel> MakeWorkerChannel(const std::string& address,
                                                 const std::string& tls_ca_pem,
                                                 absl::Duration max_backoff) {
  return grpc::CreateCustomChannel(address,
                                   wire::ChannelCredentialsFor(wire::ClientCredentials{"", tls_ca_pem}),
                                   WorkerChannelArguments(max_backoff));
}

std::shared_ptr<grpc::Channel> MakeWorkerChannel(const std::string& address,
                                                 absl::Duration max_backoff) {
  return MakeWorkerChannel(address, "", max_backoff);
}

}  // namespace tapsim::worker
