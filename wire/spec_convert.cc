#include "wire/spec_convert.h"

#include <algorithm>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "util/status_macros.h"
#include "util/text.h"

namespace tapsim::wire {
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

// The text a client sends beside the physics, as CheckText sees it.
absl::Status CheckClientText(const PbSpec& proto) {
  TAPSIM_RETURN_IF_ERROR(CheckText("label", proto.label(), kMaxLabelLength));
  for (const std::string& tag : proto.tags()) {
    TAPSIM_RETURN_IF_ERROR(CheckText("tags", tag, kMaxTagLength));
  }
  return CheckText("preset", proto.preset(), kMaxPresetLength);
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

absl::StatusOr<SubmittedSpec> SubmittedFromClient(const tapsim::v1::SweepSpec& proto) {
  TAPSIM_ASSIGN_OR_RETURN(SubmittedSpec submitted, SubmittedFromProto(proto));
  TAPSIM_RETURN_IF_ERROR(CheckClientText(proto));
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

}  // namespace tapsim::wire
