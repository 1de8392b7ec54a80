// Model B as a TappingModel (MODELS.md, "Model B: pseudodynamics"): a tap is
// the vertical expansion by A (homogeneous, or quadratic as an option), then
// n_rd sweeps of random displacements, then the pseudodynamic deposition
// (PdDeposit). The supports it records feed the arch analysis; the bed
// height is the highest top (every disk rests on supports).
#ifndef TAPSIM_SIM_MODELS_PSEUDODYNAMICS_PSEUDODYNAMICS_MODEL_H_
#define TAPSIM_SIM_MODELS_PSEUDODYNAMICS_PSEUDODYNAMICS_MODEL_H_

#include "sim/analysis/supports.h"
#include "sim/models/pseudodynamics/pd_deposition.h"
#include "sim/models/tapping_model.h"

namespace tapsim::sim {

class PseudodynamicsModel final : public TappingModel {
 public:
  PseudodynamicsModel(const SweepSpec& spec, int task);

  absl::Status Prepare() override;
  absl::Status Tap(double expansion, uint32_t tap_index) override;
  Observation Observe() const override;
  const Bed& bed() const override { return bed_; }
  const Supports* supports() const override { return &supports_; }
  std::string SaveState() const override;
  absl::Status RestoreState(absl::string_view bytes) override;

  const pseudodynamics::PdStats& last_stats() const { return last_; }
  int64_t last_displacements() const { return last_displacements_; }

 private:
  absl::Status Deposit(uint32_t tap_index);
  // The state SaveState writes and RestoreState reads, in order
  // (sim/checkpoint_fields.h).
  template <typename Fields, typename Self>
  static void StateFields(Fields& f, Self& s);

  Container container_;
  int particles_;
  pseudodynamics::PdParams params_;
  int rd_sweeps_;
  double rd_range_;
  pseudodynamics::ExpansionLaw law_;
  double column_phi_;
  uint64_t seed_;
  uint32_t task_;
  Bed bed_;
  Supports supports_;
  pseudodynamics::PdStats last_;
  int64_t last_displacements_ = 0;
  double last_expansion_ = 1.0;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_PSEUDODYNAMICS_PSEUDODYNAMICS_MODEL_H_
