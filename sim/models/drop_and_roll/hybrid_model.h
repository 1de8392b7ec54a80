// Model A as a TappingModel (MODELS.md, "Model A: hybrid Monte Carlo +
// ballistic deposition"; paper section II.A): a tap is the homogeneous
// vertical expansion by A, then the Metropolis compaction in gravity
// (McCompact), then the drop-and-roll (DrDeposit) that brings every sphere
// to three-point stability. The first deposit is the same two phases from
// the dilute column. The supports the drop-and-roll records feed the arch
// analysis (3D, three slots); the bed height is the highest top.
#ifndef TAPSIM_SIM_MODELS_DROP_AND_ROLL_HYBRID_MODEL_H_
#define TAPSIM_SIM_MODELS_DROP_AND_ROLL_HYBRID_MODEL_H_

#include <vector>

#include "sim/analysis/supports.h"
#include "sim/models/drop_and_roll/dr_deposition.h"
#include "sim/models/drop_and_roll/mc_compaction.h"
#include "sim/models/model_params.h"
#include "sim/models/tapping_model.h"

namespace tapsim::sim {

// Model A's parameters (for ModelParamDefs(ModelKind::kA)).
const std::vector<ParamDef>& HybridParamDefs();

class HybridModel final : public TappingModel {
 public:
  HybridModel(const SweepSpec& spec, int task);

  absl::Status Prepare() override;
  absl::Status Tap(double expansion, uint32_t tap_index) override;
  Observation Observe() const override;
  const Bed& bed() const override { return bed_; }
  const Supports* supports() const override { return &supports_; }
  std::string SaveState() const override;
  absl::Status RestoreState(absl::string_view bytes) override;

  const drop_and_roll::DrStats& last_stats() const { return last_; }
  const drop_and_roll::CompactionStats& last_compaction() const { return last_mc_; }

 private:
  // The two phases after an expansion (or after the column is placed).
  void Settle(uint32_t tap_index);
  // The state SaveState writes and RestoreState reads, in order
  // (sim/checkpoint_fields.h).
  template <typename Fields, typename Self>
  static void StateFields(Fields& f, Self& s);

  Container container_;
  int particles_;
  drop_and_roll::DrParams params_;
  drop_and_roll::CompactionParams mc_;
  double column_phi_;
  uint64_t seed_;
  uint32_t task_;
  Bed bed_;
  Supports supports_;
  drop_and_roll::DrStats last_;
  drop_and_roll::CompactionStats last_mc_;
  double last_expansion_ = 1.0;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_DROP_AND_ROLL_HYBRID_MODEL_H_
