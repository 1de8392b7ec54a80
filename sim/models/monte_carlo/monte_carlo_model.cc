#include "sim/models/monte_carlo/monte_carlo_model.h"

#include "sim/checkpoint.h"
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

std::string MonteCarloModel::SaveState() const {
  ByteWriter w;
  w.Header(kStateTag, kStateVersion);
  w.WriteBed(bed_);
  w.F64(last_expansion_);
  w.I64(last_.sweeps);
  w.I64(last_.trials);
  w.I64(last_.accepted);
  w.U8(last_.capped);
  w.U32(static_cast<uint32_t>(last_.max_recent_accepted));
  return w.Release();
}

absl::Status MonteCarloModel::RestoreState(absl::string_view bytes) {
  ByteReader r(bytes);
  TAPSIM_RETURN_IF_ERROR(r.Header(kStateTag, kStateVersion).status());
  TAPSIM_ASSIGN_OR_RETURN(Bed bed, r.ReadBed());
  if (bed.size() != particles_ || bed.container.dim != container_.dim) {
    return absl::InvalidArgumentError("checkpoint: bed does not match the spec");
  }
  TAPSIM_ASSIGN_OR_RETURN(last_expansion_, r.F64());
  TAPSIM_ASSIGN_OR_RETURN(last_.sweeps, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(last_.trials, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(last_.accepted, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(uint8_t capped, r.U8());
  TAPSIM_ASSIGN_OR_RETURN(uint32_t max_recent, r.U32());
  if (!r.done()) return absl::DataLossError("checkpoint: trailing bytes");
  last_.capped = capped != 0;
  last_.max_recent_accepted = static_cast<int>(max_recent);
  bed_ = std::move(bed);
  return absl::OkStatus();
}

}  // namespace tapsim::sim
