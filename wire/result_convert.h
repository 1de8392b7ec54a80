// Conversions between the wire's measurements (Estimate, Sample,
// PointSummary of proto/tapsim/v1/sweep.proto) and sim/'s, and between
// absl's time types and protobuf's well-known ones. Measurements convert
// without checks.
#ifndef TAPSIM_WIRE_RESULT_CONVERT_H_
#define TAPSIM_WIRE_RESULT_CONVERT_H_

#include "absl/time/time.h"
#include "google/protobuf/duration.pb.h"
#include "google/protobuf/timestamp.pb.h"
#include "proto/tapsim/v1/sweep.pb.h"
#include "sim/sweep/sample.h"
#include "sim/sweep/statistics.h"

namespace tapsim::wire {

tapsim::v1::Estimate ToProto(const sim::Estimate& estimate);
sim::Estimate FromProto(const tapsim::v1::Estimate& proto);
tapsim::v1::Sample ToProto(const sim::Sample& sample);
sim::Sample FromProto(const tapsim::v1::Sample& proto);
// A PointSummary message has no packing: summary.final_packing is dropped
// (and left empty by FromProto). It travels in PointFinished only
// (wire/queue_convert.h).
tapsim::v1::PointSummary ToProto(const sim::PointSummary& summary);
sim::PointSummary FromProto(const tapsim::v1::PointSummary& proto);

// absl::Time and absl::Duration <-> the well-known types (nanosecond exact
// within their ranges).
google::protobuf::Timestamp ToProtoTime(absl::Time t);
absl::Time FromProtoTime(const google::protobuf::Timestamp& t);
google::protobuf::Duration ToProtoDuration(absl::Duration d);
absl::Duration FromProtoDuration(const google::protobuf::Duration& d);

}  // namespace tapsim::wire

#endif  // TAPSIM_WIRE_RESULT_CONVERT_H_
