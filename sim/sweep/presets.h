// The paper's set-ups (Table I of Pugnaloni et al., PRE 78, 051305), as
// named starting points for a spec. Every field a preset sets can be
// overridden afterwards.
#ifndef TAPSIM_SIM_SWEEP_PRESETS_H_
#define TAPSIM_SIM_SWEEP_PRESETS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {

// "paper-A", "paper-B", "paper-C2", "paper-C3", "paper-D".
absl::StatusOr<SweepSpec> Preset(absl::string_view name);
std::vector<std::string> PresetNames();

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_PRESETS_H_
