// The soft-disk DEM engine of model D (MODELS.md "Model D"; paper Eqs. 1-5).
//
// N disks in the x-z plane (z up), in units of d = 1, m = 1, g = 1. Mass is 1
// for every disk and the moment of inertia that of a solid disk,
// I = m r^2 / 2 (= m d^2 / 8 for the d = 1 disk). Walls at x = 0 and x = W and
// a floor at z = z_c are disks of infinite radius (infinite mass, so a disk
// meets them with effective mass m); they all move vertically with the
// container, whose height and velocity the caller passes to Step.
//
//   DemEngine dem = *DemEngine::Create(DemParams{}, /*width=*/12.39, x, z, r);
//   for (int s = 0; s < n; ++s) dem.Step(zc(t), vc(t));
//   double ke = dem.KineticEnergy();
//
// Contact law, for a pair i < j with unit normal n from i to j and tangent
// s = n rotated +90 degrees (omega > 0 is counterclockwise with x right, z up):
//   xi  = r_i + r_j - |r_j - r_i|                       (overlap)
//   v_n = (v_j - v_i) . n          (> 0 separating; so F_n's damping opposes
//                                   both approach and separation)
//   F_n = k_n xi - gamma_n v_n     (NOT clipped at zero, as printed)
//   v_t = (v_j - v_i) . s - (r_i omega_i + r_j omega_j)
//   zeta = integral of v_t since the contact formed; F_s = -k_s zeta - gamma_s v_t
//   F_t = -min(mu |F_n|, |F_s|) sign(zeta)              (as printed)
// The force on j is F_n n + F_t s, on i its opposite; both disks feel the
// torque -r F_t. This is the paper's Eq. (5) up to an overall sign (it
// prints neither the orientation of r_ij nor that of s); the sign flips v_t,
// zeta and F_t together and changes nothing physical.
//
// Decisions where the paper is silent (see dem.cc for the reasons):
// - sign(zeta) is read literally: |F_t| = min(mu |F_n|, |F_s|), directed
//   against the spring's stretch; sign(0) = 0, so a spring of zero stretch
//   exerts no force.
// - Coulomb limit: when |F_s| > mu |F_n| the spring is shortened so that
//   k_s |zeta| = mu |F_n| (never lengthened).
// - Velocity Verlet; the damping terms use the half-step velocities.
//
// Not thread-safe; a value type (copyable) so tests can fork a run.
#ifndef TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_DEM_H_
#define TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_DEM_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/bed.h"
#include "sim/checkpoint.h"
#include "sim/models/granular_dynamics/dem_pair_kernel.h"

namespace tapsim::sim::granular_dynamics {

// The paper's parameters (Sec. II D) as defaults, in units of m, d, g.
struct DemParams {
  double mu = 0.5;
  double k_n = 1e5;
  double gamma_n = 300.0;
  double k_s = 2.0 / 7.0 * 1e5;
  double gamma_s = 200.0;
  double dt = 1e-4;
  double g = 1.0;
  // Neighbour-list skin, in d: pairs closer than r_i + r_j + skin are listed;
  // the list is rebuilt once some disk has moved more than skin / 2.
  double skin = 0.1;
};

// The container's planes, as contact partners (DemContact::j < 0).
enum DemWall : int32_t { kLeftWall = -1, kRightWall = -2, kFloor = -3 };

// A current contact. j >= 0: the disk pair i < j; j < 0: disk i and wall j.
struct DemContact {
  int32_t i, j;
  int64_t formed_step;  // the step() value at the end of the step it formed in
  double overlap;       // xi, in d
  double zeta;          // tangential spring stretch, in d
};

class DemEngine {
 public:
  // Disks at (x[k], z[k]) with radii radius[k] (empty: all 0.5), at rest,
  // in a container of width `width` whose floor is at `floor_z`.
  // InvalidArgument on bad parameters or sizes.
  static absl::StatusOr<DemEngine> Create(const DemParams& params, double width,
                                          std::vector<double> x, std::vector<double> z,
                                          std::vector<double> radius = {},
                                          double floor_z = 0.0);

  // Advances one time step dt. container_z and container_vz are the floor's
  // height and the container's vertical velocity at the END of the step.
  void Step(double container_z, double container_vz);
  // n steps with the container at rest where it is.
  void Run(int64_t n);

