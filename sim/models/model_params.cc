#include "sim/models/model_params.h"

#include "sim/models/drop_and_roll/hybrid_model.h"
#include "sim/models/granular_dynamics/granular_dynamics_model.h"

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
      // (3000, 0.003): fewer than 9 accepted moves in 3000 sweeps, for every
      // particle. Chosen by bench/model-c-stopping (bench/README.md): the
      // cheapest setting whose phi agrees with the strictest one measured at
      // paper size; version 1 had (100, 0.01), "not one move in 100 sweeps".
      {"window", 3000, 1, 100000, true, "sweeps",
       "sweeps over which each particle's acceptance ratio is measured"},
      {"threshold", 0.003, 1e-6, 1, false, "",
       "deposition ends when every particle's acceptance ratio over the window is below this"},
      {"max_sweeps", 1e6, 1, 1e9, true, "sweeps",
       "cap on sweeps per deposition; a capped deposition is reported (capped column)"},
      {"column_phi", 0.2, 0.01, 0.5, false, "",
       "packing fraction of the dilute random column the first deposit starts from"},
  };
  // Model B (MODELS.md, "Model B"); the paper's values are the defaults.
  static const auto* const kModelB = new std::vector<ParamDef>{
      {"delta", 0.01, 1e-4, 0.1, false, "d",
       "pseudodynamic step: a disk with no support falls by delta, one with one support rolls "
       "by an arc length delta"},
      {"n_rd", 10, 0, 10000, true, "sweeps",
       "sweeps of random displacements after each expansion (every disk once per sweep)"},
      {"rd_range", 0.1, 0, 0.5, false, "d",
       "half-range of a random displacement: dx and dz uniform in [-rd_range, rd_range], "
       "rejected on overlap"},
      {"expansion_law", 0, 0, 1, true, "",
       "0: homogeneous expansion z -> A z; 1: quadratic z -> z + (A-1) z^2 / z_top (the top "
       "rises as in the homogeneous law, the bottom less)"},
      {"max_moves_per_disk", 1e6, 1, 1e12, false, "moves",
       "cap on moves per deposition, per disk; a capped deposition is reported (capped column)"},
      {"column_phi", 0.2, 0.01, 0.5, false, "",
       "packing fraction of the dilute random column the first deposit starts from"},
  };
  switch (model) {
    case ModelKind::kA:  // MODELS.md, "Model A"
      return HybridParamDefs();
    case ModelKind::kB:
      return *kModelB;
    case ModelKind::kC:
      return *kModelC;
    case ModelKind::kD:  // MODELS.md, "Model D"; omega calibrated (bench/README.md)
      return GranularDynamicsParamDefs();
    default:
      return *kNone;
  }
}

bool ModelAvailable(ModelKind model) {
  switch (model) {
    case ModelKind::kA:
    case ModelKind::kB:
    case ModelKind::kC:
    case ModelKind::kD:
      return true;
  }
  return false;  // a value outside the enum (a corrupt or future spec)
}

int ModelVersion(ModelKind model) {
  switch (model) {
    case ModelKind::kA:
      return 2;  // 2: order 1 and 2000 Metropolis sweeps by default, issue 18
    case ModelKind::kB:
    case ModelKind::kD:
      return 1;
    case ModelKind::kC:
      return 2;  // 2: the stopping rule's defaults (3000, 0.003), issue 19
    default:
      return 0;
  }
}

}  // namespace tapsim::sim
