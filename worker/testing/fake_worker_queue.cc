#include "worker/testing/fake_worker_queue.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/queue_convert.h"

namespace tapsim::worker::testing {
namespace {

namespace v1 = ::tapsim::v1;

// Samples an independent-protocol task measures in its first `taps` taps.
int64_t MeasuredIn(const v1::SweepSpec& spec, int64_t taps) {
  const int64_t in_window = std::min<int64_t>(taps, spec.equilibrate() + spec.average());
  return std::max<int64_t>(0, in_window - spec.equilibrate()) / spec.every();
}

}  // namespace

void FakeWorkerQueue::AddTask(v1::Lease lease) {
  absl::MutexLock lock(&mu_);
  state_.base[lease.task()] = lease;
  state_.queue.push_back(std::move(lease));
}

void FakeWorkerQueue::SetAttempts(const std::string& task, int64_t attempts) {
  absl::MutexLock lock(&mu_);
  state_.attempts[task] = attempts;
}

void FakeWorkerQueue::StoreSamples(const std::string& task,
                                   const std::vector<v1::Sample>& samples) {
  absl::MutexLock lock(&mu_);
  for (const v1::Sample& s : samples) state_.samples[task][{s.point(), s.tap()}] = s;
}

void FakeWorkerQueue::StorePoint(const std::string& task, const v1::PointFinished& point) {
  absl::MutexLock lock(&mu_);
  state_.points[task][point.summary().point()] = point;
}

bool FakeWorkerQueue::Await(const std::function<bool(const State&)>& done, absl::Duration timeout) {
  absl::MutexLock lock(&mu_);
  auto holds = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return done(state_); };
  return mu_.AwaitWithTimeout(absl::Condition(&holds), timeout);
}

FakeWorkerQueue::State FakeWorkerQueue::Snapshot() const {
  absl::MutexLock lock(&mu_);
  return state_;
}

std::vector<v1::Sample> FakeWorkerQueue::Samples(const std::string& task) const {
  absl::MutexLock lock(&mu_);
  std::vector<v1::Sample> out;
  auto it = state_.samples.find(task);
  if (it == state_.samples.end()) return out;
  for (const auto& [key, sample] : it->second) out.push_back(sample);
  return out;
}

void FakeWorkerQueue::Stop() {
  absl::MutexLock lock(&mu_);
  stopping_ = true;
}

bool FakeWorkerQueue::Fenced(const std::string& task, int64_t attempt,
                             const std::string& secret) {
  auto it = state_.live.find(task);
  if (it == state_.live.end() || it->second != attempt) return true;
  if (secret != state_.secrets[task]) {
    ++state_.wrong_secrets;
    return true;
  }
  return false;
}

grpc::Status FakeWorkerQueue::LeaseTask(grpc::ServerContext* context,
                                        const v1::LeaseTaskRequest* request,
                                        v1::LeaseTaskResponse* response) {
  absl::MutexLock lock(&mu_);
  ++state_.lease_calls;
  if (options_.refuse_leases_when_empty != grpc::StatusCode::OK && state_.queue.empty()) {
    return grpc::Status(options_.refuse_leases_when_empty, "refused by the fake");
  }
  auto ready = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return stopping_ || !state_.queue.empty();
  };
  mu_.AwaitWithTimeout(absl::Condition(&ready),
                       std::min(wire::FromProtoDuration(request->wait()), absl::Seconds(30)));
  if (stopping_ || state_.queue.empty()) return grpc::Status::OK;
  v1::Lease lease = std::move(state_.queue.front());
  state_.queue.pop_front();
  lease.set_attempt(++state_.attempts[lease.task()]);
  // Unguessable enough for a fake, and different for every lease.
  lease.set_lease_secret(absl::StrCat("fake-secret-", lease.task(), "-", lease.attempt(), "-",
                                      absl::ToUnixNanos(absl::Now())));
  state_.secrets[lease.task()] = lease.lease_secret();
  *lease.mutable_expire_time() = wire::ToProtoTime(absl::Now() + absl::Seconds(30));
  const int64_t ms = absl::ToInt64Milliseconds(options_.heartbeat_interval);
  lease.mutable_heartbeat_interval()->set_seconds(ms / 1000);
  lease.mutable_heartbeat_interval()->set_nanos(static_cast<int32_t>(ms % 1000 * 1000000));
  state_.live[lease.task()] = lease.attempt();
  ++state_.leases;
  state_.events.push_back(absl::StrCat("lease ", lease.task(), " ", lease.attempt()));
  *response->mutable_lease() = std::move(lease);
  return grpc::Status::OK;
}

grpc::Status FakeWorkerQueue::TaskStream(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::TaskStreamResponse, v1::TaskStreamRequest>* stream) {
  {
    absl::MutexLock lock(&mu_);
    ++state_.streams;
  }
  v1::TaskStreamRequest request;
  int messages = 0;
  int64_t last_id = 0;
  grpc::Status end = grpc::Status::OK;
  bool cancelled = false;
  while (stream->Read(&request)) {
    v1::TaskStreamResponse response;
    {
      absl::MutexLock lock(&mu_);
      if (request.message_id() <= last_id) state_.ids_increasing = false;
      last_id = request.message_id();
      if (cancelled) continue;  // sent before the worker saw the Cancel
      if (!Handle(request, ++messages, &response, &end)) break;
      cancelled = response.has_cancel();
    }
    if (!stream->Write(response)) break;
  }
  absl::MutexLock lock(&mu_);
  ++state_.streams_ended;
  if (cancelled) state_.stream_ended_after_cancel = absl::Now();
  return end;
}

