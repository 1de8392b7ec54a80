#include "sim/rng/philox.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"

namespace tapsim::sim {
namespace {

// Known-answer vectors of Philox4x32-10 from the Random123 distribution.
TEST(PhiloxTest, KnownAnswers) {
  EXPECT_EQ(Philox4x32({0, 0, 0, 0}, {0, 0}),
            (PhiloxCounter{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(Philox4x32({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff}),
            (PhiloxCounter{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(Philox4x32({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
            (PhiloxCounter{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

TEST(RandomStreamTest, SameKeySameNumbersOtherKeyOthers) {
  RandomStream a(42, StreamId::kMonteCarloDeposition, 3, 7);
  RandomStream b(42, StreamId::kMonteCarloDeposition, 3, 7);
  RandomStream c(42, StreamId::kMonteCarloDeposition, 3, 8);
  RandomStream d(42, StreamId::kInitialPlacement, 3, 7);
  int same_c = 0, same_d = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint32_t x = a.NextU32();
    EXPECT_EQ(x, b.NextU32());
    same_c += x == c.NextU32();
    same_d += x == d.NextU32();
  }
  EXPECT_LT(same_c, 3);
  EXPECT_LT(same_d, 3);
}

TEST(RandomStreamTest, StateRoundTripContinuesExactly) {
  RandomStream a(7, StreamId::kMonteCarloDeposition, 1, 2);
  for (int skip : {0, 1, 3, 4, 31, 32, 33, 100}) {
    RandomStream fresh(7, StreamId::kMonteCarloDeposition, 1, 2);
    for (int i = 0; i < skip; ++i) fresh.NextU32();
    RandomStream copy(fresh.state());
    EXPECT_EQ(copy.state(), fresh.state());
    for (int i = 0; i < 70; ++i) ASSERT_EQ(copy.NextU32(), fresh.NextU32()) << "skip " << skip;
  }
}

TEST(RandomStreamTest, UniformAndBelowLookUniform) {
  RandomStream rng(1, StreamId::kMonteCarloDeposition, 0, 0);
  constexpr int kN = 200000;
  double sum = 0, sum2 = 0;
  std::vector<int> bins(7, 0);
  for (int i = 0; i < kN; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    ++bins[rng.Below(7)];
  }
  EXPECT_NEAR(sum / kN, 0.5, 0.005);
  EXPECT_NEAR(sum2 / kN - (sum / kN) * (sum / kN), 1.0 / 12, 0.002);
  for (int b : bins) EXPECT_NEAR(b, kN / 7.0, 5 * std::sqrt(kN / 7.0));
}

}  // namespace
}  // namespace tapsim::sim
