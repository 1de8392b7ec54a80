#include "sim/models/pseudodynamics/pseudodynamics_model.h"

#include <algorithm>
#include <cmath>

#include "sim/checkpoint.h"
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

std::string PseudodynamicsModel::SaveState() const {
  ByteWriter w;
  w.Header(kStateTag, kStateVersion);
  w.WriteBed(bed_);
  w.WriteSupports(supports_);
  w.F64(last_expansion_);
  w.I64(last_displacements_);
  w.I64(last_.moves);
  w.I64(last_.falls);
  w.I64(last_.rolls);
  w.I64(last_.zero_moves);
  w.U8(last_.capped);
  return w.Release();
}

absl::Status PseudodynamicsModel::RestoreState(absl::string_view bytes) {
  ByteReader r(bytes);
  TAPSIM_RETURN_IF_ERROR(r.Header(kStateTag, kStateVersion).status());
  TAPSIM_ASSIGN_OR_RETURN(Bed bed, r.ReadBed());
  if (bed.size() != particles_ || bed.container.dim != 2) {
    return absl::InvalidArgumentError("checkpoint: bed does not match the spec");
  }
  TAPSIM_ASSIGN_OR_RETURN(Supports s, r.ReadSupports(particles_, 2));
  TAPSIM_ASSIGN_OR_RETURN(last_expansion_, r.F64());
  TAPSIM_ASSIGN_OR_RETURN(last_displacements_, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(last_.moves, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(last_.falls, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(last_.rolls, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(last_.zero_moves, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(uint8_t capped, r.U8());
  if (!r.done()) return absl::DataLossError("checkpoint: trailing bytes");
  last_.capped = capped != 0;
  bed_ = std::move(bed);
  supports_ = std::move(s);
  return absl::OkStatus();
}

}  // namespace tapsim::sim
