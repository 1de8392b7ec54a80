#include "sim/models/model_params.h"

namespace tapsim::sim {

const std::vector<ParamDef>& ModelParamDefs(ModelKind model) {
  static const auto* const kNone = new std::vector<ParamDef>();
  // Model C (MODELS.md, "Model C"); the paper's values are the defaults.
  static const auto* const kModelC = new std::vector<ParamDef>{
      {"step_xy", 0.01, 1e-6, 0.5, false, "d",
       "half-range of the horizontal trial displacement: dx (and dy) uniform in [-step_xy, "
       "step_xy]"},
      {"step_z", 0.01, 1e-6, 0.5, false, "d",
       "range of the vertical trial displacement: dz uniform in [-step_z, 0]"},
      {"window", 100, 1, 100000, true, "sweeps",
       "sweeps over which each particle's acceptance ratio is measured"},
      {"threshold", 0.01, 1e-6, 1, false, "",
       "deposition ends when every particle's acceptance ratio over the window is below this"},
      {"max_sweeps", 1e6, 1, 1e9, true, "sweeps",
       "cap on sweeps per deposition; a capped deposition is reported (capped column)"},
      {"column_phi", 0.2, 0.01, 0.5, false, "",
       "packing fraction of the dilute random column the first deposit starts from"},
  };
  switch (model) {
    case ModelKind::kC:
      return *kModelC;
    default:
      return *kNone;
  }
}

bool ModelAvailable(ModelKind model) { return model == ModelKind::kC; }

int ModelVersion(ModelKind model) {
  switch (model) {
    case ModelKind::kC:
      return 1;
    default:
      return 0;
  }
}

}  // namespace tapsim::sim
