#include "sim/models/granular_dynamics/granular_dynamics_model.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim/checkpoint_fields.h"
#include "sim/models/granular_dynamics/history_supports.h"
#include "sim/models/initial_column.h"
#include "sim/rng/stream_ids.h"
#include "util/status_macros.h"

namespace tapsim::sim {

namespace {

using granular_dynamics::DemEngine;

// Soft disks overlap: at rest, a bottom disk under a column of n disks by
// about n m g / k_n. A tenth of a diameter is far beyond any bed the paper's
// stiffness leaves, and far short of disks piled on each other.
constexpr double kRestoredMaxSoftOverlap = 0.1;

constexpr uint32_t kStateTag = 0x44445354;  // "TSDD"
constexpr uint32_t kStateVersion = 1;
constexpr double kRadius = 0.5;  // monodisperse, d = 1
constexpr double kPi = 3.14159265358979323846;
// Initial jitter (MODELS.md, issue 5: a regular start settles into columns;
// the column is random already, this only breaks residual symmetry): each
// coordinate moves uniformly in +-kJitterPosition (d), kept inside the walls
// and above the floor, and each velocity component is uniform in
// +-kJitterSpeed (sqrt(g d)). The dilute column (phi 0.2) leaves room: an
// overlap the jitter might create is at most 2 kJitterPosition, which the
// soft contact resolves in a few steps.
constexpr double kJitterPosition = 0.01;
constexpr double kJitterSpeed = 0.1;

double MeanHeight(const DemEngine& dem) {
  double sum = 0.0;
  for (double z : dem.z()) sum += z;
  return dem.size() > 0 ? sum / dem.size() : 0.0;
}

}  // namespace

const std::vector<ParamDef>& GranularDynamicsParamDefs() {
  // The paper's contact law (Sec. II D, MODELS.md) as defaults. The paper
  // does not print omega; 1.65 is calibrated at the paper-D set-up (512
  // disks, W = 12.39, seed 1, 3-4 taps each at Gamma = 5, 10, 15, slope of
  // A - 1 against Gamma^2 fitted through the origin): omega = 1.6 gave
  // 0.0171, 1.8 gave 0.0132, 2.0 gave 0.0106 (slope ~ 0.043 / omega^2);
  // 1.65 gave 0.0157 +- 0.0004 (21 taps, seeds 1 and 2) against the
  // paper's 0.0159.
  static const auto* const kDefs = new std::vector<ParamDef>{
      {"omega", 1.65, 0.01, 1000, false, "sqrt(g/d)",
       "angular frequency of the half-sine tap z0 sin(omega t), 0 <= t <= pi/omega; "
       "z0 = Gamma g / omega^2. Chosen so that A follows the paper's 0.0159 Gamma^2 + 1"},
      {"max_steps_per_tap", 5e7, 1, 1e12, true, "steps",
       "cap on DEM steps per deposit (pulse and settling); a capped deposit is reported "
       "(capped column)"},
      {"rest_ke", 1e-6, 0, 1, false, "m g d",
       "the bed is at rest when the kinetic energy (translation + rotation) per disk stays "
       "below this for rest_time"},
      {"rest_time", 0.5, 0, 1000, false, "sqrt(d/g)",
       "how long the kinetic energy must stay below rest_ke, counted after the pulse"},
      {"column_phi", 0.2, 0.01, 0.5, false, "",
       "packing fraction of the dilute random column the first deposit starts from"},
      {"mu", 0.5, 0, 10, false, "", "Coulomb friction coefficient of every contact"},
      {"k_n", 1e5, 1, 1e9, false, "m g / d", "normal spring constant"},
      {"gamma_n", 300, 0, 1e6, false, "m sqrt(g/d)", "normal damping coefficient"},
      {"k_s", 2.0 / 7.0 * 1e5, 0, 1e9, false, "m g / d", "tangential spring constant"},
      {"gamma_s", 200, 0, 1e6, false, "m sqrt(g/d)", "tangential damping coefficient"},
      {"dt", 1e-4, 1e-7, 1e-2, false, "sqrt(d/g)", "time step of the velocity Verlet integrator"},
  };
  return *kDefs;
}

granular_dynamics::DemParams DemParamsOf(const SweepSpec& spec) {
  granular_dynamics::DemParams p;
  p.mu = Param(spec, "mu");
  p.k_n = Param(spec, "k_n");
  p.gamma_n = Param(spec, "gamma_n");
  p.k_s = Param(spec, "k_s");
  p.gamma_s = Param(spec, "gamma_s");
  p.dt = Param(spec, "dt");
  return p;
}

GranularDynamicsModel::GranularDynamicsModel(const SweepSpec& spec, int task)
    : container_(spec.container),
      particles_(spec.particles),
      params_(DemParamsOf(spec)),
      omega_(Param(spec, "omega")),
      max_steps_(static_cast<int64_t>(Param(spec, "max_steps_per_tap"))),
      rest_ke_(Param(spec, "rest_ke")),
      rest_time_(Param(spec, "rest_time")),
      column_phi_(Param(spec, "column_phi")),
      seed_(spec.seed),
      task_(static_cast<uint32_t>(task)),
      supports_(Supports::Unsupported(spec.particles, 2)),
      geometric_(Supports::Unsupported(spec.particles, 2)) {}

absl::Status GranularDynamicsModel::CheckSettings() const {
  if (container_.dim != 2 || container_.periodic_x()) {
    return absl::InvalidArgumentError("model D needs a 2D container with (soft) side walls");
  }
  if (particles_ < 1) return absl::InvalidArgumentError("model D needs at least one particle");
  if (!(omega_ > 0) || !std::isfinite(omega_)) {
    return absl::InvalidArgumentError("omega must be finite and > 0");
  }
  if (max_steps_ < 1) return absl::InvalidArgumentError("max_steps_per_tap must be >= 1");
  if (!(rest_ke_ >= 0) || !(rest_time_ >= 0) || !std::isfinite(rest_time_)) {
    return absl::InvalidArgumentError("rest_ke and rest_time must be finite and >= 0");
  }
  return absl::OkStatus();
}

absl::Status GranularDynamicsModel::Prepare() {
  TAPSIM_RETURN_IF_ERROR(CheckSettings());
  RandomStream place(seed_, StreamId::kInitialPlacement, task_, 0);
  TAPSIM_ASSIGN_OR_RETURN(Bed column,
                          PlaceDiluteColumn(container_, particles_, kRadius, column_phi_, place));
  RandomStream jitter(seed_, StreamId::kGranularDynamics, task_, 0);
  auto pm = [&jitter](double range) { return range * (2.0 * jitter.Uniform() - 1.0); };
  std::vector<double> x(particles_), z(particles_);
  for (int k = 0; k < particles_; ++k) {
    const double r = column.radius[k];
    x[k] = std::clamp(column.pos[k].x() + pm(kJitterPosition), r, container_.width - r);
    z[k] = std::max(column.pos[k].z() + pm(kJitterPosition), r);
  }
  TAPSIM_ASSIGN_OR_RETURN(DemEngine dem,
                          DemEngine::Create(params_, container_.width, std::move(x), std::move(z),
                                            column.radius, /*floor_z=*/0.0));
  for (int k = 0; k < particles_; ++k) {
    const double vx = pm(kJitterSpeed), vz = pm(kJitterSpeed);
    dem.SetVelocity(k, vx, vz, 0.0);
  }
  dem_.emplace(std::move(dem));
  Run(/*z0=*/0.0);
  last_expansion_ = 1.0;
  return Sync();
}

absl::Status GranularDynamicsModel::Tap(double gamma, uint32_t /*tap_index*/) {
  if (!dem_) return absl::FailedPreconditionError("Tap before Prepare or RestoreState");
  if (!(gamma >= 0) || !std::isfinite(gamma)) {
    return absl::InvalidArgumentError(absl::StrCat("Gamma must be finite and >= 0, got ", gamma));
  }
  const double rest_cm = MeanHeight(*dem_);
  Run(gamma * params_.g / (omega_ * omega_));
  last_expansion_ = last_max_cm_ / rest_cm;
  return Sync();
}

// The container's height and velocity at the end of each step, t = s dt
// from the start of the tap: the half sine while t <= pi/omega, then 0.
// The rest clock runs only after the pulse and restarts whenever the
// kinetic energy per disk reaches rest_ke.
void GranularDynamicsModel::Run(double z0) {
  DemEngine& dem = *dem_;
  const double dt = dem.params().dt;
  const int64_t pulse_steps =
      z0 > 0 ? static_cast<int64_t>(std::floor(kPi / omega_ / dt * (1.0 + 1e-12))) : 0;
  const int64_t rest_steps = static_cast<int64_t>(std::ceil(rest_time_ / dt * (1.0 - 1e-12)));
  const double ke_limit = rest_ke_ * dem.size();
  double max_cm = MeanHeight(dem);
  int64_t quiet = 0, s = 0;
  last_capped_ = false;
  for (;;) {
    if (s >= max_steps_) {
      last_capped_ = true;
      break;
    }
    ++s;
    if (s <= pulse_steps) {
      const double t = s * dt;
      dem.Step(z0 * std::sin(omega_ * t), z0 * omega_ * std::cos(omega_ * t));
    } else {
      dem.Step(0.0, 0.0);
    }
    max_cm = std::max(max_cm, MeanHeight(dem));
    if (s <= pulse_steps) continue;
    quiet = dem.KineticEnergy() < ke_limit ? quiet + 1 : 0;
    if (quiet >= rest_steps) break;
  }
  last_steps_ = s;
  last_max_cm_ = max_cm;
}

void GranularDynamicsModel::SyncBed() {
  const DemEngine& dem = *dem_;
  bed_.container = container_;
  bed_.pos.resize(dem.size());
  for (int k = 0; k < dem.size(); ++k) {
    bed_.pos[k] = Vec3(dem.x()[k], 0.0, dem.z()[k] - dem.container_z());
  }
  bed_.radius = dem.radius();
}

absl::Status GranularDynamicsModel::Sync() {
  SyncBed();
  const DemEngine& dem = *dem_;
  supports_ = granular_dynamics::HistorySupports(dem);
  GeometricOptions opt;
  opt.contact_tolerance = 0.0;  // overlaps only: the DEM's own contacts
  TAPSIM_ASSIGN_OR_RETURN(geometric_, GeometricSupports(bed_, opt));
  return absl::OkStatus();
}

Observation GranularDynamicsModel::Observe() const {
  Observation o = MeasureBed(bed_, HeightRule::kHighestTop, last_expansion_);
  AddArches(supports_, o);
  o.capped = last_capped_;
  return o;
}

// The DEM state, then the model's own fields; bed and supports are derived
// from the DEM state again on restore.
template <typename Fields, typename Self>
void GranularDynamicsModel::StateFields(Fields& f, Self& s) {
  f.Nested(s.dem_);
  f.Check([&] { return s.dem_->size() == s.particles_ && s.dem_->width() == s.container_.width; },
          "checkpoint: DEM state does not match the spec");
  f.F64(s.last_expansion_);
  f.F64(s.last_max_cm_);
  f.I64(s.last_steps_);
  f.Bool(s.last_capped_);
}

std::string GranularDynamicsModel::SaveState() const {
  return SaveFields(kStateTag, kStateVersion, [this](FieldWriter& f) { StateFields(f, *this); });
}

absl::Status GranularDynamicsModel::RestoreState(absl::string_view bytes) {
  TAPSIM_RETURN_IF_ERROR(CheckSettings());
  TAPSIM_RETURN_IF_ERROR(
      RestoreFields(bytes, kStateTag, kStateVersion, *this,
                    [](FieldReader& f, GranularDynamicsModel& s) { StateFields(f, s); }));
  // Checked before Sync, whose support analysis a bed of disks piled on each
  // other would make quadratic.
  SyncBed();
  TAPSIM_RETURN_IF_ERROR(CheckRestoredBed(bed_, kRestoredMaxSoftOverlap));
  return Sync();
}

}  // namespace tapsim::sim
