#include "sim/models/granular_dynamics/dem_pair_kernel.h"

#include <immintrin.h>

#include <cstdint>
#include <cstring>

namespace tapsim::sim::granular_dynamics {
namespace {

using V4 = double __attribute__((vector_size(32)));
using M4 = int64_t __attribute__((vector_size(32)));
using V8 = double __attribute__((vector_size(64)));
using M8 = int64_t __attribute__((vector_size(64)));

// The law once per instruction set: dem_pair_law.inc, compiled for each
// target with its vector type V (mask type M) and its SqrtV.
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
using V = V4;
using M = M4;
inline V SqrtV(V v) { return (V)_mm256_sqrt_pd((__m256d)v); }
#include "sim/models/granular_dynamics/dem_pair_law.inc"
}  // namespace avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f")
namespace avx512 {
using V = V8;
using M = M8;
// (The masked form: the plain one reads an undefined source, which GCC 12
// warns about.)
inline V SqrtV(V v) { return (V)_mm512_mask_sqrt_pd((__m512d)v, 0xff, (__m512d)v); }
#include "sim/models/granular_dynamics/dem_pair_law.inc"
}  // namespace avx512
#pragma GCC pop_options

}  // namespace

bool KernelSupported(DemKernel k) {
  switch (k) {
    case DemKernel::kScalar:
      return true;
    case DemKernel::kAvx2:
      return __builtin_cpu_supports("avx2");
    case DemKernel::kAvx512:
      return __builtin_cpu_supports("avx512f");
  }
  return false;
}

DemKernel BestKernel() {
  static const DemKernel best = KernelSupported(DemKernel::kAvx512) ? DemKernel::kAvx512
                                : KernelSupported(DemKernel::kAvx2) ? DemKernel::kAvx2
                                                                    : DemKernel::kScalar;
  return best;
}

const char* KernelName(DemKernel k) {
  switch (k) {
    case DemKernel::kScalar:
      return "scalar";
    case DemKernel::kAvx2:
      return "avx2";
    case DemKernel::kAvx512:
      return "avx512";
  }
  return "?";
}

void ContactBatch::Reserve(int capacity) {
  const size_t n = static_cast<size_t>(capacity) + kBatchPad;
  if (dx.size() < n) {
    for (std::vector<double>* v : {&dx, &dz, &r2, &rs, &dvx, &dvz, &spin, &zeta, &fx, &fz, &ft}) {
      v->resize(n);
    }
    pair.resize(n);
  }
  size = 0;
}

void ContactBatch::Pad() {
  for (int k = size; k < padded(); ++k) {
    dx[k] = 1.0;
    dz[k] = 0.0;
    r2[k] = 1.0;
    rs[k] = 1.0;
    dvx[k] = dvz[k] = spin[k] = zeta[k] = 0.0;
  }
}

void ContactForces(DemKernel k, const ContactLaw& law, bool advance_springs, ContactBatch& b) {
  if (k == DemKernel::kAvx512) {
    avx512::Law(law, advance_springs, b);
  } else {
    avx2::Law(law, advance_springs, b);
  }
}

}  // namespace tapsim::sim::granular_dynamics