bool FakeWorkerQueue::Handle(const v1::TaskStreamRequest& request, int messages,
                             v1::TaskStreamResponse* response, grpc::Status* end) {
  const std::string& task = request.task();
  if (Fenced(task, request.attempt(), request.lease_secret())) {
    *end = grpc::Status(grpc::StatusCode::ABORTED, "stale lease");
    return false;
  }
  if (options_.abort_first_stream_after >= 0 && !aborted_once_ &&
      messages > options_.abort_first_stream_after) {
    aborted_once_ = true;
    if (options_.abort_code != grpc::StatusCode::ABORTED) {
      state_.events.push_back(absl::StrCat("refuse ", task, " ", request.attempt()));
      *end = grpc::Status(options_.abort_code, "database fake.db: the disk is full");
      return false;
    }
    state_.live.erase(task);  // as if the lease had expired
    state_.queue.push_back(state_.base[task]);
    state_.events.push_back(absl::StrCat("abort ", task, " ", request.attempt()));
    *end = grpc::Status(grpc::StatusCode::ABORTED, "lease expired");
    return false;
  }
  v1::Ack* ack = response->mutable_ack();
  ack->set_message_id(request.message_id());
  *ack->mutable_lease_expire_time() = wire::ToProtoTime(absl::Now() + absl::Seconds(30));
  if (request.has_samples()) {
    auto& stored = state_.samples[task];
    for (const v1::Sample& s : request.samples().samples()) {
      const bool fresh = stored.emplace(std::make_pair(s.point(), s.tap()), s).second;
      ack->set_samples_stored(ack->samples_stored() + fresh);
      ack->set_samples_duplicate(ack->samples_duplicate() + !fresh);
      state_.duplicates += !fresh;
    }
    ++state_.batches;
  } else if (request.has_checkpoint()) {
    const v1::SweepSpec& spec = state_.base[task].spec();
    if (spec.protocol() == v1::SweepSpec::INDEPENDENT &&
        static_cast<int64_t>(state_.samples[task].size()) !=
            MeasuredIn(spec, request.checkpoint().taps_done())) {
      state_.checkpoints_ordered = false;
    }
    const int64_t taps_per_point = spec.equilibrate() + spec.average();
    if (static_cast<int64_t>(state_.points[task].size()) <
        request.checkpoint().taps_done() / taps_per_point) {
      state_.checkpoints_after_points = false;
    }
    state_.checkpoints[task] = request.checkpoint();
    state_.events.push_back(absl::StrCat("checkpoint ", task, " ", request.attempt()));
  } else if (request.has_point_finished()) {
    const int point = request.point_finished().summary().point();
    state_.points[task].emplace(point, request.point_finished());
    ++state_.point_messages[task][point];
  } else if (request.has_heartbeat()) {
    ++state_.heartbeats;
    state_.last_heartbeat = request.heartbeat();
    if (options_.cancel_on_heartbeat && !cancelled_once_) {
      cancelled_once_ = true;
      state_.live.erase(task);
      state_.cancel_sent = absl::Now();
      state_.events.push_back(absl::StrCat("cancel ", task, " ", request.attempt()));
      response->mutable_cancel()->set_reason("run cancelled by a test");
      return true;
    }
  }
  ++state_.acks;
  return true;
}

grpc::Status FakeWorkerQueue::CompleteTask(grpc::ServerContext* context,
                                           const v1::CompleteTaskRequest* request,
                                           v1::CompleteTaskResponse* response) {
  absl::MutexLock lock(&mu_);
  if (Fenced(request->task(), request->attempt(), request->lease_secret())) {
    return grpc::Status(grpc::StatusCode::ABORTED, "stale lease");
  }
  if (options_.refuse_first_complete != grpc::StatusCode::OK && !refused_complete_) {
    refused_complete_ = true;
    state_.events.push_back(
        absl::StrCat("refuse complete ", request->task(), " ", request->attempt()));
    if (options_.refuse_first_complete == grpc::StatusCode::ABORTED) {
      state_.live.erase(request->task());
      return grpc::Status(grpc::StatusCode::ABORTED, "stale lease");
    }
    return grpc::Status(options_.refuse_first_complete, "database fake.db: the disk is full");
  }
  state_.live.erase(request->task());
  state_.completed[request->task()] = *request;
  state_.events.push_back(absl::StrCat("complete ", request->task(), " ", request->attempt()));
  return grpc::Status::OK;
}

grpc::Status FakeWorkerQueue::FailTask(grpc::ServerContext* context,
                                       const v1::FailTaskRequest* request,
                                       v1::FailTaskResponse* response) {
  absl::MutexLock lock(&mu_);
  if (Fenced(request->task(), request->attempt(), request->lease_secret())) {
    return grpc::Status(grpc::StatusCode::ABORTED, "stale lease");
  }
  state_.live.erase(request->task());
  state_.failed.push_back(*request);
  state_.events.push_back(absl::StrCat("fail ", request->task(), " ", request->attempt(), " ",
                                       v1::FailTaskRequest::Kind_Name(request->kind())));
  response->set_requeued(request->kind() != v1::FailTaskRequest::PERMANENT);
  return grpc::Status::OK;
}

FakeServer::FakeServer(FakeWorkerQueue* service, int port) : service_(service) {
  grpc::ServerBuilder builder;
  builder.AddListeningPort(absl::StrCat("127.0.0.1:", port), grpc::InsecureServerCredentials(),
                           &port_);
  builder.RegisterService(service);
  server_ = builder.BuildAndStart();
}

FakeServer::~FakeServer() {
  service_->Stop();
  server_->Shutdown(absl::ToChronoTime(absl::Now() + absl::Seconds(1)));
}

std::string FakeServer::address() const { return absl::StrCat("127.0.0.1:", port_); }

}  // namespace tapsim::worker::testing
