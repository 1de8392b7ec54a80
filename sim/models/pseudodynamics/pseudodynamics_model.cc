#include "sim/models/pseudodynamics/pseudodynamics_model.h"

#include <algorithm>
#include <cmath>

#include "sim/checkpoint_fields.h"
#include "sim/models/initial_column.h"
#include "sim/models/model_params.h"
#include "sim/rng/stream_ids.h"
#include "util/status_macros.h"

namespace tapsim::sim {
namespace {
constexpr uint32_t kStateTag = 0x42445354;  // "TSDB"
constexpr uint32_t kStateVersion = 1;
constexpr double kRadius = 0.5;  // monodisperse, d = 1
}  // namespace

PseudodynamicsModel::PseudodynamicsModel(const SweepSpec& spec, int task)
    : container_(spec.container),
      particles_(spec.particles),
      rd_sweeps_(static_cast<int>(Param(spec, "n_rd"))),
      rd_range_(Param(spec, "rd_range")),
      law_(static_cast<pseudodynamics::ExpansionLaw>(static_cast<int>(Param(spec, "expansion_law")))),
      column_phi_(Param(spec, "column_phi")),
      seed_(spec.seed),
      task_(static_cast<uint32_t>(task)),
      supports_(Supports::Unsupported(spec.particles, 2)) {
  params_.delta = Param(spec, "delta");
  params_.max_moves = static_cast<int64_t>(
      std::min(9.0e18, Param(spec, "max_moves_per_disk") * static_cast<double>(particles_)));
}

absl::Status PseudodynamicsModel::Deposit(uint32_t tap_index) {
  supports_ = Supports::Unsupported(particles_, 2);
  RandomStream rng(seed_, StreamId::kPseudodynamics, task_, tap_index);
  last_ = pseudodynamics::PdDeposit(bed_, supports_, params_, rng);
  return absl::OkStatus();
}

absl::Status PseudodynamicsModel::Prepare() {
  RandomStream place(seed_, StreamId::kInitialPlacement, task_, 0);
  TAPSIM_ASSIGN_OR_RETURN(bed_,
                          PlaceDiluteColumn(container_, particles_, kRadius, column_phi_, place));
  last_expansion_ = 1.0;
  last_displacements_ = 0;
  return Deposit(0);
}

absl::Status PseudodynamicsModel::Tap(double expansion, uint32_t tap_index) {
  pseudodynamics::Expand(bed_, expansion, law_);
  RandomStream rd(seed_, StreamId::kRandomDisplacement, task_, tap_index);
  last_displacements_ = pseudodynamics::RandomDisplacements(bed_, rd_sweeps_, rd_range_, rd);
  last_expansion_ = expansion;
  return Deposit(tap_index);
}

Observation PseudodynamicsModel::Observe() const {
  Observation o = MeasureBed(bed_, HeightRule::kHighestTop, last_expansion_);
  AddArches(supports_, o);
  o.capped = last_.capped;
  return o;
}

template <typename Fields, typename Self>
void PseudodynamicsModel::StateFields(Fields& f, Self& s) {
  f.Bed(s.bed_, s.container_, s.particles_);
  f.Supports(s.supports_, s.particles_, 2);
  f.F64(s.last_expansion_);
  f.I64(s.last_displacements_);
  f.I64(s.last_.moves);
  f.I64(s.last_.falls);
  f.I64(s.last_.rolls);
  f.I64(s.last_.zero_moves);
  f.Bool(s.last_.capped);
}

std::string PseudodynamicsModel::SaveState() const {
  return SaveFields(kStateTag, kStateVersion, [this](FieldWriter& f) { StateFields(f, *this); });
}

absl::Status PseudodynamicsModel::RestoreState(absl::string_view bytes) {
  return RestoreFields(bytes, kStateTag, kStateVersion, *this,
                       [](FieldReader& f, PseudodynamicsModel& s) { StateFields(f, s); });
}

}  // namespace tapsim::sim
