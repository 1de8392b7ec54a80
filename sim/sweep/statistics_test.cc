#include "sim/sweep/statistics.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "sim/rng/philox.h"

namespace tapsim::sim {
namespace {

std::vector<double> Ar1(double rho, int n, uint32_t seed) {
  RandomStream rng(seed, StreamId::kInitialPlacement, 0, 0);
  std::vector<double> x(n);
  double v = 0;
  for (int i = 0; i < n; ++i) {
    // Sum of uniforms: close enough to Gaussian noise for this purpose.
    double g = -6;
    for (int k = 0; k < 12; ++k) g += rng.Uniform();
    v = rho * v + std::sqrt(1 - rho * rho) * g;
    x[i] = v;
  }
  return x;
}

TEST(BlockAverageTest, ConstantAndShortSeries) {
  const Estimate e = BlockAverage({2, 2, 2, 2, 2, 2, 2, 2});
  EXPECT_EQ(e.mean, 2);
  EXPECT_EQ(e.err, 0);
  EXPECT_EQ(e.n, 8);
  EXPECT_TRUE(e.converged);  // nothing varies, nothing is correlated
  EXPECT_TRUE(std::isnan(BlockAverage({}).mean));
  EXPECT_EQ(BlockAverage({NAN, 1.0, NAN, 3.0}).n, 2);
}

// Fewer measured values than kMinSamplesForError: the mean, and an error of
// NaN, never 0 (one tap used to give "+- 0").
TEST(BlockAverageTest, TooFewValuesGiveNoErrorBar) {
  for (const std::vector<double>& x :
       {std::vector<double>{0.7759}, {1, 3}, {2, 2, 2, 2}, {1, 2, 3, 4, 5, 6, 7}}) {
    const Estimate e = BlockAverage(x);
    EXPECT_FALSE(std::isnan(e.mean));
    EXPECT_TRUE(std::isnan(e.err)) << x.size() << " values: err " << e.err;
    EXPECT_FALSE(e.converged);
    EXPECT_EQ(e.n, static_cast<int>(x.size()));
  }
  std::vector<double> eight = {1, 3, 1, 3, 1, 3, 1, 3};
  EXPECT_FALSE(std::isnan(BlockAverage(eight).err));
  EXPECT_EQ(BlockAverage(eight).blocks, 8);
  EXPECT_FALSE(BlockAverage(eight).converged);  // one level: no plateau to see
}

TEST(BlockAverageTest, UncorrelatedSeriesIsConverged) {
  const Estimate e = BlockAverage(Ar1(0.0, 4096, 3));
  EXPECT_TRUE(e.converged);
  EXPECT_GE(e.blocks, kMinBlocks);
  EXPECT_LE(e.blocks, 4096);
}

// A correlation time of ~100 taps in a series of 1024: the errors still grow
// at the last level with 8 blocks, so no plateau.
TEST(BlockAverageTest, StronglyCorrelatedShortSeriesIsFlaggedUnconverged) {
  const Estimate e = BlockAverage(Ar1(0.99, 1024, 4));
  EXPECT_FALSE(e.converged);
  EXPECT_GE(e.blocks, kMinBlocks);
  EXPECT_LE(e.blocks, 32);  // the largest error sits at the coarsest levels
}

TEST(BlockAverageTest, UncorrelatedMatchesNaiveError) {
  const std::vector<double> x = Ar1(0.0, 4096, 1);
  const Estimate e = BlockAverage(x);
  EXPECT_NEAR(e.err, 1.0 / std::sqrt(4096.0), 0.35 / std::sqrt(4096.0));
}

// AR(1) with correlation rho: the true standard error is
// sqrt((1 + rho) / (1 - rho) / n) for unit variance.
TEST(BlockAverageTest, CorrelatedSeriesGetsTheLargerTrueError) {
  const double rho = 0.8;
  const int n = 8192;
  const double truth = std::sqrt((1 + rho) / (1 - rho) / n);
  const Estimate e = BlockAverage(Ar1(rho, n, 2));
  EXPECT_GT(e.err, 0.7 * truth);
  EXPECT_LT(e.err, 1.4 * truth);
  EXPECT_GT(e.err, 2.0 / std::sqrt(n));  // well above the naive value
}

}  // namespace
}  // namespace tapsim::sim
