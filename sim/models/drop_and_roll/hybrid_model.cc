#include "sim/models/drop_and_roll/hybrid_model.h"

#include <algorithm>

#include "sim/checkpoint_fields.h"
#include "sim/models/initial_column.h"
#include "sim/rng/stream_ids.h"
#include "util/status_macros.h"

namespace tapsim::sim {
namespace {
constexpr uint32_t kStateTag = 0x41524453;  // "SDRA"
constexpr uint32_t kStateVersion = 1;
constexpr double kRadius = 0.5;  // monodisperse, d = 1
}  // namespace

const std::vector<ParamDef>& HybridParamDefs() {
  // MODELS.md, "Model A": Delta = 0.1 d and T = 0.05 m g d are Barker and
  // Mehta's. The order and the Metropolis length are the paper's open
  // choices, decided by reproduce/model-a-variants.sh's score at the paper's
  // 1000 spheres (issue 18): order 1 with 2000 sweeps passed 5 of 9 criteria,
  // the old default (order 0, 200 sweeps; model A version 1) 4. The
  // drop-and-roll step is not in the paper; 0.01 d is model B's (the same
  // "short steps" dynamics).
  static const auto* const kDefs = new std::vector<ParamDef>{
      {"delta", 0.01, 1e-4, 0.5, false, "d",
       "drop-and-roll step: a sphere with no support falls by delta, one with one or two "
       "supports rolls by an arc length delta"},
      {"mc_delta", 0.1, 0, 1, false, "d",
       "half-side of the cube of Metropolis trial displacements after each expansion"},
      {"mc_temperature", 0.05, 1e-6, 100, false, "mgd",
       "temperature of the Metropolis compaction in the field U = sum m g z"},
      {"mc_sweeps", 2000, 0, 1e6, true, "sweeps",
       "Metropolis sweeps after each expansion (every sphere once per sweep); 2000 scored "
       "best with order 1 at the paper's size (README, \"Model A's choices\")"},
      {"max_moves_per_sphere", 1e6, 1, 1e12, false, "moves",
       "cap on drop-and-roll moves per deposition, per sphere; a capped deposition is "
       "reported (capped column)"},
      {"order", 1, 0, 2, true, "",
       "drop-and-roll order: 0 = one step of a random unstable sphere at a time, all falling "
       "together; 1 = the lowest unstable sphere rolls until it is stable, then the next; "
       "2 = a random unstable sphere rolls until it is stable, then the next draw "
       "(reproduce/model-a-variants.sh compares them)"},
      {"column_phi", 0.2, 0.01, 0.5, false, "",
       "packing fraction of the dilute random column the first deposit starts from"},
  };
  return *kDefs;
}

HybridModel::HybridModel(const SweepSpec& spec, int task)
    : container_(spec.container),
      particles_(spec.particles),
      column_phi_(Param(spec, "column_phi")),
      seed_(spec.seed),
      task_(static_cast<uint32_t>(task)),
      supports_(Supports::Unsupported(spec.particles, 3)) {
  params_.delta = Param(spec, "delta");
  params_.order = static_cast<drop_and_roll::DrOrder>(static_cast<int>(Param(spec, "order")));
  params_.max_moves = static_cast<int64_t>(
      std::min(9.0e18, Param(spec, "max_moves_per_sphere") * static_cast<double>(particles_)));
  mc_.step = Param(spec, "mc_delta");
  mc_.temperature = Param(spec, "mc_temperature");
  mc_.sweeps = static_cast<int>(Param(spec, "mc_sweeps"));
}

void HybridModel::Settle(uint32_t tap_index) {
  RandomStream mc(seed_, StreamId::kHybridMonteCarlo, task_, tap_index);
  last_mc_ = drop_and_roll::McCompact(bed_, mc_, mc);
  supports_ = Supports::Unsupported(particles_, 3);
  RandomStream dr(seed_, StreamId::kBallistic, task_, tap_index);
  last_ = drop_and_roll::DrDeposit(bed_, supports_, params_, dr);
}

absl::Status HybridModel::Prepare() {
  if (container_.dim != 3) return absl::InvalidArgumentError("model A needs a 3D container");
  // The contact geometry takes each neighbour at one image: the periods must
  // exceed two contact distances with room to spare.
  if (container_.width < 3 || container_.depth < 3) {
    return absl::InvalidArgumentError("model A needs a box at least 3 d wide and deep");
  }
  RandomStream place(seed_, StreamId::kInitialPlacement, task_, 0);
  TAPSIM_ASSIGN_OR_RETURN(bed_,
                          PlaceDiluteColumn(container_, particles_, kRadius, column_phi_, place));
  last_expansion_ = 1.0;
  Settle(0);
  return absl::OkStatus();
}

absl::Status HybridModel::Tap(double expansion, uint32_t tap_index) {
  for (auto& p : bed_.pos) p.z() *= expansion;  // homogeneous: no gap shrinks
  last_expansion_ = expansion;
  Settle(tap_index);
  return absl::OkStatus();
}

Observation HybridModel::Observe() const {
  Observation o = MeasureBed(bed_, HeightRule::kHighestTop, last_expansion_);
  AddArches(supports_, o);
  o.capped = last_.capped;
  return o;
}

template <typename Fields, typename Self>
void HybridModel::StateFields(Fields& f, Self& s) {
  f.Bed(s.bed_, s.container_, s.particles_);
  f.Supports(s.supports_, s.particles_, 3);
  f.F64(s.last_expansion_);
  f.I64(s.last_.moves);
  f.I64(s.last_.falls);
  f.I64(s.last_.rolls);
  f.I64(s.last_.grooves);
  f.I64(s.last_.zero_moves);
  f.Bool(s.last_.capped);
  f.I64(s.last_mc_.trials);
  f.I64(s.last_mc_.accepted);
}

std::string HybridModel::SaveState() const {
  return SaveFields(kStateTag, kStateVersion, [this](FieldWriter& f) { StateFields(f, *this); });
}

absl::Status HybridModel::RestoreState(absl::string_view bytes) {
  return RestoreFields(bytes, kStateTag, kStateVersion, *this,
                       [](FieldReader& f, HybridModel& s) { StateFields(f, s); });
}

}  // namespace tapsim::sim
