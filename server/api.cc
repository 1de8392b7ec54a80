#include "server/api.h"

#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/record_convert.h"
#include "util/status_macros.h"

namespace tapsim::server::api {
namespace pb = ::tapsim::v1;
namespace {

absl::Status CheckPageSize(int size, int max, absl::string_view field) {
  if (size < 0 || size > max) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": must be 0 (the default) to ", max, ", got ", size));
  }
  return absl::OkStatus();
}

// GetRun, CancelRun and RetryRun: a run by name, one core call, the run after it.
absl::StatusOr<pb::Run> OnRun(ServiceCore& core, absl::string_view name,
                              absl::StatusOr<store::RunRecord> (ServiceCore::*op)(int64_t)) {
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(name));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, (core.*op)(id));
  return RunToProto(core, run);
}

}  // namespace

absl::StatusOr<pb::SubmitSweepResponse> SubmitSweep(ServiceCore& core,
                                                    const pb::SubmitSweepRequest& req,
                                                    absl::string_view owner) {
  SubmitRequest request;
  TAPSIM_ASSIGN_OR_RETURN(request.submitted, wire::SubmittedFromProto(req.spec()));
  request.owner = std::string(owner);
  request.request_id = req.request_id();
  request.force = req.force();
  TAPSIM_ASSIGN_OR_RETURN(SubmitResult result, core.Submit(request));
  pb::SubmitSweepResponse resp;
  TAPSIM_ASSIGN_OR_RETURN(*resp.mutable_run(), RunToProto(core, result.run));
  resp.set_existing(result.existing);
  return resp;
}

absl::StatusOr<pb::Run> GetRun(ServiceCore& core, absl::string_view name) {
  return OnRun(core, name, &ServiceCore::GetRun);
}

absl::StatusOr<pb::Run> CancelRun(ServiceCore& core, absl::string_view name) {
  return OnRun(core, name, &ServiceCore::CancelRun);
}

absl::StatusOr<pb::Run> RetryRun(ServiceCore& core, absl::string_view name) {
  return OnRun(core, name, &ServiceCore::RetryRun);
}

absl::StatusOr<pb::ListRunsResponse> ListRuns(ServiceCore& core, const pb::ListRunsRequest& req) {
  TAPSIM_RETURN_IF_ERROR(CheckPageSize(req.page_size(), store::kMaxRunPageSize, "page_size"));
  store::PageRequest page{req.page_size() == 0 ? kDefaultRunPage : req.page_size(),
                          req.page_token()};
  TAPSIM_ASSIGN_OR_RETURN(store::RunPage runs, core.ListRuns(req.filter(), page));
  pb::ListRunsResponse resp;
  for (const store::RunRecord& r : runs.runs) {
    TAPSIM_ASSIGN_OR_RETURN(*resp.add_runs(), RunToProto(core, r));
  }
  resp.set_next_page_token(runs.next_page_token);
  return resp;
}

absl::StatusOr<pb::GetResultsResponse> GetResults(ServiceCore& core,
                                                  const pb::GetResultsRequest& req) {
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
  TAPSIM_RETURN_IF_ERROR(CheckPageSize(req.page_size(), store::kMaxSamplePageSize, "page_size"));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, core.GetRun(id));
  pb::GetResultsResponse resp;
  TAPSIM_ASSIGN_OR_RETURN(*resp.mutable_run(), RunToProto(core, run));
  TAPSIM_ASSIGN_OR_RETURN(std::vector<sim::PointSummary> summaries, core.GetSummaries(id));
  for (const sim::PointSummary& s : summaries) {
    if (!req.has_point() || s.point == req.point()) *resp.add_summaries() = wire::ToProto(s);
  }
  if (!req.include_samples()) return resp;
  store::PageRequest page{req.page_size() == 0 ? kDefaultSamplePage : req.page_size(),
                          req.page_token()};
  std::optional<int> point;
  if (req.has_point()) point = req.point();
  TAPSIM_ASSIGN_OR_RETURN(store::SamplePage samples, core.GetSamples(id, point, page));
  for (const sim::Sample& s : samples.samples) *resp.add_samples() = wire::ToProto(s);
  resp.set_next_page_token(samples.next_page_token);
  return resp;
}

// Like GetResults, open to every caller (no owner check).
absl::StatusOr<pb::Packing> GetPacking(ServiceCore& core, const pb::GetPackingRequest& req) {
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
  TAPSIM_ASSIGN_OR_RETURN(store::PackingRecord packing, core.GetPacking(id, req.point()));
  return PackingToProto(id, packing);
}

}  // namespace tapsim::server::api
