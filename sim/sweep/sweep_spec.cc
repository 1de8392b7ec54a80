#include "sim/sweep/sweep_spec.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "sim/models/model_params.h"
#include "util/format.h"

namespace tapsim::sim {
namespace {

constexpr double kMaxExpansion = 1e4;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

absl::Status OutOfRange(absl::string_view field, absl::string_view allowed, double got) {
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": must be ", allowed, ", got ", ShortestDouble(got)));
}

absl::Status ValidateBox(const SweepSpec& s) {
  const Container& c = s.container;
  if (c.dim != 2 && c.dim != 3) return OutOfRange("dim", "2 or 3", c.dim);
  // The box must hold one particle (diameter 1) across, and a periodic one
  // must not let a particle touch its own image.
  if (!(c.width >= 1.0) || c.width > 1e6) {
    return OutOfRange("width", "at least 1 (one particle diameter) and at most 1e6", c.width);
  }
  if (c.dim == 3) {
    if (!(c.depth >= 1.0) || c.depth > 1e6) {
      return OutOfRange("depth", "at least 1 (one particle diameter) and at most 1e6", c.depth);
    }
    if (c.boundary != Boundary::kPeriodic) {
      return absl::InvalidArgumentError("boundary: 3D beds are periodic in x and y (use periodic)");
    }
  }
  if (c.boundary == Boundary::kSoftWalls && s.model != ModelKind::kD) {
    return absl::InvalidArgumentError(
        "boundary: soft-walls is for model D only; use walls or periodic");
  }
  return absl::OkStatus();
}

