// The parameters each model accepts: name, default, allowed range, unit and
// meaning. The single source for validation, help text and defaults: a run
// stores every value it used.
#ifndef TAPSIM_SIM_MODELS_MODEL_PARAMS_H_
#define TAPSIM_SIM_MODELS_MODEL_PARAMS_H_

#include <vector>

#include "absl/strings/string_view.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {

struct ParamDef {
  absl::string_view name;
  double default_value;
  double min, max;  // inclusive
  bool integer;
  absl::string_view unit;
  absl::string_view help;
};

// Parameters of `model` (empty for a model not built yet).
const std::vector<ParamDef>& ModelParamDefs(ModelKind model);
// Whether the model is implemented in this build.
bool ModelAvailable(ModelKind model);
// Version of the model's physics; part of the canonical spec hash.
int ModelVersion(ModelKind model);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_MODEL_PARAMS_H_
