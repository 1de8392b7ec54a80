// Conversions between the wire's sweep spec (proto/tapsim/v1/sweep.proto) and
// the domain spec of sim/. Handlers call FromProto on what arrives, work on
// domain values, and call ToProto on what leaves.
//
// FromProto of a spec refuses bad input with INVALID_ARGUMENT naming the
// field and its allowed range (sim::Validate's messages), so nothing invalid
// gets past the edge.
//
//   TAPSIM_ASSIGN_OR_RETURN(SubmittedSpec submitted, SubmittedFromProto(request.spec()));
//   std::string hash = sim::SpecHash(submitted.spec);
#ifndef TAPSIM_WIRE_SPEC_CONVERT_H_
#define TAPSIM_WIRE_SPEC_CONVERT_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "proto/tapsim/v1/sweep.pb.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::wire {

// Limits on what describes a run without changing its physics.
inline constexpr size_t kMaxLabelLength = 1024;  // bytes
inline constexpr size_t kMaxTags = 32;
inline constexpr size_t kMaxTagLength = 64;  // bytes
inline constexpr size_t kMaxPresetLength = 64;  // bytes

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
// SubmittedFromProto for a spec that arrives from a client, to be stored:
// label, tags and preset must also be valid UTF-8 with no control character
// (util/text.h CheckText; the preset at most kMaxPresetLength bytes), so
// that nothing stored can break a listing or write escape sequences to a
// terminal. (A stored spec is read back with SubmittedFromProto: a run
// stored before these checks stays readable.)
absl::StatusOr<SubmittedSpec> SubmittedFromClient(const tapsim::v1::SweepSpec& proto);

// Every field set (enums never UNSPECIFIED); label and tags empty.
tapsim::v1::SweepSpec ToProto(const sim::SweepSpec& spec);
tapsim::v1::SweepSpec ToProto(const SubmittedSpec& submitted);

}  // namespace tapsim::wire

#endif  // TAPSIM_WIRE_SPEC_CONVERT_H_
