#include "server/grpc/tapsim_service.h"

#include "absl/strings/str_cat.h"
#include "server/record_convert.h"
#include "server/status_mapping.h"
#include "util/status_macros.h"

namespace tapsim::server {
namespace pb = ::tapsim::v1;
namespace {

constexpr int kDefaultRunPage = 50;
constexpr int kDefaultSamplePage = 10000;

absl::Status CheckPageSize(int size, int max, absl::string_view field) {
  if (size < 0 || size > max) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": must be 0 (the default) to ", max, ", got ", size));
  }
  return absl::OkStatus();
}

absl::Status DoSubmit(ServiceCore& core, const grpc::ServerContext& ctx,
                      const pb::SubmitSweepRequest& req, pb::SubmitSweepResponse& resp) {
  SubmitRequest request;
  TAPSIM_ASSIGN_OR_RETURN(request.submitted, SubmittedFromProto(req.spec()));
  request.owner = OwnerOf(ctx);
  request.request_id = req.request_id();
  request.force = req.force();
  TAPSIM_ASSIGN_OR_RETURN(SubmitResult result, core.Submit(request));
  TAPSIM_ASSIGN_OR_RETURN(*resp.mutable_run(), RunToProto(core, result.run));
  resp.set_existing(result.existing);
  return absl::OkStatus();
}

// GetRun, CancelRun and RetryRun: a run by name, one core call, the run after it.
absl::Status DoOnRun(ServiceCore& core, const std::string& name,
                     absl::StatusOr<store::RunRecord> (ServiceCore::*op)(int64_t),
                     pb::Run& resp) {
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(name));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, (core.*op)(id));
  TAPSIM_ASSIGN_OR_RETURN(resp, RunToProto(core, run));
  return absl::OkStatus();
}

absl::Status DoList(ServiceCore& core, const pb::ListRunsRequest& req, pb::ListRunsResponse& resp) {
  TAPSIM_RETURN_IF_ERROR(CheckPageSize(req.page_size(), store::kMaxRunPageSize, "page_size"));
  store::PageRequest page{req.page_size() == 0 ? kDefaultRunPage : req.page_size(),
                          req.page_token()};
  TAPSIM_ASSIGN_OR_RETURN(store::RunPage runs, core.ListRuns(req.filter(), page));
  for (const store::RunRecord& r : runs.runs) {
    TAPSIM_ASSIGN_OR_RETURN(*resp.add_runs(), RunToProto(core, r));
  }
  resp.set_next_page_token(runs.next_page_token);
  return absl::OkStatus();
}

absl::Status DoResults(ServiceCore& core, const pb::GetResultsRequest& req,
                       pb::GetResultsResponse& resp) {
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
  TAPSIM_RETURN_IF_ERROR(CheckPageSize(req.page_size(), store::kMaxSamplePageSize, "page_size"));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, core.GetRun(id));
  TAPSIM_ASSIGN_OR_RETURN(*resp.mutable_run(), RunToProto(core, run));
  TAPSIM_ASSIGN_OR_RETURN(std::vector<sim::PointSummary> summaries, core.GetSummaries(id));
  for (const sim::PointSummary& s : summaries) {
    if (!req.has_point() || s.point == req.point()) *resp.add_summaries() = ToProto(s);
  }
  if (!req.include_samples()) return absl::OkStatus();
  store::PageRequest page{req.page_size() == 0 ? kDefaultSamplePage : req.page_size(),
                          req.page_token()};
  std::optional<int> point;
  if (req.has_point()) point = req.point();
  TAPSIM_ASSIGN_OR_RETURN(store::SamplePage samples, core.GetSamples(id, point, page));
  for (const sim::Sample& s : samples.samples) *resp.add_samples() = ToProto(s);
  resp.set_next_page_token(samples.next_page_token);
  return absl::OkStatus();
}

// Like GetResults, open to every caller (no owner check).
absl::Status DoPacking(ServiceCore& core, const pb::GetPackingRequest& req, pb::Packing& resp) {
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
  TAPSIM_ASSIGN_OR_RETURN(store::PackingRecord packing, core.GetPacking(id, req.point()));
  resp = PackingToProto(id, packing);
  return absl::OkStatus();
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
  return ToGrpcStatus(DoSubmit(*core_, *context, *req, *resp));
}

grpc::Status TapSimService::GetRun(grpc::ServerContext*, const pb::GetRunRequest* req,
                                   pb::Run* resp) {
  return ToGrpcStatus(DoOnRun(*core_, req->name(), &ServiceCore::GetRun, *resp));
}

grpc::Status TapSimService::ListRuns(grpc::ServerContext*, const pb::ListRunsRequest* req,
                                     pb::ListRunsResponse* resp) {
  return ToGrpcStatus(DoList(*core_, *req, *resp));
}

grpc::Status TapSimService::WatchRun(grpc::ServerContext* context, const pb::WatchRunRequest* req,
                                     grpc::ServerWriter<pb::WatchRunEvent>* writer) {
  return ToGrpcStatus(DoWatch(*core_, *context, *req, *writer));
}

grpc::Status TapSimService::CancelRun(grpc::ServerContext*, const pb::CancelRunRequest* req,
                                      pb::Run* resp) {
  return ToGrpcStatus(DoOnRun(*core_, req->name(), &ServiceCore::CancelRun, *resp));
}

grpc::Status TapSimService::RetryRun(grpc::ServerContext*, const pb::RetryRunRequest* req,
                                     pb::Run* resp) {
  return ToGrpcStatus(DoOnRun(*core_, req->name(), &ServiceCore::RetryRun, *resp));
}

grpc::Status TapSimService::GetResults(grpc::ServerContext*, const pb::GetResultsRequest* req,
                                       pb::GetResultsResponse* resp) {
  return ToGrpcStatus(DoResults(*core_, *req, *resp));
}

grpc::Status TapSimService::GetPacking(grpc::ServerContext*, const pb::GetPackingRequest* req,
                                       pb::Packing* resp) {
  return ToGrpcStatus(DoPacking(*core_, *req, *resp));
}

}  // namespace tapsim::server
