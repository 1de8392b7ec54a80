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

absl::Status DoWatch(ServiceCore& core, grpc::ServerContext& ctx, const pb::WatchRunRequest& req,
                     grpc::ServerWriter<pb::WatchRunEvent>& writer) {
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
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

std::string OwnerOf(const grpc::ServerContext& context) {
  const auto& md = context.client_metadata();
  auto it = md.find("tapsim-owner");
  if (it == md.end() || it->second.empty()) return "anonymous";
  return std::string(it->second.data(), std::min<size_t>(it->second.size(), 256));
}

grpc::Status TapSimService::SubmitSweep(grpc::ServerContext* context,
                                        const pb::SubmitSweepRequest* req,
                                        pb::SubmitSweepResponse* resp) {
  Metrics::Timer timer(metrics_, "grpc", "SubmitSweep");
  return Reply(timer, api::SubmitSweep(*core_, *req, OwnerOf(*context)), resp);
}

grpc::Status TapSimService::GetRun(grpc::ServerContext*, const pb::GetRunRequest* req,
                                   pb::Run* resp) {
  Metrics::Timer timer(metrics_, "grpc", "GetRun");
  return Reply(timer, api::GetRun(*core_, req->name()), resp);
}

grpc::Status TapSimService::ListRuns(grpc::ServerContext*, const pb::ListRunsRequest* req,
                                     pb::ListRunsResponse* resp) {
  Metrics::Timer timer(metrics_, "grpc", "ListRuns");
  return Reply(timer, api::ListRuns(*core_, *req), resp);
}

grpc::Status TapSimService::WatchRun(grpc::ServerContext* context, const pb::WatchRunRequest* req,
                                     grpc::ServerWriter<pb::WatchRunEvent>* writer) {
  Metrics::Timer timer(metrics_, "grpc", "WatchRun");
  const absl::Status st = DoWatch(*core_, *context, *req, *writer);
  timer.Done(absl::StatusCodeToString(st.code()));
  return wire::ToGrpcStatus(st);
}

grpc::Status TapSimService::CancelRun(grpc::ServerContext*, const pb::CancelRunRequest* req,
                                      pb::Run* resp) {
  Metrics::Timer timer(metrics_, "grpc", "CancelRun");
  return Reply(timer, api::CancelRun(*core_, req->name()), resp);
}

grpc::Status TapSimService::RetryRun(grpc::ServerContext*, const pb::RetryRunRequest* req,
                                     pb::Run* resp) {
  Metrics::Timer timer(metrics_, "grpc", "RetryRun");
  return Reply(timer, api::RetryRun(*core_, req->name()), resp);
}

grpc::Status TapSimService::GetResults(grpc::ServerContext*, const pb::GetResultsRequest* req,
                                       pb::GetResultsResponse* resp) {
  Metrics::Timer timer(metrics_, "grpc", "GetResults");
  return Reply(timer, api::GetResults(*core_, *req), resp);
}

grpc::Status TapSimService::GetPacking(grpc::ServerContext*, const pb::GetPackingRequest* req,
                                       pb::Packing* resp) {
  Metrics::Timer timer(metrics_, "grpc", "GetPacking");
  return Reply(timer, api::GetPacking(*core_, *req), resp);
}

}  // namespace tapsim::server
