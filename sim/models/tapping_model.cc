#include "sim/models/tapping_model.h"

#include "absl/strings/str_cat.h"
#include "sim/analysis/arches.h"
#include "sim/models/drop_and_roll/hybrid_model.h"
#include "sim/models/granular_dynamics/granular_dynamics_model.h"
#include "sim/models/monte_carlo/monte_carlo_model.h"
#include "sim/models/pseudodynamics/pseudodynamics_model.h"

namespace tapsim::sim {

Observation MeasureBed(const Bed& bed, HeightRule rule, double expansion) {
  const PackingMeasure m = MeasurePacking(bed, rule);
  Observation o;
  o.phi = m.phi;
  o.phi_half = m.phi_half;
  o.bed_height = m.height;
  o.cm_height = bed.CenterOfMassHeight();
  o.expansion = expansion;
  return o;
}

void AddArches(const Supports& supports, Observation& o) {
  ArchStats a = FindArches(supports);
  o.has_arches = true;
  o.arches = a.arches;
  o.mean_arch_size = a.mean_arch_size;
  o.in_arches = a.fraction_in_arches();
  o.arch_sizes = std::move(a.size_counts);
}

absl::StatusOr<std::unique_ptr<TappingModel>> MakeModel(const SweepSpec& spec, int task) {
  switch (spec.model) {
    case ModelKind::kA:
      return std::unique_ptr<TappingModel>(new HybridModel(spec, task));
    case ModelKind::kB:
      return std::unique_ptr<TappingModel>(new PseudodynamicsModel(spec, task));
    case ModelKind::kC:
      return std::unique_ptr<TappingModel>(new MonteCarloModel(spec, task));
    case ModelKind::kD:
      return std::unique_ptr<TappingModel>(new GranularDynamicsModel(spec, task));
    default:
      return absl::UnimplementedError(absl::StrCat(
          "model ", ModelName(spec.model), " is not available in this build"));
  }
}

}  // namespace tapsim::sim
