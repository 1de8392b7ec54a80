#include "sim/sweep/presets.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace tapsim::sim {
namespace {

struct Row {
  const char* name;
  ModelKind model;
  int dim, particles;
  double width, depth;
  Boundary boundary;
  int equilibrate, average, every;
  IntensityKind kind;
  std::vector<double> intensities;  // a default sweep over the paper's range
};

const std::vector<Row>& Rows() {
  static const auto* const kRows = new std::vector<Row>{
      {"paper-A",
       ModelKind::kA,
       3,
       1000,
       7,
       7,
       Boundary::kPeriodic,
       100,
       500,
       10,
       IntensityKind::kEpsilon,
       {0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4}},
      {"paper-B",
       ModelKind::kB,
       2,
       2000,
       13.4,
       0,
       Boundary::kWalls,
       100,
       1000,
       10,
       IntensityKind::kEpsilon,
       {0.1, 0.25, 0.5, 0.75, 1, 1.5, 2, 2.5, 3}},
      {"paper-C2",
       ModelKind::kC,
       2,
       1210,
       12.39,
       0,
       Boundary::kWalls,
       100,
       900,
       1,
       IntensityKind::kEpsilon,
       {0.1, 0.25, 0.5, 0.75, 1, 1.5, 2, 2.5, 3}},
      {"paper-C3",
       ModelKind::kC,
       3,
       864,
       7,
       7,
       Boundary::kPeriodic,
       200,
       700,
       1,
       IntensityKind::kEpsilon,
       {0.1, 0.25, 0.5, 0.75, 1, 1.5, 2, 2.5, 3}},
      {"paper-D",
       ModelKind::kD,
       2,
       512,
       12.39,
       0,
       Boundary::kSoftWalls,
       100,
       400,
       1,
       IntensityKind::kGamma,
       {1, 2, 4, 6, 8, 10, 15, 20, 25, 30}},
  };
  return *kRows;
}

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const Row& r : Rows()) names.emplace_back(r.name);
  return names;
}

absl::StatusOr<SweepSpec> Preset(absl::string_view name) {
  for (const Row& r : Rows()) {
    if (name != r.name) continue;
    SweepSpec s;
    s.model = r.model;
    s.container = Container{r.dim, r.width, r.depth, r.boundary};
    s.particles = r.particles;
    s.equilibrate = r.equilibrate;
    s.average = r.average;
    s.every = r.every;
    s.intensity_kind = r.kind;
    s.intensities = r.intensities;
    s.preset = r.name;
    return s;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("preset: '", name, "' is not one of ", absl::StrJoin(PresetNames(), ", ")));
}

}  // namespace tapsim::sim
