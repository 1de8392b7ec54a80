// The TapSim API's calls over ServiceCore, shared by its two faces: the gRPC
// service (grpc/tapsim_service.cc) and the REST/JSON one (http/rest_server.cc).
// Each takes the request message and returns the response message of
// tapsim.proto, or the absl::Status that status_mapping turns into a gRPC or
// HTTP code. Each takes the authenticated caller (server/auth.h) and checks
// its role first (and, for cancel and retry, that it owns the run): the one
// place the policy is applied, whichever face the call came through.
// Watching is not here: each face streams in its own way, over
// ServiceCore::Watch and WatchUpdateToProto, after Authorize(kWatchRun).
#ifndef TAPSIM_SERVER_API_H_
#define TAPSIM_SERVER_API_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "proto/tapsim/v1/tapsim.pb.h"
#include "server/auth.h"
#include "server/service_core.h"

namespace tapsim::server::api {

// Page sizes when a request gives none (0).
inline constexpr int kDefaultRunPage = 50;
inline constexpr int kDefaultSamplePage = 10000;

// The run's owner is `who.user`.
absl::StatusOr<tapsim::v1::SubmitSweepResponse> SubmitSweep(
    ServiceCore& core, const tapsim::v1::SubmitSweepRequest& req, const Principal& who);
absl::StatusOr<tapsim::v1::Run> GetRun(ServiceCore& core, absl::string_view name,
                                       const Principal& who);
absl::StatusOr<tapsim::v1::Run> CancelRun(ServiceCore& core, absl::string_view name,
                                          const Principal& who);
absl::StatusOr<tapsim::v1::Run> RetryRun(ServiceCore& core, absl::string_view name,
                                         const Principal& who);
absl::StatusOr<tapsim::v1::ListRunsResponse> ListRuns(ServiceCore& core,
                                                      const tapsim::v1::ListRunsRequest& req,
                                                      const Principal& who);
absl::StatusOr<tapsim::v1::GetResultsResponse> GetResults(ServiceCore& core,
                                                          const tapsim::v1::GetResultsRequest& req,
                                                          const Principal& who);
absl::StatusOr<tapsim::v1::Packing> GetPacking(ServiceCore& core,
                                               const tapsim::v1::GetPackingRequest& req,
                                               const Principal& who);

}  // namespace tapsim::server::api

#endif  // TAPSIM_SERVER_API_H_
