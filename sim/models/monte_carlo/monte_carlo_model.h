// Model C as a TappingModel: homogeneous expansion by A, then McDeposit.
// Its particles never touch, so it reports no arches, and its bed height is
// the robust top (MODELS.md, "Packing fraction").
#ifndef TAPSIM_SIM_MODELS_MONTE_CARLO_MONTE_CARLO_MODEL_H_
#define TAPSIM_SIM_MODELS_MONTE_CARLO_MONTE_CARLO_MODEL_H_

#include "sim/models/monte_carlo/mc_deposition.h"
#include "sim/models/tapping_model.h"

namespace tapsim::sim {

class MonteCarloModel final : public TappingModel {
 public:
  MonteCarloModel(const SweepSpec& spec, int task);

  absl::Status Prepare() override;
  absl::Status Tap(double expansion, uint32_t tap_index) override;
  Observation Observe() const override;
  const Bed& bed() const override { return bed_; }
  std::string SaveState() const override;
  absl::Status RestoreState(absl::string_view bytes) override;

  const McStats& last_stats() const { return last_; }

 private:
  // The state SaveState writes and RestoreState reads, in order
  // (sim/checkpoint_fields.h).
  template <typename Fields, typename Self>
  static void StateFields(Fields& f, Self& s);

  Container container_;
  int particles_;
  McParams params_;
  double column_phi_;
  uint64_t seed_;
  uint32_t task_;
  Bed bed_;
  McStats last_;
  double last_expansion_ = 1.0;
};

// Homogeneous vertical expansion: every centre's height times A.
void ExpandHomogeneously(Bed& bed, double expansion);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_MONTE_CARLO_MONTE_CARLO_MODEL_H_
