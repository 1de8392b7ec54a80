// Conversions between the wire types (proto/tapsim/v1) and the domain types
// of sim/. The one place the two meet: handlers call FromProto on what
// arrives, work on domain values, and call ToProto on what leaves.
//
// FromProto of a spec refuses bad input with INVALID_ARGUMENT naming the
// field and its allowed range (sim::Validate's messages), so nothing invalid
// gets past the edge. Samples and summaries are measurements and convert
// without checks.
//
//   TAPSIM_ASSIGN_OR_RETURN(SubmittedSpec submitted, SubmittedFromProto(request.spec()));
//   std::string hash = sim::SpecHash(submitted.spec);
#ifndef TAPSIM_SERVER_PROTO_CONVERT_H_
#define TAPSIM_SERVER_PROTO_CONVERT_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "google/protobuf/duration.pb.h"
#include "google/protobuf/message.h"
#include "google/protobuf/timestamp.pb.h"
#include "proto/tapsim/v1/sweep.pb.h"
#include "proto/tapsim/v1/worker_queue.pb.h"
#include "sim/sweep/sample.h"
#include "sim/sweep/statistics.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::server {

// Limits on what describes a run without changing its physics.
inline constexpr size_t kMaxLabelLength = 1024;  // bytes
inline constexpr size_t kMaxTags = 32;
inline constexpr size_t kMaxTagLength = 64;  // bytes

// A spec as a user submits it: the physics (sim::SweepSpec, which the spec
// hash covers) and the label and tags beside it (which it does not).
struct SubmittedSpec {
  sim::SweepSpec spec;
  std::string label;
  std::vector<std::string> tags;
};

// The domain spec; label and tags are dropped. Runs sim::Validate. An enum
// left UNSPECIFIED (or holding a number this build does not know) is refused.
absl::StatusOr<sim::SweepSpec> FromProto(const tapsim::v1::SweepSpec& proto);
// The same, keeping label and tags, which are checked against the limits
// above (a tag: 1 to kMaxTagLength bytes, no whitespace).
absl::StatusOr<SubmittedSpec> SubmittedFromProto(const tapsim::v1::SweepSpec& proto);

// Every field set (enums never UNSPECIFIED); label and tags empty.
tapsim::v1::SweepSpec ToProto(const sim::SweepSpec& spec);
tapsim::v1::SweepSpec ToProto(const SubmittedSpec& submitted);

tapsim::v1::Estimate ToProto(const sim::Estimate& estimate);
sim::Estimate FromProto(const tapsim::v1::Estimate& proto);
tapsim::v1::Sample ToProto(const sim::Sample& sample);
sim::Sample FromProto(const tapsim::v1::Sample& proto);
// A PointSummary message has no packing: summary.final_packing is dropped
// (and left empty by FromProto). It travels in PointFinished only.
tapsim::v1::PointSummary ToProto(const sim::PointSummary& summary);
sim::PointSummary FromProto(const tapsim::v1::PointSummary& proto);
// The summary with its final packing, as a worker sends a finished point.
tapsim::v1::PointFinished PointFinishedToProto(const sim::PointSummary& summary);
sim::PointSummary FromProto(const tapsim::v1::PointFinished& proto);

// absl::Time and absl::Duration <-> the well-known types (nanosecond exact
// within their ranges).
google::protobuf::Timestamp ToProtoTime(absl::Time t);
absl::Time FromProtoTime(const google::protobuf::Timestamp& t);
google::protobuf::Duration ToProtoDuration(absl::Duration d);
absl::Duration FromProtoDuration(const google::protobuf::Duration& d);

// Any message in protobuf's JSON mapping: indented (or on one line), every
// field present (zeros too), lowerCamelCase names.
std::string MessageToJson(const google::protobuf::Message& message, bool indent = true);
// Parses `json` into `message`, strictly as SpecFromJson does; the error
// reads "<what> JSON: <field path>: <the parser's reason>".
absl::Status MessageFromJson(absl::string_view json, absl::string_view what,
                             google::protobuf::Message* message);

// Protobuf's JSON mapping of a spec. Parsing is strict: malformed JSON, an
// unknown field or a value of the wrong type is INVALID_ARGUMENT, with the
// parser's message naming the field. It does not validate the values (use
// FromProto for that).
absl::StatusOr<tapsim::v1::SweepSpec> SpecFromJson(absl::string_view json);
// Indented JSON with every field present (zeros too), lowerCamelCase names;
// SpecFromJson reads it back to an equal message.
std::string SpecToJson(const tapsim::v1::SweepSpec& spec);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_PROTO_CONVERT_H_
