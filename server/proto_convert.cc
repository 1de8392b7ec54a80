#include "server/proto_convert.h"

#include <algorithm>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "util/status_macros.h"

namespace tapsim::server {
namespace {

namespace pb = ::tapsim::v1;
using PbSpec = pb::SweepSpec;

absl::Status EnumNotSet(absl::string_view field, int value, absl::string_view allowed) {
  return absl::InvalidArgumentError(
      value == 0 ? absl::StrCat(field, ": must be set, to one of ", allowed)
                 : absl::StrCat(field, ": unknown value ", value, "; must be one of ", allowed));
}

// --- Enums. The proto's UNSPECIFIED (0) and unknown numbers are refused. ---

absl::StatusOr<sim::ModelKind> ModelFromProto(PbSpec::Model m) {
  switch (m) {
    case PbSpec::A:
      return sim::ModelKind::kA;
    case PbSpec::B:
      return sim::ModelKind::kB;
    case PbSpec::C:
      return sim::ModelKind::kC;
    case PbSpec::D:
      return sim::ModelKind::kD;
    default:
      return EnumNotSet("model", m, "A, B, C, D");
  }
}

PbSpec::Model ModelToProto(sim::ModelKind m) {
  switch (m) {
    case sim::ModelKind::kA:
      return PbSpec::A;
    case sim::ModelKind::kB:
      return PbSpec::B;
    case sim::ModelKind::kC:
      return PbSpec::C;
    case sim::ModelKind::kD:
      return PbSpec::D;
  }
  return PbSpec::MODEL_UNSPECIFIED;
}

absl::StatusOr<sim::Boundary> BoundaryFromProto(PbSpec::Boundary b) {
  switch (b) {
    case PbSpec::WALLS:
      return sim::Boundary::kWalls;
    case PbSpec::PERIODIC:
      return sim::Boundary::kPeriodic;
    case PbSpec::SOFT_WALLS:
      return sim::Boundary::kSoftWalls;
    default:
      return EnumNotSet("boundary", b, "WALLS, PERIODIC, SOFT_WALLS");
  }
}

PbSpec::Boundary BoundaryToProto(sim::Boundary b) {
  switch (b) {
    case sim::Boundary::kWalls:
      return PbSpec::WALLS;
    case sim::Boundary::kPeriodic:
      return PbSpec::PERIODIC;
    case sim::Boundary::kSoftWalls:
      return PbSpec::SOFT_WALLS;
  }
  return PbSpec::BOUNDARY_UNSPECIFIED;
}

absl::StatusOr<sim::IntensityKind> IntensityKindFromProto(PbSpec::IntensityKind k) {
  switch (k) {
    case PbSpec::EPSILON:
      return sim::IntensityKind::kEpsilon;
    case PbSpec::EXPANSION:
      return sim::IntensityKind::kExpansion;
    case PbSpec::GAMMA:
      return sim::IntensityKind::kGamma;
    default:
      return EnumNotSet("intensity_kind", k, "EPSILON, EXPANSION, GAMMA");
  }
}

PbSpec::IntensityKind IntensityKindToProto(sim::IntensityKind k) {
  switch (k) {
    case sim::IntensityKind::kEpsilon:
      return PbSpec::EPSILON;
    case sim::IntensityKind::kExpansion:
      return PbSpec::EXPANSION;
    case sim::IntensityKind::kGamma:
      return PbSpec::GAMMA;
  }
  return PbSpec::INTENSITY_KIND_UNSPECIFIED;
}

absl::StatusOr<sim::Protocol> ProtocolFromProto(PbSpec::Protocol p) {
  switch (p) {
    case PbSpec::INDEPENDENT:
      return sim::Protocol::kIndependent;
    case PbSpec::ANNEALING:
      return sim::Protocol::kAnnealing;
    default:
      return EnumNotSet("protocol", p, "INDEPENDENT, ANNEALING");
  }
}

PbSpec::Protocol ProtocolToProto(sim::Protocol p) {
  return p == sim::Protocol::kAnnealing ? PbSpec::ANNEALING : PbSpec::INDEPENDENT;
}

absl::Status ValidateTags(const PbSpec& proto) {
  if (proto.label().size() > kMaxLabelLength) {
    return absl::InvalidArgumentError(absl::StrCat("label: must be at most ", kMaxLabelLength,
                                                   " bytes, got ", proto.label().size()));
  }
  if (static_cast<size_t>(proto.tags_size()) > kMaxTags) {
    return absl::InvalidArgumentError(
        absl::StrCat("tags: at most ", kMaxTags, " allowed, got ", proto.tags_size()));
  }
  for (const std::string& tag : proto.tags()) {
    const bool has_space =
        std::any_of(tag.begin(), tag.end(), [](char c) { return absl::ascii_isspace(c); });
    if (tag.empty() || tag.size() > kMaxTagLength || has_space) {
      return absl::InvalidArgumentError(absl::StrCat("tags: '", absl::CHexEscape(tag),
                                                     "' must be 1 to ", kMaxTagLength,
                                                     " bytes without whitespace"));
    }
  }
  return absl::OkStatus();
}

// protobuf's parse errors, on one line and in our "field: problem" form:
// "(particles): invalid value..." -> "particles: invalid value...", and a
// syntax error's two lines of context -> "(near '...')".
absl::Status JsonError(absl::string_view message, absl::string_view what = "spec") {
  std::vector<absl::string_view> lines = absl::StrSplit(message, '\n');
  absl::string_view first = absl::StripAsciiWhitespace(lines[0]);
  absl::ConsumePrefix(&first, ": ");  // a message about the root has an empty path
  std::string text(first);
  const size_t close = text.find("): ");
  const size_t nested = text.find(") ");
  if (absl::StartsWith(text, "(") && close != std::string::npos) {
    text = absl::StrCat(text.substr(1, close - 1), text.substr(close + 1));
  } else if (absl::StartsWith(text, "(") && nested != std::string::npos) {
    // "(spec) particlez: Cannot find field." names the field spec.particlez.
    text = absl::StrCat(text.substr(1, nested - 1), ".", text.substr(nested + 2));
  }
  if (lines.size() > 1 && !absl::StripAsciiWhitespace(lines[1]).empty()) {
    absl::StrAppend(&text, " (near '", absl::StripAsciiWhitespace(lines[1]), "')");
  }
  return absl::InvalidArgumentError(absl::StrCat(what, " JSON: ", text));
}

// protobuf's parser takes a bare value for a repeated field as a list of one
// ("intensities": 0.5); a spec file that does so is more likely a mistake.
// REQUIRES: `json` parsed as a SweepSpec.
absl::Status CheckListsAreLists(absl::string_view json) {
  google::protobuf::Struct root;
  if (!google::protobuf::util::JsonStringToMessage(
           google::protobuf::StringPiece(json.data(), json.size()), &root)
           .ok()) {
    return absl::OkStatus();
  }
  const google::protobuf::Descriptor* descriptor = PbSpec::descriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* field = descriptor->field(i);
    if (!field->is_repeated() || field->is_map()) continue;
    for (const std::string& key : {field->name(), field->json_name()}) {
      auto it = root.fields().find(key);
      if (it == root.fields().end()) continue;
      const auto kind = it->second.kind_case();
      if (kind != google::protobuf::Value::kListValue &&
          kind != google::protobuf::Value::kNullValue) {
        return absl::InvalidArgumentError(absl::StrCat(
            "spec JSON: ", field->name(), ": must be a JSON list [...], got a single value"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<sim::SweepSpec> FromProto(const tapsim::v1::SweepSpec& proto) {
  sim::SweepSpec spec;
  TAPSIM_ASSIGN_OR_RETURN(spec.model, ModelFromProto(proto.model()));
  spec.container.dim = proto.dim();
  spec.container.width = proto.width();
  spec.container.depth = proto.depth();
  TAPSIM_ASSIGN_OR_RETURN(spec.container.boundary, BoundaryFromProto(proto.boundary()));
  spec.particles = proto.particles();
  TAPSIM_ASSIGN_OR_RETURN(spec.intensity_kind, IntensityKindFromProto(proto.intensity_kind()));
  spec.intensities.assign(proto.intensities().begin(), proto.intensities().end());
  spec.equilibrate = proto.equilibrate();
  spec.average = proto.average();
  spec.every = proto.every();
  spec.seed = proto.seed();
  TAPSIM_ASSIGN_OR_RETURN(spec.protocol, ProtocolFromProto(proto.protocol()));
  spec.params.insert(proto.params().begin(), proto.params().end());
  spec.preset = proto.preset();
  TAPSIM_RETURN_IF_ERROR(sim::Validate(spec));
  return spec;
}

absl::StatusOr<SubmittedSpec> SubmittedFromProto(const tapsim::v1::SweepSpec& proto) {
  SubmittedSpec submitted;
  TAPSIM_ASSIGN_OR_RETURN(submitted.spec, FromProto(proto));
  TAPSIM_RETURN_IF_ERROR(ValidateTags(proto));
  submitted.label = proto.label();
  submitted.tags.assign(proto.tags().begin(), proto.tags().end());
  return submitted;
}

tapsim::v1::SweepSpec ToProto(const sim::SweepSpec& spec) {
  PbSpec proto;
  proto.set_model(ModelToProto(spec.model));
  proto.set_dim(spec.container.dim);
  proto.set_particles(spec.particles);
  proto.set_width(spec.container.width);
  proto.set_depth(spec.container.depth);
  proto.set_boundary(BoundaryToProto(spec.container.boundary));
  proto.set_intensity_kind(IntensityKindToProto(spec.intensity_kind));
  proto.mutable_intensities()->Add(spec.intensities.begin(), spec.intensities.end());
  proto.set_equilibrate(spec.equilibrate);
  proto.set_average(spec.average);
  proto.set_every(spec.every);
  proto.set_seed(spec.seed);
  proto.set_protocol(ProtocolToProto(spec.protocol));
  proto.mutable_params()->insert(spec.params.begin(), spec.params.end());
  proto.set_preset(spec.preset);
  return proto;
}

tapsim::v1::SweepSpec ToProto(const SubmittedSpec& submitted) {
  PbSpec proto = ToProto(submitted.spec);
  proto.set_label(submitted.label);
  proto.mutable_tags()->Add(submitted.tags.begin(), submitted.tags.end());
  return proto;
}

tapsim::v1::Estimate ToProto(const sim::Estimate& estimate) {
  pb::Estimate proto;
  proto.set_mean(estimate.mean);
  proto.set_err(estimate.err);
  proto.set_n(estimate.n);
  return proto;
}

sim::Estimate FromProto(const tapsim::v1::Estimate& proto) {
  return sim::Estimate{proto.mean(), proto.err(), proto.n()};
}

tapsim::v1::Sample ToProto(const sim::Sample& sample) {
  pb::Sample proto;
  proto.set_point(sample.point);
  proto.set_tap(sample.tap);
  proto.set_epsilon(sample.epsilon);
  proto.set_expansion(sample.expansion);
  proto.set_phi(sample.phi);
  proto.set_phi_half(sample.phi_half);
  proto.set_bed_height(sample.bed_height);
  proto.set_cm_height(sample.cm_height);
  proto.set_arches(sample.arches);
  proto.set_mean_arch_size(sample.mean_arch_size);
  proto.set_in_arches(sample.in_arches);
  proto.set_deposition_sweeps(sample.deposition_sweeps);
  proto.set_capped(sample.capped);
  return proto;
}

sim::Sample FromProto(const tapsim::v1::Sample& proto) {
  sim::Sample sample;
  sample.point = proto.point();
  sample.tap = proto.tap();
  sample.epsilon = proto.epsilon();
  sample.expansion = proto.expansion();
  sample.phi = proto.phi();
  sample.phi_half = proto.phi_half();
  sample.bed_height = proto.bed_height();
  sample.cm_height = proto.cm_height();
  sample.arches = proto.arches();
  sample.mean_arch_size = proto.mean_arch_size();
  sample.in_arches = proto.in_arches();
  sample.deposition_sweeps = proto.deposition_sweeps();
  sample.capped = proto.capped();
  return sample;
}

tapsim::v1::PointSummary ToProto(const sim::PointSummary& summary) {
  pb::PointSummary proto;
  proto.set_point(summary.point);
  *proto.mutable_epsilon() = ToProto(summary.epsilon);
  proto.set_expansion(summary.expansion);
  proto.set_gamma(summary.gamma);
  *proto.mutable_phi() = ToProto(summary.phi);
  *proto.mutable_phi_half() = ToProto(summary.phi_half);
  *proto.mutable_arches() = ToProto(summary.arches);
  *proto.mutable_mean_arch_size() = ToProto(summary.mean_arch_size);
  *proto.mutable_in_arches() = ToProto(summary.in_arches);
  proto.set_samples(summary.samples);
  proto.set_capped_taps(summary.capped_taps);
  for (const auto& [size, count] : summary.arch_sizes) {
    (*proto.mutable_arch_size_distribution())[size] = count;
  }
  return proto;
}

sim::PointSummary FromProto(const tapsim::v1::PointSummary& proto) {
  sim::PointSummary summary;
  summary.point = proto.point();
  summary.epsilon = FromProto(proto.epsilon());
  summary.expansion = proto.expansion();
  summary.gamma = proto.gamma();
  summary.phi = FromProto(proto.phi());
  summary.phi_half = FromProto(proto.phi_half());
  summary.arches = FromProto(proto.arches());
  summary.mean_arch_size = FromProto(proto.mean_arch_size());
  summary.in_arches = FromProto(proto.in_arches());
  summary.samples = proto.samples();
  summary.capped_taps = proto.capped_taps();
  for (const auto& [size, count] : proto.arch_size_distribution()) summary.arch_sizes[size] = count;
  return summary;
}

tapsim::v1::PointFinished PointFinishedToProto(const sim::PointSummary& summary) {
  pb::PointFinished proto;
  *proto.mutable_summary() = ToProto(summary);
  proto.set_final_packing_xyz(summary.final_packing);
  return proto;
}

sim::PointSummary FromProto(const tapsim::v1::PointFinished& proto) {
  sim::PointSummary summary = FromProto(proto.summary());
  summary.final_packing = proto.final_packing_xyz();
  return summary;
}

absl::StatusOr<tapsim::v1::SweepSpec> SpecFromJson(absl::string_view json) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  options.case_insensitive_enum_parsing = false;
  PbSpec proto;
  // protobuf 3.21 returns its own util::Status: convert by hand.
  const auto st = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &proto, options);
  if (!st.ok()) return JsonError(st.message().as_string());
  TAPSIM_RETURN_IF_ERROR(CheckListsAreLists(json));
  return proto;
}

absl::Status MessageFromJson(absl::string_view json, absl::string_view what,
                             google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  options.case_insensitive_enum_parsing = false;
  const auto st = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (!st.ok()) return JsonError(st.message().as_string(), what);
  return absl::OkStatus();
}

std::string MessageToJson(const google::protobuf::Message& message, bool indent) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = indent;
  options.always_print_primitive_fields = true;
  std::string json;
  // Cannot fail for messages without Any fields (ours have none).
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

std::string SpecToJson(const tapsim::v1::SweepSpec& spec) { return MessageToJson(spec); }

google::protobuf::Timestamp ToProtoTime(absl::Time t) {
  google::protobuf::Timestamp out;
  const int64_t s = absl::ToUnixSeconds(t);
  out.set_seconds(s);
  out.set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(t - absl::FromUnixSeconds(s))));
  return out;
}

absl::Time FromProtoTime(const google::protobuf::Timestamp& t) {
  return absl::FromUnixSeconds(t.seconds()) + absl::Nanoseconds(t.nanos());
}

google::protobuf::Duration ToProtoDuration(absl::Duration d) {
  google::protobuf::Duration out;
  const int64_t s = absl::IDivDuration(d, absl::Seconds(1), &d);
  out.set_seconds(s);
  out.set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(d)));
  return out;
}

absl::Duration FromProtoDuration(const google::protobuf::Duration& d) {
  return absl::Seconds(d.seconds()) + absl::Nanoseconds(d.nanos());
}

}  // namespace tapsim::server
