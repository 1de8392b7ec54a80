// Protobuf's JSON mapping, as tapsim speaks it: the REST face, `--spec
// FILE.json` and `--format json` all go through here.
#ifndef TAPSIM_WIRE_JSON_H_
#define TAPSIM_WIRE_JSON_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/message.h"
#include "proto/tapsim/v1/sweep.pb.h"

namespace tapsim::wire {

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
// FromProto of wire/spec_convert.h for that).
absl::StatusOr<tapsim::v1::SweepSpec> SpecFromJson(absl::string_view json);
// Indented JSON with every field present (zeros too), lowerCamelCase names;
// SpecFromJson reads it back to an equal message.
std::string SpecToJson(const tapsim::v1::SweepSpec& spec);

}  // namespace tapsim::wire

#endif  // TAPSIM_WIRE_JSON_H_