absl::Status ValidateIntensities(const SweepSpec& s) {
  if (s.intensities.empty()) {
    return absl::InvalidArgumentError(
        "intensities: give at least one (--eps, --expansion or --gamma)");
  }
  if (s.model != ModelKind::kD && s.intensity_kind == IntensityKind::kGamma) {
    return absl::InvalidArgumentError(
        "intensities: --gamma is for model D; models A-C take --eps or --expansion");
  }
  for (double v : s.intensities) {
    switch (s.intensity_kind) {
      case IntensityKind::kEpsilon:
        if (!(v > 0) || v > std::sqrt(kMaxExpansion - 1)) {
          return OutOfRange("eps", "in (0, 99.99]", v);
        }
        break;
      case IntensityKind::kExpansion:
        if (!(v > 1) || v > kMaxExpansion)
          return OutOfRange("expansion", "in (1, 10000] (A > 1)", v);
        break;
      case IntensityKind::kGamma:
        if (!(v > 0) || v > 1e4) return OutOfRange("gamma", "in (0, 10000]", v);
        break;
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateTaps(const SweepSpec& s) {
  if (s.particles < 1 || s.particles > kMaxParticles) {
    return OutOfRange("particles", absl::StrCat("between 1 and ", kMaxParticles), s.particles);
  }
  if (s.equilibrate < 0 || s.equilibrate > kMaxTaps) {
    return OutOfRange("equilibrate", absl::StrCat("between 0 and ", kMaxTaps), s.equilibrate);
  }
  if (s.average < 1 || s.average > kMaxTaps) {
    return OutOfRange("average", absl::StrCat("between 1 and ", kMaxTaps), s.average);
  }
  if (s.every < 1 || s.every > s.average) {
    return OutOfRange("every", absl::StrCat("between 1 and average (", s.average, ")"), s.every);
  }
  return absl::OkStatus();
}

absl::Status ValidateParams(const SweepSpec& s) {
  const auto& defs = ModelParamDefs(s.model);
  for (const auto& [name, value] : s.params) {
    const ParamDef* def = nullptr;
    for (const auto& d : defs) {
      if (d.name == name) def = &d;
    }
    if (def == nullptr) {
      std::vector<std::string> known;
      for (const auto& d : defs) known.emplace_back(d.name);
      return absl::InvalidArgumentError(absl::StrCat(
          "param: model ", ModelName(s.model), " has no parameter '", name, "'",
          known.empty() ? "" : absl::StrCat(" (known: ", absl::StrJoin(known, ", "), ")")));
    }
    if (!(value >= def->min && value <= def->max) || (def->integer && value != std::floor(value))) {
      return OutOfRange(absl::StrCat("param ", name),
                        absl::StrCat(def->integer ? "an integer " : "", "in [",
                                     ShortestDouble(def->min), ", ", ShortestDouble(def->max), "]"),
                        value);
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::string_view ModelName(ModelKind m) {
  switch (m) {
    case ModelKind::kA:
      return "A";
    case ModelKind::kB:
      return "B";
    case ModelKind::kC:
      return "C";
    case ModelKind::kD:
      return "D";
  }
  return "C";
}

absl::StatusOr<ModelKind> ParseModel(absl::string_view name) {
  if (name == "A" || name == "a") return ModelKind::kA;
  if (name == "B" || name == "b") return ModelKind::kB;
  if (name == "C" || name == "c") return ModelKind::kC;
  if (name == "D" || name == "d") return ModelKind::kD;
  return absl::InvalidArgumentError(absl::StrCat("model: '", name, "' is not one of A, B, C, D"));
}

absl::string_view IntensityKindName(IntensityKind k) {
  switch (k) {
    case IntensityKind::kEpsilon:
      return "epsilon";
    case IntensityKind::kExpansion:
      return "expansion";
    case IntensityKind::kGamma:
      return "gamma";
  }
  return "epsilon";
}

absl::string_view ProtocolName(Protocol p) {
  return p == Protocol::kAnnealing ? "annealing" : "independent";
}

absl::StatusOr<Protocol> ParseProtocol(absl::string_view name) {
  if (name == "independent") return Protocol::kIndependent;
  if (name == "annealing") return Protocol::kAnnealing;
  return absl::InvalidArgumentError(
      absl::StrCat("protocol: '", name, "' is not one of independent, annealing"));
}

double PointIntensity::tap_argument() const { return std::isnan(gamma) ? expansion : gamma; }

absl::Status Validate(const SweepSpec& spec) {
  for (auto check : {ValidateBox, ValidateIntensities, ValidateTaps, ValidateParams}) {
    absl::Status st = check(spec);
    if (!st.ok()) return st;
  }
  return absl::OkStatus();
}

PointIntensity PointAt(const SweepSpec& spec, int point) {
  const double v = spec.intensities[point];
  if (spec.model == ModelKind::kD) {
    // Tapped by Gamma whatever was given; epsilon and A are measured.
    double gamma = v;
    if (spec.intensity_kind == IntensityKind::kEpsilon) {
      gamma = v / std::sqrt(kModelDExpansionFit);
    } else if (spec.intensity_kind == IntensityKind::kExpansion) {
      gamma = std::sqrt((v - 1.0) / kModelDExpansionFit);
    }
    return {kNaN, kNaN, gamma};
  }
  switch (spec.intensity_kind) {
    case IntensityKind::kEpsilon:
      return {v, 1.0 + v * v, kNaN};
    case IntensityKind::kExpansion:
      return {std::sqrt(v - 1.0), v, kNaN};
    case IntensityKind::kGamma:
      return {kNaN, kNaN, v};
  }
  return {};
}

int PointCount(const SweepSpec& spec) { return static_cast<int>(spec.intensities.size()); }

int SamplesPerPoint(const SweepSpec& spec) { return spec.average / spec.every; }

int TaskCount(const SweepSpec& spec) {
  return spec.protocol == Protocol::kAnnealing ? 1 : PointCount(spec);
}

std::vector<int> PointsOfTask(const SweepSpec& spec, int task) {
  if (spec.protocol == Protocol::kIndependent) return {task};
  std::vector<int> all(PointCount(spec));
  for (int i = 0; i < PointCount(spec); ++i) all[i] = i;
  return all;
}

int64_t TapsPerTask(const SweepSpec& spec, int task) {
  return static_cast<int64_t>(PointsOfTask(spec, task).size()) * (spec.equilibrate + spec.average);
}

double Param(const SweepSpec& spec, absl::string_view name) {
  auto it = spec.params.find(std::string(name));
  if (it != spec.params.end()) return it->second;
  for (const auto& d : ModelParamDefs(spec.model)) {
    if (d.name == name) return d.default_value;
  }
  return kNaN;
}

}  // namespace tapsim::sim
