// Model D as a TappingModel (MODELS.md, "Model D: granular dynamics"): soft
// disks (DemEngine) in a container that a tap moves as a half sine,
//   z_c(t) = z0 sin(omega t) for 0 <= t <= pi/omega, then at rest at 0,
//   z0 = Gamma g / omega^2,
// after which the bed settles. A deposit (Prepare, or a tap) ends when the
// kinetic energy (translation + rotation) per disk has stayed below rest_ke
// (m g d) for rest_time (sqrt(d/g)) without a break, counted after the
// pulse; or at max_steps_per_tap steps, reported as Observation.capped.
//
// Measured per tap: A = (highest centre-of-mass height during the tap,
// relative to the floor's rest position z = 0) / (centre-of-mass height at
// rest before the tap), reported as Observation.expansion (TaskRun turns it
// into epsilon = sqrt(A - 1)). Centre of mass: the plain mean of the disks'
// heights (every DEM disk has mass 1).
//
// Supports: from history (HistorySupports: the earliest valid pair of
// current contacts), which supports() returns and Observe() turns into
// arches. The geometric rule on the same contacts (GeometricSupports with
// contact tolerance 0: exactly the overlapping pairs, the DEM's contacts) is
// kept beside it for comparison, through geometric_supports().
//
// Boundaries: 2D only; the paper's soft walls (Boundary::kSoftWalls) are the
// DEM's walls, and kWalls is accepted as the same. Prepare() refuses others.
//
//   GranularDynamicsModel m(spec, /*task=*/0);
//   TAPSIM_RETURN_IF_ERROR(m.Prepare());
//   TAPSIM_RETURN_IF_ERROR(m.Tap(/*gamma=*/5.0, /*tap_index=*/1));
//   Observation o = m.Observe();  // o.expansion = A
#ifndef TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_GRANULAR_DYNAMICS_MODEL_H_
#define TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_GRANULAR_DYNAMICS_MODEL_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/analysis/arches.h"
#include "sim/analysis/supports.h"
#include "sim/models/granular_dynamics/dem.h"
#include "sim/models/model_params.h"
#include "sim/models/tapping_model.h"

namespace tapsim::sim {

// Model D's parameters (for ModelParamDefs(ModelKind::kD)).
const std::vector<ParamDef>& GranularDynamicsParamDefs();

// The contact law and time step a model D spec gives the DEM engine (its
// mu, k_n, gamma_n, k_s, gamma_s and dt).
granular_dynamics::DemParams DemParamsOf(const SweepSpec& spec);

class GranularDynamicsModel final : public TappingModel {
 public:
  GranularDynamicsModel(const SweepSpec& spec, int task);

  // The dilute column (stream kInitialPlacement), jittered positions and
  // small random velocities (stream kGranularDynamics, tap 0), then settling
  // with the container at rest. INVALID_ARGUMENT for a 3D or periodic
  // container, no particles, or parameters out of range (omega <= 0, ...).
  absl::Status Prepare() override;
  // One half-sine tap at `gamma`, then settling. REQUIRES: Prepare() or
  // RestoreState() succeeded. The tap draws no random numbers.
  absl::Status Tap(double gamma, uint32_t tap_index) override;
  Observation Observe() const override;
  const Bed& bed() const override { return bed_; }
  const Supports* supports() const override { return &supports_; }
  std::string SaveState() const override;
  absl::Status RestoreState(absl::string_view bytes) override;

  // The geometric-rule supports of the current bed, and their arches.
  const Supports& geometric_supports() const { return geometric_; }
  ArchStats GeometricArches() const { return FindArches(geometric_); }
  // REQUIRES: Prepare() or RestoreState() succeeded.
  const granular_dynamics::DemEngine& dem() const { return *dem_; }
  // DEM steps of the last deposit (Prepare or Tap), pulse included.
  int64_t last_steps() const { return last_steps_; }
  double omega() const { return omega_; }

 private:
  // Runs the DEM: the half-sine pulse of amplitude z0 (none if z0 == 0),
  // then at rest until the rest rule or the cap. Records the highest
  // centre-of-mass height, the steps and whether the cap was hit.
  void Run(double z0);
  // INVALID_ARGUMENT unless the container and the parameters are usable.
  absl::Status CheckSettings() const;
  // The bed view (positions relative to the container's floor) alone.
  void SyncBed();
  // Bed view and both kinds of supports from the DEM state.
  absl::Status Sync();
  // The state SaveState writes and RestoreState reads, in order
  // (sim/checkpoint_fields.h).
  template <typename Fields, typename Self>
  static void StateFields(Fields& f, Self& s);

  Container container_;
  int particles_;
  granular_dynamics::DemParams params_;
  double omega_;
  int64_t max_steps_;
  double rest_ke_, rest_time_, column_phi_;
  uint64_t seed_;
  uint32_t task_;

  std::optional<granular_dynamics::DemEngine> dem_;
  Bed bed_;
  Supports supports_, geometric_;
  double last_expansion_ = 1.0;
  double last_max_cm_ = 0.0;
  int64_t last_steps_ = 0;
  bool last_capped_ = false;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_GRANULAR_DYNAMICS_MODEL_H_
