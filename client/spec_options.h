// The SPEC-OPTIONS of the command-line contract (DESIGN.md): flags that
// describe a sweep, shared by `tapsim run` and `tapsim submit`.
// Values are taken as text and parsed here, so that every error names the
// option and its allowed range. The flags themselves are registered in cli.cc
// (the one translation unit that includes CLI11).
#ifndef TAPSIM_CLIENT_SPEC_OPTIONS_H_
#define TAPSIM_CLIENT_SPEC_OPTIONS_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "proto/tapsim/v1/sweep.pb.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::client {

struct SpecFlags {
  std::string preset, model, dim, particles, width, depth, boundary;
  std::string eps, expansion, gamma;
  std::string equilibrate, average, every, seed, protocol;
  std::vector<std::string> params;  // NAME=VALUE
  std::string spec_file;            // a whole spec as protobuf JSON
  // Not physics (not in the spec hash): carried in tapsim.v1.SweepSpec only.
  std::string label;
  std::vector<std::string> tags;
};

// Builds and validates the spec: a preset or a spec file first (if any; not
// both), then every option given overrides it. Without either, model C in 2D
// is the default. A spec file is a complete tapsim.v1.SweepSpec in protobuf's
// JSON mapping (fields as in proto/tapsim/v1/sweep.proto, every one given);
// it is read here, and its errors name the file and the field.
// Errors are INVALID_ARGUMENT and start with the option's name ("--particles: ...").
// Label and tags are not part of sim::SweepSpec and are ignored here.
absl::StatusOr<sim::SweepSpec> BuildSpec(const SpecFlags& flags);

// The spec as a server takes it: BuildSpec's spec (wire::ToProto) with the
// label and tags: --label and --tag when given, else those of the --spec file.
// They are checked against the server's limits (wire::kMaxLabelLength,
// wire::kMaxTags, wire::kMaxTagLength); errors name the option ("--tag: ...").
absl::StatusOr<tapsim::v1::SweepSpec> BuildSpecProto(const SpecFlags& flags);

// "0.1,0.5,2" or "START:STOP:STEP" (STOP included when the step lands on it
// within 1e-9 of a step). `option` names the flag in errors.
absl::StatusOr<std::vector<double>> ParseList(absl::string_view text, absl::string_view option);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_SPEC_OPTIONS_H_