  // REQUIRES: 0 <= i < size(). Sets disk i's velocity and spin. The forces
  // of the next half kick stay those computed at the end of the last step.
  void SetVelocity(int i, double vx, double vz, double omega);

  int size() const { return static_cast<int>(x_.size()); }
  int64_t step() const { return step_; }
  const DemParams& params() const { return params_; }
  double width() const { return width_; }
  double container_z() const { return container_z_; }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& z() const { return z_; }
  const std::vector<double>& vx() const { return vx_; }
  const std::vector<double>& vz() const { return vz_; }
  const std::vector<double>& angle() const { return angle_; }
  const std::vector<double>& omega() const { return omega_; }
  const std::vector<double>& radius() const { return radius_; }
  // The pair loop's kernel: BestKernel() unless set. Every kernel gives the
  // same bits (dem_pair_kernel.h); not part of the state.
  DemKernel kernel() const { return kernel_; }
  // REQUIRES: KernelSupported(k).
  void set_kernel(DemKernel k) { kernel_ = k; }
  // Neighbour-list builds so far (the first one included).
  int64_t rebuilds() const { return rebuilds_; }

  // Translational plus rotational kinetic energy, in m g d.
  double KineticEnergy() const;
  // Energy stored in the normal and tangential springs of current contacts.
  double ElasticEnergy() const;
  // Current contacts: disk pairs in (i, j) order, then walls by disk.
  std::vector<DemContact> Contacts() const;

  // Full state: continuing after Load is bit-identical to not stopping.
  void Save(ByteWriter& w) const;
  static absl::StatusOr<DemEngine> Load(ByteReader& r);

 private:
  // One listed pair and its contact history (formed < 0: not in contact).
  struct Pair {
    int32_t i, j;
    int64_t formed;
    double zeta;
  };
  static constexpr int kWalls = 3;

  DemEngine() = default;
  void Init();
  void RebuildNeighbors();
  // Brings sweep_order_ and column_begin_ up to date (RebuildNeighbors).
  void SortForSweep(double reach);
  // The disks that may touch each wall before the next rebuild (or, for the
  // floor, before the container moves skin / 2 from floor_ref_); every other
  // disk's wall springs are reset, as WallForces would do for a disk apart.
  void UpdateWallCandidates();
  void UpdateFloorCandidates();
  // Forces at the current positions; advance_springs: integrate each
  // spring's zeta over the step just taken (false at creation).
  void ComputeForces(bool advance_springs);
  void PairForces(bool advance_springs);
  // PairForces through a vector kernel: touching pairs gathered in list
  // order, the law evaluated in batch, forces summed in list order.
  void PairForcesBatched(bool advance_springs);
  void WallForces(bool advance_springs);

  DemParams params_;
  double width_ = 0.0;
  double container_z_ = 0.0, container_vz_ = 0.0;
  int64_t step_ = 0;
  int64_t rebuilds_ = 0;
  double max_radius_ = 0.5;

  // Disk state (structure of arrays).
  std::vector<double> x_, z_, vx_, vz_, angle_, omega_, radius_, inv_inertia_;
  std::vector<double> fx_, fz_, torque_;  // at the current positions
  // Neighbour list, sorted by (i, j), and the positions it was built at.
  std::vector<Pair> pairs_, scratch_pairs_;
  std::vector<double> x_ref_, z_ref_;
  // Rebuild scratch (not state: a checkpoint does not store it): the disks
  // by (column, z) as of the last rebuild and their columns, where each
  // column starts in that order, the pairs found, and per disk i the start
  // of its pairs in scratch_pairs_.
  std::vector<int32_t> sweep_order_, column_, column_begin_;
  bool sweep_order_sorted_ = false;
  std::vector<std::pair<int32_t, int32_t>> found_;
  std::vector<int32_t> pair_end_;
  // Wall springs: index wall * size() + disk, wall = -1 - DemWall.
  std::vector<int64_t> wall_formed_;
  std::vector<double> wall_zeta_;
  // Wall candidates (derived from x_ref_, z_ref_ and floor_ref_, not state:
  // recomputed on Load), in increasing disk order; capacity size().
  std::vector<int32_t> wall_candidates_[kWalls];
  double floor_ref_ = 0.0;
  DemKernel kernel_ = DemKernel::kScalar;
  ContactBatch batch_;  // PairForcesBatched's scratch
};

}  // namespace tapsim::sim::granular_dynamics

#endif  // TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_DEM_H_
