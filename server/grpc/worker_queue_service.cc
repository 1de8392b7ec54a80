#include "server/grpc/worker_queue_service.h"

#include <functional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/grpc/tapsim_service.h"
#include "server/record_convert.h"
#include "wire/queue_convert.h"
#include "wire/status_mapping.h"
#include "util/status_macros.h"

namespace tapsim::server {
namespace pb = ::tapsim::v1;
namespace {

// The lease a write names, as `who` (the authenticated caller, to whom the
// lease must have been granted) sends it. The secret is never put in a
// message.
absl::StatusOr<store::LeaseToken> TokenOf(const Principal& who, const std::string& task,
                                          int64_t attempt, const std::string& secret) {
  TAPSIM_ASSIGN_OR_RETURN(auto ref, ParseTaskName(task));
  if (attempt < 1) return absl::InvalidArgumentError("attempt: must be the lease's attempt, >= 1");
  return store::LeaseToken{ref.first, ref.second, attempt, secret, who.user};
}

// One message of a task stream; fills `resp` and says whether the stream
// ends (the run was cancelled).
absl::StatusOr<bool> HandleOne(ServiceCore& core, const store::LeaseToken& token,
                               const pb::TaskStreamRequest& req, pb::TaskStreamResponse& resp) {
  pb::Ack* ack = resp.mutable_ack();
  ack->set_message_id(req.message_id());
  switch (req.payload_case()) {
    case pb::TaskStreamRequest::kSamples: {
      std::vector<sim::Sample> samples;
      samples.reserve(req.samples().samples_size());
      for (const pb::Sample& s : req.samples().samples()) samples.push_back(wire::FromProto(s));
      TAPSIM_ASSIGN_OR_RETURN(store::AppendResult r, core.AppendSamples(token, samples));
      ack->set_samples_stored(static_cast<int32_t>(r.inserted));
      ack->set_samples_duplicate(static_cast<int32_t>(r.duplicates));
      return false;
    }
    case pb::TaskStreamRequest::kCheckpoint: {
      pb::TaskCheckpointState state;
      if (!state.ParseFromString(req.checkpoint().state()) || state.run_state().empty()) {
        return absl::InvalidArgumentError(
            "checkpoint.state: not a serialized TaskCheckpointState with a run state");
      }
      TAPSIM_RETURN_IF_ERROR(
          core.SaveCheckpoint(token, req.checkpoint().state(), req.checkpoint().taps_done()));
      return false;
    }
    case pb::TaskStreamRequest::kHeartbeat: {
      const pb::Heartbeat& hb = req.heartbeat();
      TAPSIM_ASSIGN_OR_RETURN(HeartbeatReply reply, core.Heartbeat(token, hb.taps_done(),
                                                                   hb.current_point(),
                                                                   hb.taps_per_second()));
      if (reply.cancelled) {
        resp.mutable_cancel()->set_reason("the run was cancelled");
        return true;
      }
      *ack->mutable_lease_expire_time() = wire::ToProtoTime(reply.expires);
      return false;
    }
    case pb::TaskStreamRequest::kPointFinished:
      TAPSIM_RETURN_IF_ERROR(core.FinishPoint(token, wire::FromProto(req.point_finished())));
      return false;
    case pb::TaskStreamRequest::PAYLOAD_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError("payload: a task stream message needs samples, a checkpoint, "
                                    "a heartbeat or a finished point");
}

absl::Status DoStream(
    ServiceCore& core, const Principal& who,
    grpc::ServerReaderWriter<pb::TaskStreamResponse, pb::TaskStreamRequest>& stream) {
  pb::TaskStreamRequest req;
  std::optional<store::LeaseToken> token;
  bool release_sent = false;
  while (stream.Read(&req)) {
    TAPSIM_ASSIGN_OR_RETURN(store::LeaseToken t,
                            TokenOf(who, req.task(), req.attempt(), req.lease_secret()));
    if (token && (t.run_id != token->run_id || t.task_index != token->task_index ||
                  t.attempt != token->attempt || t.secret != token->secret)) {
      return absl::InvalidArgumentError("task: one stream carries one lease; open another stream");
    }
    token = t;
    pb::TaskStreamResponse resp;
    TAPSIM_ASSIGN_OR_RETURN(bool end, HandleOne(core, t, req, resp));
    if (!stream.Write(resp)) return absl::CancelledError("the worker went away");
    if (end) return absl::OkStatus();
    if (req.has_heartbeat() && core.draining() && !release_sent) {
      // The server is stopping: the worker checkpoints and gives the task
      // back (FailTask RELEASED) while this server still takes its writes.
      pb::TaskStreamResponse release;
      release.mutable_release()->set_reason("the server is shutting down");
      if (!stream.Write(release)) return absl::CancelledError("the worker went away");
      release_sent = true;
    }
  }
  return absl::OkStatus();
}

}  // namespace

// The caller of `context`, if it may make WorkerQueue call `method`. Its
// user is the identity a lease is bound to.
absl::StatusOr<Principal> WorkerQueueService::CallerFor(const grpc::ServerContext& context,
                                                        Method method) const {
  TAPSIM_ASSIGN_OR_RETURN(Principal who, CallerOf(auth_, context));
  TAPSIM_RETURN_IF_ERROR(Authorize(who, method));
  return who;
}

namespace {

// Each call counted under its method and the name of its status code, as
// TapSim's are.
grpc::Status Counted(Metrics* metrics, const char* method, Metrics::Kind kind,
                     const std::function<grpc::Status()>& call) {
  Metrics::Timer timer(metrics, "grpc", method, kind);
  const grpc::Status st = call();
  timer.Done(absl::StatusCodeToString(static_cast<absl::StatusCode>(st.error_code())));
  return st;
}

}  // namespace

grpc::Status WorkerQueueService::LeaseTask(grpc::ServerContext* context,
                                           const pb::LeaseTaskRequest* req,
                                           pb::LeaseTaskResponse* resp) {
  return Counted(metrics_, "LeaseTask", Metrics::kRequest,
                 [&] { return DoLeaseTask(context, req, resp); });
}

grpc::Status WorkerQueueService::TaskStream(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<pb::TaskStreamResponse, pb::TaskStreamRequest>* stream) {
  return Counted(metrics_, "TaskStream", Metrics::kStream,
                 [&] { return DoTaskStream(context, stream); });
}

grpc::Status WorkerQueueService::CompleteTask(grpc::ServerContext* context,
                                              const pb::CompleteTaskRequest* req,
                                              pb::CompleteTaskResponse*) {
  return Counted(metrics_, "CompleteTask", Metrics::kRequest,
                 [&] { return DoCompleteTask(context, req); });
}

grpc::Status WorkerQueueService::FailTask(grpc::ServerContext* context,
                                          const pb::FailTaskRequest* req,
                                          pb::FailTaskResponse* resp) {
  return Counted(metrics_, "FailTask", Metrics::kRequest,
                 [&] { return DoFailTask(context, req, resp); });
}

grpc::Status WorkerQueueService::DoLeaseTask(grpc::ServerContext* context,
                                             const pb::LeaseTaskRequest* req,
                                             pb::LeaseTaskResponse* resp) {
  const absl::StatusOr<Principal> who = CallerFor(*context, Method::kLeaseTask);
  if (!who.ok()) return wire::ToGrpcStatus(who.status());
  absl::Duration wait = absl::Seconds(30);
  if (req->has_wait()) wait = wire::FromProtoDuration(req->wait());
  const absl::Time deadline = absl::Now() + std::min(wait, absl::Seconds(30));
  // Short polls, so that a worker that hangs up (shutting down) frees its
  // handler thread within a second.
  while (true) {
    const absl::Duration slice = std::min(absl::Seconds(1), deadline - absl::Now());
    auto grant = core_->LeaseTask(who->user, req->worker(),
                                  std::max(slice, absl::Milliseconds(1)));
    if (!grant.ok()) return wire::ToGrpcStatus(grant.status());
    if (grant->has_value()) {
      if (context->IsCancelled()) {
        // Nobody will run it: give it straight back.
        (void)core_->FailTask((*grant)->lease.token, FailKind::kReleased, "");
        return grpc::Status(grpc::StatusCode::CANCELLED, "the worker went away");
      }
      *resp->mutable_lease() = LeaseToProto(**grant);
      return grpc::Status::OK;
    }
    if (context->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
    if (absl::Now() >= deadline) return grpc::Status::OK;
  }
}

grpc::Status WorkerQueueService::DoTaskStream(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<pb::TaskStreamResponse, pb::TaskStreamRequest>* stream) {
  const absl::StatusOr<Principal> who = CallerFor(*context, Method::kTaskStream);
  if (!who.ok()) return wire::ToGrpcStatus(who.status());
  return wire::ToGrpcStatus(DoStream(*core_, *who, *stream));
}

grpc::Status WorkerQueueService::DoCompleteTask(grpc::ServerContext* context,
                                                const pb::CompleteTaskRequest* req) {
  const absl::StatusOr<Principal> who = CallerFor(*context, Method::kCompleteTask);
  if (!who.ok()) return wire::ToGrpcStatus(who.status());
  auto token = TokenOf(*who, req->task(), req->attempt(), req->lease_secret());
  if (!token.ok()) return wire::ToGrpcStatus(token.status());
  std::vector<sim::PointSummary> summaries;
  for (const pb::PointSummary& s : req->summaries()) summaries.push_back(wire::FromProto(s));
  return wire::ToGrpcStatus(core_->CompleteTask(*token, summaries, req->taps_done()));
}

grpc::Status WorkerQueueService::DoFailTask(grpc::ServerContext* context,
                                            const pb::FailTaskRequest* req,
                                            pb::FailTaskResponse* resp) {
  const absl::StatusOr<Principal> who = CallerFor(*context, Method::kFailTask);
  if (!who.ok()) return wire::ToGrpcStatus(who.status());
  auto token = TokenOf(*who, req->task(), req->attempt(), req->lease_secret());
  if (!token.ok()) return wire::ToGrpcStatus(token.status());
  FailKind kind;
  switch (req->kind()) {
    case pb::FailTaskRequest::PERMANENT:
      kind = FailKind::kPermanent;
      break;
    case pb::FailTaskRequest::TRANSIENT:
      kind = FailKind::kTransient;
      break;
    case pb::FailTaskRequest::RELEASED:
      kind = FailKind::kReleased;
      break;
    default:
      return wire::ToGrpcStatus(
          absl::InvalidArgumentError("kind: must be PERMANENT, TRANSIENT or RELEASED"));
  }
  auto requeued = core_->FailTask(*token, kind, req->error());
  if (!requeued.ok()) return wire::ToGrpcStatus(requeued.status());
  resp->set_requeued(*requeued);
  return grpc::Status::OK;
}

}  // namespace tapsim::server
