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

// CancelRun and RetryRun: a run by name that only its owner (or an admin)
// may change, one core call, the run after it.
absl::StatusOr<pb::Run> ChangeRun(ServiceCore& core, absl::string_view name, const Principal& who,
                                  Method method,
                                  absl::StatusOr<store::RunRecord> (ServiceCore::*op)(int64_t)) {
  TAPSIM_RETURN_IF_ERROR(Authorize(who, method));
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(name));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord before, core.GetRun(id));
  TAPSIM_RETURN_IF_ERROR(AuthorizeOwner(who, before.owner, name));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, (core.*op)(id));
  return RunToProto(core, run);
}

}  // namespace

absl::StatusOr<pb::SubmitSweepResponse> SubmitSweep(ServiceCore& core,
                                                    const pb::SubmitSweepRequest& req,
                                                    const Principal& who) {
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kSubmitSweep));
  SubmitRequest request;
  // Label, tags and preset are checked as text from outside (no control
  // characters, valid UTF-8) before anything is stored.
  TAPSIM_ASSIGN_OR_RETURN(request.submitted, wire::SubmittedFromClient(req.spec()));
  request.owner = who.user;
  request.request_id = req.request_id();
  request.force = req.force();
  TAPSIM_ASSIGN_OR_RETURN(SubmitResult result, core.Submit(request));
  pb::SubmitSweepResponse resp;
  TAPSIM_ASSIGN_OR_RETURN(*resp.mutable_run(), RunToProto(core, result.run));
  resp.set_existing(result.existing);
  return resp;
}

absl::StatusOr<pb::Run> GetRun(ServiceCore& core, absl::string_view name, const Principal& who) {
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kGetRun));
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(name));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, core.GetRun(id));
  return RunToProto(core, run);
}

absl::StatusOr<pb::Run> CancelRun(ServiceCore& core, absl::string_view name,
                                  const Principal& who) {
  return ChangeRun(core, name, who, Method::kCancelRun, &ServiceCore::CancelRun);
}

absl::StatusOr<pb::Run> RetryRun(ServiceCore& core, absl::string_view name, const Principal& who) {
  return ChangeRun(core, name, who, Method::kRetryRun, &ServiceCore::RetryRun);
}

absl::StatusOr<pb::ListRunsResponse> ListRuns(ServiceCore& core, const pb::ListRunsRequest& req,
                                              const Principal& who) {
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kListRuns));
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
                                                  const pb::GetResultsRequest& req,
                                                  const Principal& who) {
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kGetResults));
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
  TAPSIM_RETURN_IF_ERROR(CheckPageSize(req.page_size(), store::kMaxSamplePageSize, "page_size"));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, core.GetRun(id));
  pb::GetResultsResponse resp;
  TAPSIM_ASSIGN_OR_RETURN(*resp.mutable_run(), RunToProto(core, run));
  TAPSIM_ASSIGN_OR_RETURN(std::vector<sim::PointSummary> summaries, core.GetSummaries(id));
  for (const sim::PointSummary& s : summaries) {
    if (!req.has_point() || s.point == req.point().value()) *resp.add_summaries() = wire::ToProto(s);
  }
  if (!req.include_samples()) return resp;
  store::PageRequest page{req.page_size() == 0 ? kDefaultSamplePage : req.page_size(),
                          req.page_token()};
  std::optional<int> point;
  if (req.has_point()) point = req.point().value();
  TAPSIM_ASSIGN_OR_RETURN(store::SamplePage samples, core.GetSamples(id, point, page));
  for (const sim::Sample& s : samples.samples) *resp.add_samples() = wire::ToProto(s);
  resp.set_next_page_token(samples.next_page_token);
  return resp;
}

// Like GetResults, open to every reader (no owner check).
absl::StatusOr<pb::Packing> GetPacking(ServiceCore& core, const pb::GetPackingRequest& req,
                                       const Principal& who) {
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kGetPacking));
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(req.name()));
  TAPSIM_ASSIGN_OR_RETURN(store::PackingRecord packing, core.GetPacking(id, req.point()));
  return PackingToProto(id, packing);
}

}  // namespace tapsim::server::api
