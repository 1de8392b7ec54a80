// The service's records on the wire: store::RunRecord -> tapsim.v1.Run,
// TaskProgressInfo -> TaskProgress, watch updates -> WatchRunEvent,
// grants -> Lease, stored packings -> Packing. Used by the gRPC face (and the REST face, which speaks
// protobuf's JSON mapping of the same messages). Time conversions and the
// spec's are in proto_convert.h.
#ifndef TAPSIM_SERVER_RECORD_CONVERT_H_
#define TAPSIM_SERVER_RECORD_CONVERT_H_

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "proto/tapsim/v1/tapsim.pb.h"
#include "proto/tapsim/v1/worker_queue.pb.h"
#include "server/service_core.h"

namespace tapsim::server {

// Needs the run's spec, which `core` parses (DATA_LOSS if unreadable).
absl::StatusOr<tapsim::v1::Run> RunToProto(ServiceCore& core, const store::RunRecord& run);
tapsim::v1::TaskProgress TaskProgressToProto(int64_t run_id, const TaskProgressInfo& info);
absl::StatusOr<tapsim::v1::WatchRunEvent> WatchUpdateToProto(ServiceCore& core, int64_t run_id,
                                                             const WatchUpdate& update);
tapsim::v1::Lease LeaseToProto(const LeaseGrant& grant);
tapsim::v1::Packing PackingToProto(int64_t run_id, const store::PackingRecord& packing);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_RECORD_CONVERT_H_
