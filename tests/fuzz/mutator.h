// A small deterministic mutation fuzzer for the parsers that read bytes from
// outside (no libFuzzer in g++ 12): it starts from a corpus of valid inputs
// and feeds each target thousands of variants, each made by a few random
// edits (bit flips, boundary bytes, cut, repeated or spliced ranges, numbers
// swapped for extreme ones). Run under AddressSanitizer + UBSan in CI, any
// memory error, overflow or crash is a failure; the targets add their own
// invariants (what parses must round-trip).
//
//   Mutator m(corpus, /*seed=*/1);
//   for (int i = 0; i < budget.iterations && !budget.Expired(); ++i) Target(m.Next());
#ifndef TAPSIM_TESTS_FUZZ_MUTATOR_H_
#define TAPSIM_TESTS_FUZZ_MUTATOR_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace tapsim::fuzz {

// The inputs under `dir` (every regular file, in name order).
std::vector<std::string> ReadCorpus(const std::string& dir);

class Mutator {
 public:
  // REQUIRES: !corpus.empty().
  Mutator(std::vector<std::string> corpus, uint64_t seed);

  // A corpus entry with 1 to 4 edits; one call in 16 returns an entry as is.
  std::string Next();
  uint64_t Uniform(uint64_t n);  // in [0, n), n > 0

 private:
  void Edit(std::string& s);
  void SwapNumber(std::string& s);
  uint64_t NextWord();

  std::vector<std::string> corpus_;
  uint64_t state_;
};

// How long a target runs: at most `iterations` inputs (TAPSIM_FUZZ_ITERATIONS
// overrides) and at most `seconds` of wall time (TAPSIM_FUZZ_SECONDS), so a
// slow sanitizer build stays within the suite's time.
struct Budget {
  Budget(int default_iterations, double default_seconds);
  bool Expired() const;
  int iterations;
  std::chrono::steady_clock::time_point deadline;
};

}  // namespace tapsim::fuzz

#endif  // TAPSIM_TESTS_FUZZ_MUTATOR_H_
