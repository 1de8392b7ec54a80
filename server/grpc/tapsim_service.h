// The TapSim service (tapsim.proto) over ServiceCore: each handler turns the
// request into domain values, calls the core, and turns the result (or the
// absl::Status, through status_mapping) into the response. Synchronous
// handlers: WatchRun blocks its thread on the core's change notification,
// which reads plainer than a reactor with timers and costs one thread per
// open watch.
#ifndef TAPSIM_SERVER_GRPC_TAPSIM_SERVICE_H_
#define TAPSIM_SERVER_GRPC_TAPSIM_SERVICE_H_

#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "server/metrics.h"
#include "server/service_core.h"

namespace tapsim::server {

class TapSimService final : public tapsim::v1::TapSim::Service {
 public:
  // Neither is owned; `metrics` (may be null) counts and times every call.
  explicit TapSimService(ServiceCore* core, Metrics* metrics = nullptr)
      : core_(core), metrics_(metrics) {}

  grpc::Status SubmitSweep(grpc::ServerContext* context, const tapsim::v1::SubmitSweepRequest* req,
                           tapsim::v1::SubmitSweepResponse* resp) override;
  grpc::Status GetRun(grpc::ServerContext* context, const tapsim::v1::GetRunRequest* req,
                      tapsim::v1::Run* resp) override;
  grpc::Status ListRuns(grpc::ServerContext* context, const tapsim::v1::ListRunsRequest* req,
                        tapsim::v1::ListRunsResponse* resp) override;
  grpc::Status WatchRun(grpc::ServerContext* context, const tapsim::v1::WatchRunRequest* req,
                        grpc::ServerWriter<tapsim::v1::WatchRunEvent>* writer) override;
  grpc::Status CancelRun(grpc::ServerContext* context, const tapsim::v1::CancelRunRequest* req,
                         tapsim::v1::Run* resp) override;
  grpc::Status RetryRun(grpc::ServerContext* context, const tapsim::v1::RetryRunRequest* req,
                        tapsim::v1::Run* resp) override;
  grpc::Status GetResults(grpc::ServerContext* context, const tapsim::v1::GetResultsRequest* req,
                          tapsim::v1::GetResultsResponse* resp) override;
  grpc::Status GetPacking(grpc::ServerContext* context, const tapsim::v1::GetPackingRequest* req,
                          tapsim::v1::Packing* resp) override;

 private:
  ServiceCore* const core_;
  Metrics* const metrics_;
};

// The caller's "tapsim-owner" metadata, or "anonymous".
std::string OwnerOf(const grpc::ServerContext& context);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_GRPC_TAPSIM_SERVICE_H_
