// Deterministic uniform numbers for tests that build random configurations:
// a fixed-seed std::mt19937_64 with a portable mapping to [a, b) (the
// standard distributions' outputs differ between library versions).
#ifndef TAPSIM_SIM_TESTING_UNIFORM_H_
#define TAPSIM_SIM_TESTING_UNIFORM_H_

#include <cstdint>
#include <random>

namespace tapsim::testing {

class Uniform {
 public:
  explicit Uniform(uint64_t seed) : gen_(seed) {}
  double operator()(double a, double b) { return a + (b - a) * ((gen_() >> 11) * 0x1p-53); }

 private:
  std::mt19937_64 gen_;
};

}  // namespace tapsim::testing

#endif  // TAPSIM_SIM_TESTING_UNIFORM_H_
