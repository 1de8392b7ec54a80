#include "sim/models/monte_carlo/monte_carlo_model.h"

#include "sim/checkpoint_fields.h"
#include "sim/models/initial_column.h"
#include "sim/rng/stream_ids.h"
#include "util/status_macros.h"

namespace tapsim::sim {
namespace {
constexpr uint32_t kStateTag = 0x434D5354;  // "TSMC"
constexpr uint32_t kStateVersion = 1;
constexpr double kRadius = 0.5;  // monodisperse, d = 1
}  // namespace

void ExpandHomogeneously(Bed& bed, double expansion) {
  for (auto& p : bed.pos) p.z() *= expansion;
}

MonteCarloModel::MonteCarloModel(const SweepSpec& spec, int task)
    : container_(spec.container),
      particles_(spec.particles),
      column_phi_(Param(spec, "column_phi")),
      seed_(spec.seed),
      task_(static_cast<uint32_t>(task)) {
  params_.step_xy = Param(spec, "step_xy");
  params_.step_z = Param(spec, "step_z");
  params_.window = static_cast<int>(Param(spec, "window"));
  params_.threshold = Param(spec, "threshold");
  params_.max_sweeps = static_cast<int64_t>(Param(spec, "max_sweeps"));
}

absl::Status MonteCarloModel::Prepare() {
  RandomStream place(seed_, StreamId::kInitialPlacement, task_, 0);
  TAPSIM_ASSIGN_OR_RETURN(bed_,
                          PlaceDiluteColumn(container_, particles_, kRadius, column_phi_, place));
  RandomStream rng(seed_, StreamId::kMonteCarloDeposition, task_, 0);
  last_ = McDeposit(bed_, params_, rng);
  last_expansion_ = 1.0;
  return absl::OkStatus();
}

absl::Status MonteCarloModel::Tap(double expansion, uint32_t tap_index) {
  ExpandHomogeneously(bed_, expansion);
  RandomStream rng(seed_, StreamId::kMonteCarloDeposition, task_, tap_index);
  last_ = McDeposit(bed_, params_, rng);
  last_expansion_ = expansion;
  return absl::OkStatus();
}

Observation MonteCarloModel::Observe() const {
  Observation o = MeasureBed(bed_, HeightRule::kRobustTop, last_expansion_);
  o.deposition_sweeps = last_.sweeps;
  o.capped = last_.capped;
  return o;
}

template <typename Fields, typename Self>
void MonteCarloModel::StateFields(Fields& f, Self& s) {
  f.Bed(s.bed_, s.container_, s.particles_);
  f.F64(s.last_expansion_);
  f.I64(s.last_.sweeps);
  f.I64(s.last_.trials);
  f.I64(s.last_.accepted);
  f.Bool(s.last_.capped);
  f.U32(s.last_.max_recent_accepted);
}

std::string MonteCarloModel::SaveState() const {
  return SaveFields(kStateTag, kStateVersion, [this](FieldWriter& f) { StateFields(f, *this); });
}

absl::Status MonteCarloModel::RestoreState(absl::string_view bytes) {
  return RestoreFields(bytes, kStateTag, kStateVersion, *this,
                       [](FieldReader& f, MonteCarloModel& s) { StateFields(f, s); });
}

}  // namespace tapsim::sim
