#include "sim/models/granular_dynamics/dem.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "util/status_macros.h"

namespace tapsim::sim::granular_dynamics {
namespace {

constexpr uint32_t kDemTag = 0x4d454454;  // "TDEM"
constexpr uint32_t kDemVersion = 1;
constexpr double kMass = 1.0;  // every disk; MODELS.md: m = 1
constexpr double kInvMass = 1.0 / kMass;
// Largest particle count a checkpoint may claim (guards allocation on load).
constexpr uint64_t kMaxDisks = uint64_t{1} << 26;

absl::Status CheckParams(const DemParams& p) {
  if (!(p.k_n > 0)) return absl::InvalidArgumentError("DemParams.k_n must be > 0");
  if (!(p.k_s >= 0)) return absl::InvalidArgumentError("DemParams.k_s must be >= 0");
  if (!(p.gamma_n >= 0)) return absl::InvalidArgumentError("DemParams.gamma_n must be >= 0");
  if (!(p.gamma_s >= 0)) return absl::InvalidArgumentError("DemParams.gamma_s must be >= 0");
  if (!(p.mu >= 0)) return absl::InvalidArgumentError("DemParams.mu must be >= 0");
  if (!(p.dt > 0)) return absl::InvalidArgumentError("DemParams.dt must be > 0");
  if (!std::isfinite(p.g)) return absl::InvalidArgumentError("DemParams.g must be finite");
  if (!(p.skin > 0)) return absl::InvalidArgumentError("DemParams.skin must be > 0");
  return absl::OkStatus();
}

// F_t = -min(mu |F_n|, |F_s|) sign(zeta), read literally (paper Eq. 2): the
// magnitude is the smaller of the Coulomb limit and |F_s|, the direction is
// always against the spring's stretch, and sign(0) = 0. While the elastic
// term -k_s zeta dominates F_s this is the usual Cundall-Strack law (F_t =
// F_s below the limit, mu |F_n| against the stretch at it); the readings
// differ only while the damper outweighs the spring and pulls the other way,
// where F_s would point along zeta and this F_t does not.
// On slip (|F_s| > mu |F_n|) the spring is shortened so that
// k_s |zeta| = mu |F_n|, the usual choice: the stretch never stores more
// than the limit, and is never lengthened to reach it. (LAMMPS instead
// rescales so that the whole F_s, damper included, meets the limit.)
// Returns F_t and updates the spring stretch *zeta.
inline double TangentialForce(const DemParams& p, double f_n, double v_t, double* zeta) {
  const double f_s = -p.k_s * *zeta - p.gamma_s * v_t;
  const double limit = p.mu * std::abs(f_n);
  double magnitude = std::abs(f_s);
  if (magnitude > limit) {
    magnitude = limit;
    if (p.k_s * std::abs(*zeta) > limit) *zeta = std::copysign(limit / p.k_s, *zeta);
  }
  return *zeta > 0 ? -magnitude : (*zeta < 0 ? magnitude : 0.0);
}

// The two halves of a velocity Verlet step (DemEngine::Step), as free
// functions over distinct arrays (restrict), which GCC vectorizes.
void Kick(int n, double half, const double* __restrict fx, const double* __restrict fz,
          const double* __restrict torque, const double* __restrict inv_inertia,
          double* __restrict vx, double* __restrict vz, double* __restrict omega) {
  for (int k = 0; k < n; ++k) {
    vx[k] += half * fx[k] * kInvMass;
    vz[k] += half * fz[k] * kInvMass;
    omega[k] += half * torque[k] * inv_inertia[k];
  }
}

// Kick, then drift; returns whether some disk is now farther than
// sqrt(limit2) from its reference position.
bool KickDrift(int n, double dt, double limit2, const double* __restrict fx,
               const double* __restrict fz, const double* __restrict torque,
               const double* __restrict inv_inertia, const double* __restrict x_ref,
               const double* __restrict z_ref, double* __restrict vx, double* __restrict vz,
               double* __restrict omega, double* __restrict x, double* __restrict z,
               double* __restrict angle) {
  const double half = 0.5 * dt;
  int moved = 0;
  for (int k = 0; k < n; ++k) {
    vx[k] += half * fx[k] * kInvMass;
    vz[k] += half * fz[k] * kInvMass;
    omega[k] += half * torque[k] * inv_inertia[k];
    x[k] += dt * vx[k];
    z[k] += dt * vz[k];
    angle[k] += dt * omega[k];
    const double dx = x[k] - x_ref[k], dz = z[k] - z_ref[k];
    if (dx * dx + dz * dz > limit2) moved = 1;  // (not |=: that one GCC 12 won't vectorize)
  }
  return moved != 0;
}

}  // namespace

absl::StatusOr<DemEngine> DemEngine::Create(const DemParams& params, double width,
                                            std::vector<double> x, std::vector<double> z,
                                            std::vector<double> radius, double floor_z) {
  TAPSIM_RETURN_IF_ERROR(CheckParams(params));
  if (!(width > 0)) return absl::InvalidArgumentError("width must be > 0");
  if (x.size() != z.size()) return absl::InvalidArgumentError("x and z differ in size");
  if (radius.empty()) radius.assign(x.size(), 0.5);
  if (radius.size() != x.size()) return absl::InvalidArgumentError("radius and x differ in size");
  for (double r : radius) {
    if (!(r > 0)) return absl::InvalidArgumentError("every radius must be > 0");
  }
  DemEngine e;
  e.params_ = params;
  e.width_ = width;
  e.container_z_ = floor_z;
  e.x_ = std::move(x);
  e.z_ = std::move(z);
  e.radius_ = std::move(radius);
  const size_t n = e.x_.size();
  e.vx_.assign(n, 0.0);
  e.vz_.assign(n, 0.0);
  e.angle_.assign(n, 0.0);
  e.omega_.assign(n, 0.0);
  e.wall_formed_.assign(kWalls * n, -1);
  e.wall_zeta_.assign(kWalls * n, 0.0);
  e.Init();
  e.RebuildNeighbors();
  // Initial forces for the first half kick; no time has passed, so springs
  // of initial contacts are created but not advanced.
  e.ComputeForces(/*advance_springs=*/false);
  return e;
}

// Derived, non-state arrays (recomputed after Create and Load).
void DemEngine::Init() {
  const size_t n = x_.size();
  inv_inertia_.resize(n);
  max_radius_ = 0.0;
  for (size_t k = 0; k < n; ++k) {
    inv_inertia_[k] = 1.0 / (0.5 * kMass * radius_[k] * radius_[k]);  // solid disk
    max_radius_ = std::max(max_radius_, radius_[k]);
  }
  fx_.resize(n, 0.0);
  fz_.resize(n, 0.0);
  torque_.resize(n, 0.0);
  sweep_order_.resize(n);
  for (size_t k = 0; k < n; ++k) sweep_order_[k] = static_cast<int32_t>(k);
  sweep_order_sorted_ = false;
  column_.resize(n);
  pair_end_.reserve(n);
  for (std::vector<int32_t>& c : wall_candidates_) c.reserve(n);
  kernel_ = BestKernel();
}

void DemEngine::SetVelocity(int i, double vx, double vz, double omega) {
  vx_[i] = vx;
  vz_[i] = vz;
  omega_[i] = omega;
}

// Velocity Verlet (kick-drift-kick), forces computed once per step:
//   v(t+dt/2) = v(t) + dt/2 F(t)/m;  x(t+dt) = x(t) + dt v(t+dt/2);
//   F(t+dt) = F(x(t+dt), v(t+dt/2));  v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m.
// The velocity-dependent terms (damping, v_t) use the half-step velocity,
// the common practical choice (LAMMPS's nve/sphere + pair granular does the
// same): second order for the conservative part (symplectic, time
// reversible), while the dissipative part lags by dt/2, a first-order error
// of relative size ~ gamma dt / m_eff (0.03-0.06 here; it is why a head-on
// collision gives e = 0.0554 against the analytic 0.0583). The spring
// stretch zeta += v_t(t+dt/2) dt is the midpoint rule, second order.
//
// The drift half also checks the neighbour list: it is rebuilt once some
// disk has moved more than skin / 2 since the last build.
void DemEngine::Step(double container_z, double container_vz) {
  const double dt = params_.dt;
  const int n = size();
  const bool moved =
      KickDrift(n, dt, 0.25 * params_.skin * params_.skin, fx_.data(), fz_.data(), torque_.data(),
                inv_inertia_.data(), x_ref_.data(), z_ref_.data(), vx_.data(), vz_.data(),
                omega_.data(), x_.data(), z_.data(), angle_.data());
  container_z_ = container_z;
  container_vz_ = container_vz;
  ++step_;
  if (moved) {
    RebuildNeighbors();
  } else if (std::abs(container_z_ - floor_ref_) > 0.5 * params_.skin) {
    UpdateFloorCandidates();
  }
  ComputeForces(/*advance_springs=*/true);
  Kick(n, 0.5 * dt, fx_.data(), fz_.data(), torque_.data(), inv_inertia_.data(), vx_.data(),
       vz_.data(), omega_.data());
}

void DemEngine::Run(int64_t n) {
  for (int64_t s = 0; s < n; ++s) Step(container_z_, 0.0);
}

// Broad phase: sort and sweep in z within columns. The box is cut into
// columns at least reach = 2 max_radius + skin wide (a pair lies in one
// column or two neighbouring ones) and the disks are kept sorted by
// (column, z) in sweep_order_: by an insertion sort between rebuilds, since
// no disk moves more than skin / 2 between them, after a full sort on the
// first. Nothing costs in proportion to the empty height of an expanded bed
// (MODELS.md), nor to the width times the disks.
void DemEngine::SortForSweep(double reach) {
  const int n = size();
  const double* x = x_.data();
  const double* z = z_.data();
  const int columns = std::max(1, static_cast<int>(width_ / (reach * (1.0 + 1e-6))));
  const double per_width = columns / width_;
  for (int k = 0; k < n; ++k) {
    column_[k] = std::clamp(static_cast<int32_t>(x[k] * per_width), 0, columns - 1);
  }
  const int32_t* column = column_.data();
  const auto before = [column, z](int32_t a, int32_t b) {
    return column[a] < column[b] ||
           (column[a] == column[b] && (z[a] < z[b] || (z[a] == z[b] && a < b)));
  };
  int32_t* order = sweep_order_.data();
  if (!sweep_order_sorted_) {
    std::sort(order, order + n, before);
    sweep_order_sorted_ = true;
  } else {
    for (int a = 1; a < n; ++a) {
      const int32_t k = order[a];
      int b = a;
      for (; b > 0 && before(k, order[b - 1]); --b) order[b] = order[b - 1];
      order[b] = k;
    }
  }
  column_begin_.assign(columns + 1, 0);
  for (int k = 0; k < n; ++k) ++column_begin_[column[k] + 1];
  for (int c = 0; c < columns; ++c) column_begin_[c + 1] += column_begin_[c];
}

// Lists every pair i < j closer than r_i + r_j + skin, sorted by (i, j), and
// carries the springs of the old list over by a merge of the two sorted
// lists. No contact is lost: a touching pair is closer than the cutoff.
//
// Each disk is tested against those above it in its column and those at
// most reach above or below it in the next column (a window that only moves
// up as the disk does), while the height gap is below reach: a pair with a
// larger gap fails the distance test too. The pairs found then go into
// (i, j) order: a counting sort on i, then an insertion sort of each disk's
// few j.
void DemEngine::RebuildNeighbors() {
  const int n = size();
  const double skin = params_.skin, reach = 2.0 * max_radius_ + skin;
  SortForSweep(reach);
  const double *x = x_.data(), *z = z_.data(), *radius = radius_.data();
  const int32_t* order = sweep_order_.data();
  const int columns = static_cast<int>(column_begin_.size()) - 1;
  found_.clear();
  pair_end_.assign(n, 0);
  const auto test = [&](int32_t ka, int32_t kb) {
    const int32_t i = std::min(ka, kb), j = std::max(ka, kb);
    const double dx = x[j] - x[i], dz = z[j] - z[i], cut = radius[i] + radius[j] + skin;
    if (dx * dx + dz * dz < cut * cut) {
      found_.push_back({i, j});
      ++pair_end_[i];
    }
  };
  for (int c = 0; c < columns; ++c) {
    const int begin = column_begin_[c], end = column_begin_[c + 1];
    const int next_end = c + 1 < columns ? column_begin_[c + 2] : end;
    int window = end;  // first disk of column c + 1 not below the current disk's reach
    for (int a = begin; a < end; ++a) {
      const int32_t ka = order[a];
      const double za = z[ka];
      for (int b = a + 1; b < end && z[order[b]] - za < reach; ++b) test(ka, order[b]);
      while (window < next_end && za - z[order[window]] >= reach) ++window;
      for (int b = window; b < next_end && z[order[b]] - za < reach; ++b) test(ka, order[b]);
    }
  }
  for (int i = 1; i < n; ++i) pair_end_[i] += pair_end_[i - 1];
  scratch_pairs_.resize(found_.size());
  // Filled from the back of each disk's range, leaving pair_end_[i] at its start.
  for (const auto& [i, j] : found_) scratch_pairs_[--pair_end_[i]] = Pair{i, j, -1, 0.0};
  for (int i = 0; i < n; ++i) {
    const int32_t begin = pair_end_[i],
                  end = i + 1 < n ? pair_end_[i + 1] : static_cast<int32_t>(found_.size());
    for (int32_t a = begin + 1; a < end; ++a) {
      const Pair p = scratch_pairs_[a];
      int32_t b = a;
      for (; b > begin && scratch_pairs_[b - 1].j > p.j; --b)
        scratch_pairs_[b] = scratch_pairs_[b - 1];
      scratch_pairs_[b] = p;
    }
  }
  auto old = pairs_.begin();
  for (Pair& p : scratch_pairs_) {
    while (old != pairs_.end() && (old->i < p.i || (old->i == p.i && old->j < p.j))) ++old;
    if (old != pairs_.end() && old->i == p.i && old->j == p.j) {
      p.formed = old->formed;
      p.zeta = old->zeta;
    }
  }
  std::swap(pairs_, scratch_pairs_);
  x_ref_ = x_;
  z_ref_ = z_;
  ++rebuilds_;
  UpdateWallCandidates();
}

// A disk touches a wall only while its overlap there is > 0. Since the last
// rebuild it has moved at most skin / 2 (the rebuild rule), and the floor
// at most skin / 2 since floor_ref_ (Step's rule), so a disk farther than
// skin / 2 (side walls) or skin (floor) from a wall at its reference
// position cannot touch it; the candidates keep twice that margin against
// roundoff. A disk that is no candidate is apart from that wall now, so
// resetting its spring is what WallForces would do this step.
void DemEngine::UpdateWallCandidates() {
  const int n = size();
  const double margin = params_.skin;
  for (int w = 0; w < 2; ++w) {
    std::vector<int32_t>& candidates = wall_candidates_[w];
    candidates.clear();
    for (int k = 0; k < n; ++k) {
      const double gap = (w == 0 ? x_ref_[k] : width_ - x_ref_[k]) - radius_[k];
      const size_t slot = static_cast<size_t>(w) * n + k;
      if (gap < margin) {
        candidates.push_back(k);
      } else {
        wall_formed_[slot] = -1;
        wall_zeta_[slot] = 0.0;
      }
    }
  }
  UpdateFloorCandidates();
}

void DemEngine::UpdateFloorCandidates() {
  const int n = size();
  const double margin = 2.0 * params_.skin;
  floor_ref_ = container_z_;
  std::vector<int32_t>& candidates = wall_candidates_[2];
  candidates.clear();
  for (int k = 0; k < n; ++k) {
    const size_t slot = static_cast<size_t>(2) * n + k;
    if (z_ref_[k] - floor_ref_ - radius_[k] < margin) {
      candidates.push_back(k);
    } else {
      wall_formed_[slot] = -1;
      wall_zeta_[slot] = 0.0;
    }
  }
}

void DemEngine::ComputeForces(bool advance_springs) {
  const int n = size();
  const double weight = kMass * params_.g;
  for (int k = 0; k < n; ++k) {
    fx_[k] = 0.0;
    fz_[k] = -weight;
    torque_[k] = 0.0;
  }
  PairForces(advance_springs);
  WallForces(advance_springs);
}

// Pair contacts in list order, so each disk sums its forces in the same
// order whatever the list's non-touching entries (bit-identical across
// rebuilds). REQUIRES: no two centres coincide.
void DemEngine::PairForces(bool advance_springs) {
  if (kernel_ != DemKernel::kScalar) {
    PairForcesBatched(advance_springs);
    return;
  }
  // Locals, so the compiler need not reload them after every store.
  const DemParams p = params_;
  const int64_t step = step_;
  const double *x = x_.data(), *z = z_.data(), *vx = vx_.data(), *vz = vz_.data();
  const double *omega = omega_.data(), *radius = radius_.data();
  double *fx = fx_.data(), *fz = fz_.data(), *torque = torque_.data();
  for (Pair& c : pairs_) {
    const int i = c.i, j = c.j;
    const double dx = x[j] - x[i], dz = z[j] - z[i];
    const double r2 = dx * dx + dz * dz, rs = radius[i] + radius[j];
    if (r2 >= rs * rs) {  // apart: the spring, if any, is deleted
      c.formed = -1;
      c.zeta = 0.0;
      continue;
    }
    const double dist = std::sqrt(r2), inv = 1.0 / dist;
    const double nx = dx * inv, nz = dz * inv;  // n from i to j; s = (-nz, nx)
    const double dvx = vx[j] - vx[i], dvz = vz[j] - vz[i];
    const double v_n = dvx * nx + dvz * nz;
    const double v_t = -dvx * nz + dvz * nx - (radius[i] * omega[i] + radius[j] * omega[j]);
    const double f_n = p.k_n * (rs - dist) - p.gamma_n * v_n;
    if (c.formed < 0) {
      c.formed = step;
      c.zeta = 0.0;
    }
    if (advance_springs) c.zeta += v_t * p.dt;
    const double f_t = TangentialForce(p, f_n, v_t, &c.zeta);
    const double f_x = f_n * nx - f_t * nz, f_z = f_n * nz + f_t * nx;  // on j
    fx[j] += f_x;
    fz[j] += f_z;
    fx[i] -= f_x;
    fz[i] -= f_z;
    torque[i] -= radius[i] * f_t;
    torque[j] -= radius[j] * f_t;
  }
}

void DemEngine::PairForcesBatched(bool advance_springs) {
  const int64_t step = step_;
  const double *x = x_.data(), *z = z_.data(), *vx = vx_.data(), *vz = vz_.data();
  const double *omega = omega_.data(), *radius = radius_.data();
  ContactBatch& b = batch_;
  const int32_t n_pairs = static_cast<int32_t>(pairs_.size());
  b.Reserve(n_pairs);
  // Gather, in list order: the scalar loop's first lines.
  double *bdx = b.dx.data(), *bdz = b.dz.data(), *br2 = b.r2.data(), *brs = b.rs.data();
  double *bdvx = b.dvx.data(), *bdvz = b.dvz.data(), *bspin = b.spin.data();
  double* bzeta = b.zeta.data();
  int32_t* bpair = b.pair.data();
  Pair* pairs = pairs_.data();
  int m = 0;
  for (int32_t k = 0; k < n_pairs; ++k) {
    Pair& c = pairs[k];
    const int i = c.i, j = c.j;
    const double dx = x[j] - x[i], dz = z[j] - z[i];
    const double r2 = dx * dx + dz * dz, rs = radius[i] + radius[j];
    if (r2 >= rs * rs) {  // apart: the spring, if any, is deleted
      c.formed = -1;
      c.zeta = 0.0;
      continue;
    }
    if (c.formed < 0) {
      c.formed = step;
      c.zeta = 0.0;
    }
    bpair[m] = k;
    bdx[m] = dx;
    bdz[m] = dz;
    br2[m] = r2;
    brs[m] = rs;
    bdvx[m] = vx[j] - vx[i];
    bdvz[m] = vz[j] - vz[i];
    bspin[m] = radius[i] * omega[i] + radius[j] * omega[j];
    bzeta[m] = c.zeta;
    ++m;
  }
  b.size = m;
  b.Pad();
  const ContactLaw law{params_.k_n, params_.gamma_n, params_.k_s,
                       params_.gamma_s, params_.mu, params_.dt};
  ContactForces(kernel_, law, advance_springs, b);
  // Sum, in list order: the scalar loop's last lines.
  double *fx = fx_.data(), *fz = fz_.data(), *torque = torque_.data();
  const double *bfx = b.fx.data(), *bfz = b.fz.data(), *bft = b.ft.data();
  for (int t = 0; t < m; ++t) {
    Pair& c = pairs[bpair[t]];
    const int i = c.i, j = c.j;
    c.zeta = bzeta[t];
    const double f_x = bfx[t], f_z = bfz[t], f_t = bft[t];
    fx[j] += f_x;
    fz[j] += f_z;
    fx[i] -= f_x;
    fz[i] -= f_z;
    torque[i] -= radius[i] * f_t;
    torque[j] -= radius[j] * f_t;
  }
}

// A wall is the partner "i" of infinite radius and mass and no spin, moving
// with velocity (0, container_vz); the disk is "j"; n points into the disk.
// Only candidates can touch (UpdateWallCandidates). Wall by wall, so each
// disk still adds its wall forces in the order left, right, floor.
void DemEngine::WallForces(bool advance_springs) {
  const DemParams p = params_;
  const int64_t step = step_;
  const int n = size();
  const double width = width_, floor_z = container_z_, wall_vz = container_vz_;
  const double *x = x_.data(), *z = z_.data(), *vx = vx_.data(), *vz = vz_.data();
  const double *omega = omega_.data(), *radius = radius_.data();
  double *fx = fx_.data(), *fz = fz_.data(), *torque = torque_.data();
  int64_t* formed = wall_formed_.data();
  double* zeta = wall_zeta_.data();
  static constexpr double kNx[kWalls] = {1.0, -1.0, 0.0}, kNz[kWalls] = {0.0, 0.0, 1.0};
  for (int w = 0; w < kWalls; ++w) {
    const double nx = kNx[w], nz = kNz[w];
    for (const int32_t k : wall_candidates_[w]) {
      const double r = radius[k];
      // Left wall n = (1, 0), right wall (-1, 0), floor (0, 1).
      const double overlap =
          w == 0 ? r - x[k] : (w == 1 ? r - (width - x[k]) : r - (z[k] - floor_z));
      const size_t slot = static_cast<size_t>(w) * n + k;
      if (overlap <= 0) {
        formed[slot] = -1;
        zeta[slot] = 0.0;
        continue;
      }
      const double dvx = vx[k], dvz = vz[k] - wall_vz;
      const double v_n = dvx * nx + dvz * nz;
      const double v_t = -dvx * nz + dvz * nx - r * omega[k];
      const double f_n = p.k_n * overlap - p.gamma_n * v_n;
      if (formed[slot] < 0) {
        formed[slot] = step;
        zeta[slot] = 0.0;
      }
      if (advance_springs) zeta[slot] += v_t * p.dt;
      const double f_t = TangentialForce(p, f_n, v_t, &zeta[slot]);
      fx[k] += f_n * nx - f_t * nz;
      fz[k] += f_n * nz + f_t * nx;
      torque[k] -= r * f_t;
    }
  }
}

double DemEngine::KineticEnergy() const {
  double e = 0.0;
  for (int k = 0; k < size(); ++k) {
    e += 0.5 * kMass * (vx_[k] * vx_[k] + vz_[k] * vz_[k]) +
         0.5 * omega_[k] * omega_[k] / inv_inertia_[k];
  }
  return e;
}

double DemEngine::ElasticEnergy() const {
  double e = 0.0;
  for (const DemContact& c : Contacts()) {
    e += 0.5 * params_.k_n * c.overlap * c.overlap + 0.5 * params_.k_s * c.zeta * c.zeta;
  }
  return e;
}

std::vector<DemContact> DemEngine::Contacts() const {
  std::vector<DemContact> out;
  for (const Pair& c : pairs_) {
    if (c.formed < 0) continue;
    const double dist = std::hypot(x_[c.j] - x_[c.i], z_[c.j] - z_[c.i]);
    out.push_back({c.i, c.j, c.formed, radius_[c.i] + radius_[c.j] - dist, c.zeta});
  }
  const int n = size();
  for (int k = 0; k < n; ++k) {
    const double r = radius_[k];
    const double overlap[kWalls] = {r - x_[k], r - (width_ - x_[k]), r - (z_[k] - container_z_)};
    for (int w = 0; w < kWalls; ++w) {
      const size_t slot = static_cast<size_t>(w) * n + k;
      if (wall_formed_[slot] < 0) continue;
      out.push_back({k, -1 - w, wall_formed_[slot], overlap[w], wall_zeta_[slot]});
    }
  }
  return out;
}

void DemEngine::Save(ByteWriter& w) const {
  w.Header(kDemTag, kDemVersion);
  for (double v : {params_.mu, params_.k_n, params_.gamma_n, params_.k_s, params_.gamma_s,
                   params_.dt, params_.g, params_.skin, width_, container_z_, container_vz_}) {
    w.F64(v);
  }
  w.I64(step_);
  w.I64(rebuilds_);
  for (const auto* a : {&x_, &z_, &vx_, &vz_, &angle_, &omega_, &radius_, &fx_, &fz_, &torque_,
                        &x_ref_, &z_ref_, &wall_zeta_}) {
    w.F64s(*a);
  }
  w.U64(wall_formed_.size());
  for (int64_t f : wall_formed_) w.I64(f);
  w.U64(pairs_.size());
  for (const Pair& p : pairs_) {
    w.U32(static_cast<uint32_t>(p.i));
    w.U32(static_cast<uint32_t>(p.j));
    w.I64(p.formed);
    w.F64(p.zeta);
  }
}

absl::StatusOr<DemEngine> DemEngine::Load(ByteReader& r) {
  TAPSIM_RETURN_IF_ERROR(r.Header(kDemTag, kDemVersion).status());
  DemEngine e;
  for (double* v : {&e.params_.mu, &e.params_.k_n, &e.params_.gamma_n, &e.params_.k_s,
                    &e.params_.gamma_s, &e.params_.dt, &e.params_.g, &e.params_.skin, &e.width_,
                    &e.container_z_, &e.container_vz_}) {
    TAPSIM_ASSIGN_OR_RETURN(*v, r.F64());
  }
  TAPSIM_RETURN_IF_ERROR(CheckParams(e.params_));
  TAPSIM_ASSIGN_OR_RETURN(e.step_, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(e.rebuilds_, r.I64());
  for (auto* a : {&e.x_, &e.z_, &e.vx_, &e.vz_, &e.angle_, &e.omega_, &e.radius_, &e.fx_, &e.fz_,
                  &e.torque_, &e.x_ref_, &e.z_ref_, &e.wall_zeta_}) {
    TAPSIM_ASSIGN_OR_RETURN(*a, r.F64s());
  }
  const size_t n = e.x_.size();
  if (n > kMaxDisks) return absl::DataLossError("DEM checkpoint: too many disks");
  for (const auto* a : {&e.z_, &e.vx_, &e.vz_, &e.angle_, &e.omega_, &e.radius_, &e.fx_, &e.fz_,
                        &e.torque_, &e.x_ref_, &e.z_ref_}) {
    if (a->size() != n) return absl::DataLossError("DEM checkpoint: array sizes differ");
  }
  if (e.wall_zeta_.size() != kWalls * n) return absl::DataLossError("DEM checkpoint: wall springs");
  for (double rad : e.radius_) {
    if (!(rad > 0)) return absl::DataLossError("DEM checkpoint: bad radius");
  }
  // The bytes may come from outside (a worker's checkpoint): a NaN or an
  // infinity would spread through every later step.
  for (const auto* a : {&e.x_, &e.z_, &e.vx_, &e.vz_, &e.angle_, &e.omega_, &e.radius_, &e.fx_,
                        &e.fz_, &e.torque_, &e.x_ref_, &e.z_ref_, &e.wall_zeta_}) {
    for (double v : *a) {
      if (!std::isfinite(v)) return absl::DataLossError("DEM checkpoint: a value is not finite");
    }
  }
  TAPSIM_ASSIGN_OR_RETURN(uint64_t walls, r.U64());
  if (walls != kWalls * n) return absl::DataLossError("DEM checkpoint: wall contacts");
  e.wall_formed_.resize(walls);
  for (int64_t& f : e.wall_formed_) {
    TAPSIM_ASSIGN_OR_RETURN(f, r.I64());
  }
  TAPSIM_ASSIGN_OR_RETURN(uint64_t pairs, r.U64());
  // Each pair takes 24 bytes: a count beyond what is left is malformed, and is
  // refused before anything is allocated for it.
  if (pairs > n * (n + 1) / 2 || pairs > r.remaining() / 24)
    return absl::DataLossError("DEM checkpoint: too many pairs");
  e.pairs_.resize(pairs);
  for (size_t k = 0; k < pairs; ++k) {
    Pair& p = e.pairs_[k];
    TAPSIM_ASSIGN_OR_RETURN(uint32_t i, r.U32());
    TAPSIM_ASSIGN_OR_RETURN(uint32_t j, r.U32());
    TAPSIM_ASSIGN_OR_RETURN(p.formed, r.I64());
    TAPSIM_ASSIGN_OR_RETURN(p.zeta, r.F64());
    if (i >= j || j >= n) return absl::DataLossError("DEM checkpoint: bad pair");
    p.i = static_cast<int32_t>(i);
    p.j = static_cast<int32_t>(j);
    if (k > 0 && (e.pairs_[k - 1].i > p.i || (e.pairs_[k - 1].i == p.i && e.pairs_[k - 1].j >= p.j)))
      return absl::DataLossError("DEM checkpoint: pairs out of order");
  }
  e.Init();
  e.UpdateWallCandidates();
  return e;
}

}  // namespace tapsim::sim::granular_dynamics
