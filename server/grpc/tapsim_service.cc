#include "server/grpc/tapsim_service.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/api.h"
#include "server/record_convert.h"
#include "wire/status_mapping.h"
#include "util/status_macros.h"

namespace tapsim::server {
namespace pb = ::tapsim::v1;
namespace {

// A response message from an api:: call, or its error; counted and timed.
template <typename Message>
grpc::Status Reply(Metrics::Timer& timer, absl::StatusOr<Message> result, Message* resp) {
  if (result.ok()) *resp = *std::move(result);
  timer.Done(absl::StatusCodeToString(result.status().code()));
  return wire::ToGrpcStatus(result.status());
}

absl::Status DoWatch(ServiceCore& core, const Authenticator* auth, WatchSlots& slots,
                     grpc::ServerContext& ctx, const pb::WatchRunRequest& req,
                     grpc::ServerWriter<pb::WatchRunEvent>& writer) {
  TAPSIM_ASSIGN_OR_RETURN(Principal who, CallerOf(auth, ctx));
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kWatchRun));
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
  // Held until the stream ends.
  TAPSIM_ASSIGN_OR_RETURN(const WatchSlots::Slot slot, slots.Acquire("--max-grpc-watches"));
  TAPSIM_ASSIGN_OR_RETURN(std::unique_ptr<RunWatch> watch,
                          core.Watch(id, req.after_seq(), req.include_samples()));
  while (!watch->done()) {
    if (ctx.IsCancelled()) return absl::CancelledError("the watcher went away");
    if (core.draining() && !watch->done()) {
      // Hand the watcher to the restarted server: it resumes with after_seq.
      return absl::UnavailableError("the server is shutting down; watch again with after_seq");
    }
    TAPSIM_ASSIGN_OR_RETURN(std::vector<WatchUpdate> updates,
                            watch->Next(absl::Now() + absl::Milliseconds(500)));
    for (const WatchUpdate& u : updates) {
      TAPSIM_ASSIGN_OR_RETURN(pb::WatchRunEvent event, WatchUpdateToProto(core, id, u));
      if (!writer.Write(event)) return absl::CancelledError("the watcher went away");
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Principal> CallerOf(const Authenticator* auth, const grpc::ServerContext& context) {
  if (auth == nullptr) return Principal{"anonymous", Role::kAdmin};
  const auto& md = context.client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) return auth->Authenticate("");
  return auth->Authenticate(absl::string_view(it->second.data(), it->second.size()));
}

// Authenticates the caller of `context`, then runs `call` (an api:: call) as
// it; counted and timed.
template <typename Message, typename Call>
grpc::Status TapSimService::AsCaller(const char* method, grpc::ServerContext& context,
                                     Message* resp, Call&& call) {
  Metrics::Timer timer(metrics_, "grpc", method);
  absl::StatusOr<Principal> who = CallerOf(auth_, context);
  if (!who.ok()) return Reply<Message>(timer, who.status(), resp);
  return Reply<Message>(timer, call(*who), resp);
}

grpc::Status TapSimService::SubmitSweep(grpc::ServerContext* context,
                                        const pb::SubmitSweepRequest* req,
                                        pb::SubmitSweepResponse* resp) {
  return AsCaller("SubmitSweep", *context, resp,
                  [&](const Principal& who) { return api::SubmitSweep(*core_, *req, who); });
}

grpc::Status TapSimService::GetRun(grpc::ServerContext* context, const pb::GetRunRequest* req,
                                   pb::Run* resp) {
  return AsCaller("GetRun", *context, resp,
                  [&](const Principal& who) { return api::GetRun(*core_, req->name(), who); });
}

grpc::Status TapSimService::ListRuns(grpc::ServerContext* context, const pb::ListRunsRequest* req,
                                     pb::ListRunsResponse* resp) {
  return AsCaller("ListRuns", *context, resp,
                  [&](const Principal& who) { return api::ListRuns(*core_, *req, who); });
}

grpc::Status TapSimService::WatchRun(grpc::ServerContext* context, const pb::WatchRunRequest* req,
                                     grpc::ServerWriter<pb::WatchRunEvent>* writer) {
  Metrics::Timer timer(metrics_, "grpc", "WatchRun", Metrics::kStream);
  const absl::Status st = DoWatch(*core_, auth_, watch_slots_, *context, *req, *writer);
  timer.Done(absl::StatusCodeToString(st.code()));
  return wire::ToGrpcStatus(st);
}

grpc::Status TapSimService::CancelRun(grpc::ServerContext* context, const pb::CancelRunRequest* req,
                                      pb::Run* resp) {
  return AsCaller("CancelRun", *context, resp,
                  [&](const Principal& who) { return api::CancelRun(*core_, req->name(), who); });
}

grpc::Status TapSimService::RetryRun(grpc::ServerContext* context, const pb::RetryRunRequest* req,
                                     pb::Run* resp) {
  return AsCaller("RetryRun", *context, resp,
                  [&](const Principal& who) { return api::RetryRun(*core_, req->name(), who); });
}

grpc::Status TapSimService::GetResults(grpc::ServerContext* context,
                                       const pb::GetResultsRequest* req,
                                       pb::GetResultsResponse* resp) {
  return AsCaller("GetResults", *context, resp,
                  [&](const Principal& who) { return api::GetResults(*core_, *req, who); });
}

grpc::Status TapSimService::GetPacking(grpc::ServerContext* context,
                                       const pb::GetPackingRequest* req, pb::Packing* resp) {
  return AsCaller("GetPacking", *context, resp,
                  [&](const Principal& who) { return api::GetPacking(*core_, *req, who); });
}

}  // namespace tapsim::server
