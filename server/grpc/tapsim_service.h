// The TapSim service (tapsim.proto) over ServiceCore: each handler turns the
// request into domain values, calls the core, and turns the result (or the
// absl::Status, through status_mapping) into the response. Synchronous
// handlers: WatchRun blocks its thread on the core's change notification,
// which reads plainer than a reactor with timers and costs one thread per
// open watch; so at most `max_watches` are open at once, and one more is
// refused with RESOURCE_EXHAUSTED.
#ifndef TAPSIM_SERVER_GRPC_TAPSIM_SERVICE_H_
#define TAPSIM_SERVER_GRPC_TAPSIM_SERVICE_H_

#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "server/auth.h"
#include "server/metrics.h"
#include "server/service_core.h"
#include "server/watch_slots.h"

namespace tapsim::server {

class TapSimService final : public tapsim::v1::TapSim::Service {
 public:
  // None is owned; `metrics` (may be null) counts and times every call;
  // `auth` (null: every caller is an anonymous admin, as with --no-auth)
  // names the caller from its `authorization` metadata.
  // `max_watches`: WatchRun streams open at once (0: no cap).
  explicit TapSimService(ServiceCore* core, Metrics* metrics = nullptr,
                         const Authenticator* auth = nullptr, int max_watches = kDefaultMaxWatches)
      : core_(core), metrics_(metrics), auth_(auth), watch_slots_(max_watches) {}

  static constexpr int kDefaultMaxWatches = 64;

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
  template <typename Message, typename Call>
  grpc::Status AsCaller(const char* method, grpc::ServerContext& context, Message* resp,
                        Call&& call);

  ServiceCore* const core_;
  Metrics* const metrics_;
  const Authenticator* const auth_;
  WatchSlots watch_slots_;
};

// The caller of a gRPC call, from its `authorization: Bearer <token>`
// metadata; UNAUTHENTICATED without a valid one. A null `auth` names every
// caller an anonymous admin.
absl::StatusOr<Principal> CallerOf(const Authenticator* auth, const grpc::ServerContext& context);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_GRPC_TAPSIM_SERVICE_H_
