// The WorkerQueue service (worker_queue.proto) over ServiceCore. Thin, as
// TapSimService: requests to domain values, the core, statuses mapped in
// status_mapping. Synchronous handlers: LeaseTask long-polls on the core's
// change notification, and a TaskStream handles its messages in order on one
// thread (so a checkpoint is never stored ahead of the samples before it).
#ifndef TAPSIM_SERVER_GRPC_WORKER_QUEUE_SERVICE_H_
#define TAPSIM_SERVER_GRPC_WORKER_QUEUE_SERVICE_H_

#include "proto/tapsim/v1/worker_queue.grpc.pb.h"
#include "server/auth.h"
#include "server/metrics.h"
#include "server/service_core.h"

namespace tapsim::server {

class WorkerQueueService final : public tapsim::v1::WorkerQueue::Service {
 public:
  // Neither is owned. `auth` (null: every caller is an anonymous admin, as
  // with --no-auth) names the caller; only the worker and admin roles may
  // call this service.
  // `metrics` (may be null) counts every call: the unary ones as requests,
  // TaskStream as a stream.
  explicit WorkerQueueService(ServiceCore* core, const Authenticator* auth = nullptr,
                              Metrics* metrics = nullptr)
      : core_(core), auth_(auth), metrics_(metrics) {}

  grpc::Status LeaseTask(grpc::ServerContext* context, const tapsim::v1::LeaseTaskRequest* req,
                         tapsim::v1::LeaseTaskResponse* resp) override;
  grpc::Status TaskStream(grpc::ServerContext* context,
                          grpc::ServerReaderWriter<tapsim::v1::TaskStreamResponse,
                                                   tapsim::v1::TaskStreamRequest>* stream) override;
  grpc::Status CompleteTask(grpc::ServerContext* context,
                            const tapsim::v1::CompleteTaskRequest* req,
                            tapsim::v1::CompleteTaskResponse* resp) override;
  grpc::Status FailTask(grpc::ServerContext* context, const tapsim::v1::FailTaskRequest* req,
                        tapsim::v1::FailTaskResponse* resp) override;

 private:
  absl::StatusOr<Principal> CallerFor(const grpc::ServerContext& context, Method method) const;
  // The calls themselves, timed and counted by the overrides above.
  grpc::Status DoLeaseTask(grpc::ServerContext* context, const tapsim::v1::LeaseTaskRequest* req,
                           tapsim::v1::LeaseTaskResponse* resp);
  grpc::Status DoTaskStream(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<tapsim::v1::TaskStreamResponse, tapsim::v1::TaskStreamRequest>*
          stream);
  grpc::Status DoCompleteTask(grpc::ServerContext* context,
                              const tapsim::v1::CompleteTaskRequest* req);
  grpc::Status DoFailTask(grpc::ServerContext* context, const tapsim::v1::FailTaskRequest* req,
                          tapsim::v1::FailTaskResponse* resp);

  ServiceCore* const core_;
  const Authenticator* const auth_;
  Metrics* const metrics_;
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_GRPC_WORKER_QUEUE_SERVICE_H_
