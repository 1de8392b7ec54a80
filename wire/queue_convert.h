// Conversions of the worker-queue messages (proto/tapsim/v1/worker_queue.proto)
// that carry domain values: a finished point with its final packing. Only
// the worker and the WorkerQueue face need them, so they live apart from the
// spec and result conversions.
#ifndef TAPSIM_WIRE_QUEUE_CONVERT_H_
#define TAPSIM_WIRE_QUEUE_CONVERT_H_

#include "proto/tapsim/v1/worker_queue.pb.h"
#include "sim/sweep/sample.h"

namespace tapsim::wire {

// The summary with its final packing, as a worker sends a finished point.
tapsim::v1::PointFinished PointFinishedToProto(const sim::PointSummary& summary);
sim::PointSummary FromProto(const tapsim::v1::PointFinished& proto);

}  // namespace tapsim::wire

#endif  // TAPSIM_WIRE_QUEUE_CONVERT_H_
