// The contact law of the DEM's disk pairs (dem.h) over a batch of touching
// pairs, vectorised: AVX2 (4 pairs a step) or AVX-512F (8), chosen at run
// time from what the CPU supports, so the default build (no -march) runs on
// any x86-64 and uses the widest unit there is. DemEngine's own scalar loop
// is the fallback and the reference.
//
// Bit-identical to the scalar loop: the same operations in the same order on
// each pair (IEEE sqrt and division are correctly rounded in every width;
// the slip branch becomes selects of the same values), and this file is
// compiled with -ffp-contract=off so no path fuses a multiply and an add
// (AVX-512F implies FMA). The pairs' forces are summed onto the disks by the
// caller, in list order, as the scalar loop does.
//
//   ContactBatch& b = ...;  // n touching pairs, padded to kBatchPad
//   ContactForces(BestKernel(), law, /*advance_springs=*/true, b);
#ifndef TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_DEM_PAIR_KERNEL_H_
#define TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_DEM_PAIR_KERNEL_H_

#include <cstdint>
#include <vector>

namespace tapsim::sim::granular_dynamics {

// How DemEngine evaluates its pair contacts. kScalar is the plain loop.
enum class DemKernel : int8_t { kScalar, kAvx2, kAvx512 };

// Whether this CPU (and this build) can run `k`; kScalar always.
bool KernelSupported(DemKernel k);
// The widest supported kernel: what a new DemEngine uses.
DemKernel BestKernel();
const char* KernelName(DemKernel k);

// The coefficients of the law (DemParams' values).
struct ContactLaw {
  double k_n, gamma_n, k_s, gamma_s, mu, dt;
};

// Touching pairs as structure of arrays; size() a multiple of kBatchPad
// (the padding lanes hold harmless values and their results are unused).
// In: dx, dz = centre j minus centre i; r2 = dx^2 + dz^2 (< rs^2); rs = r_i +
// r_j; dvx, dvz = v_j - v_i; spin = r_i omega_i + r_j omega_j; zeta = the
// spring's stretch before this step. Out: fx, fz = the force on j (its
// opposite on i), ft = the tangential force (torque -r ft on each), zeta
// updated.
inline constexpr int kBatchPad = 8;
struct ContactBatch {
  std::vector<double> dx, dz, r2, rs, dvx, dvz, spin, zeta, fx, fz, ft;
  std::vector<int32_t> pair;  // the pair's index in the caller's list
  int size = 0;               // touching pairs (before padding)
  // Makes room for `capacity` pairs plus padding (the arrays only grow, so
  // the caller writes through raw pointers); size becomes 0.
  void Reserve(int capacity);
  // Pads [size, padded()) with pairs at rest at unit distance.
  void Pad();
  // size rounded up to a multiple of kBatchPad.
  int padded() const { return (size + kBatchPad - 1) / kBatchPad * kBatchPad; }
};

// Evaluates the batch with kernel `k` (REQUIRES: KernelSupported(k), k !=
// kScalar; the caller's loop is the scalar kernel).
void ContactForces(DemKernel k, const ContactLaw& law, bool advance_springs, ContactBatch& b);

}  // namespace tapsim::sim::granular_dynamics

#endif  // TAPSIM_SIM_MODELS_GRANULAR_DYNAMICS_DEM_PAIR_KERNEL_H_
