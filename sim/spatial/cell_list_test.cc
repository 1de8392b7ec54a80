#include "sim/spatial/cell_list.h"

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "sim/rng/philox.h"

namespace tapsim::sim {
namespace {

std::vector<std::pair<int, int>> BruteForce(const Container& c, const std::vector<Vec3>& pos,
                                            double range) {
  std::vector<std::pair<int, int>> pairs;
  for (size_t i = 0; i < pos.size(); ++i) {
    for (size_t j = i + 1; j < pos.size(); ++j) {
      if (c.Separation(pos[i], pos[j]).squaredNorm() < range * range) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

std::vector<Vec3> RandomPoints(const Container& c, int n, double height, uint32_t seed) {
  RandomStream rng(seed, StreamId::kInitialPlacement, 0, 0);
  std::vector<Vec3> pos(n);
  for (auto& p : pos) {
    p = Vec3(c.width * rng.Uniform(), c.dim == 3 ? c.depth * rng.Uniform() : 0.0,
             height * rng.Uniform());
  }
  return pos;
}

struct Case {
  Container container;
  int n;
  double height;
};

class CellListBruteForceTest : public ::testing::TestWithParam<Case> {};

TEST_P(CellListBruteForceTest, PairsMatchBruteForceBeforeAndAfterMoves) {
  const Case& c = GetParam();
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    std::vector<Vec3> pos = RandomPoints(c.container, c.n, c.height, seed);
    CellList cells(c.container, 1.0);
    cells.Rebuild(pos);
    EXPECT_EQ(cells.PairsWithin(1.0), BruteForce(c.container, pos, 1.0));
    // Move every particle somewhere else, through Move, and compare again.
    std::vector<Vec3> moved = RandomPoints(c.container, c.n, c.height * 0.3, seed + 100);
    for (int i = 0; i < c.n; ++i) cells.Move(i, moved[i]);
    EXPECT_EQ(cells.PairsWithin(1.0), BruteForce(c.container, moved, 1.0));
    EXPECT_EQ(cells.PairsWithin(0.6), BruteForce(c.container, moved, 0.6));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Containers, CellListBruteForceTest,
    ::testing::Values(Case{{2, 12.39, 0, Boundary::kWalls}, 400, 40},
                      Case{{2, 12.39, 0, Boundary::kPeriodic}, 400, 40},
                      Case{{2, 2.5, 0, Boundary::kPeriodic}, 60, 30},  // two columns
                      Case{{2, 1.2, 0, Boundary::kPeriodic}, 30, 30},  // one column
                      Case{{3, 7, 7, Boundary::kPeriodic}, 500, 15},
                      Case{{3, 2.2, 3.5, Boundary::kPeriodic}, 80, 10}),
    [](const ::testing::TestParamInfo<Case>& p) {
      const Container& c = p.param.container;
      return "d" + std::to_string(c.dim) + (c.periodic_x() ? "_periodic_" : "_walls_") +
             std::to_string(p.index);
    });

TEST(CellListTest, ForEachNearSeesEveryParticleWithinCellSize) {
  const Container c{3, 7, 7, Boundary::kPeriodic};
  std::vector<Vec3> pos = RandomPoints(c, 300, 10, 9);
  CellList cells(c, 1.0);
  cells.Rebuild(pos);
  std::vector<Vec3> queries = RandomPoints(c, 50, 10, 10);
  for (const Vec3& q : queries) {
    std::set<int> seen;
    cells.ForEachNear(q, [&](int j, double x, double y, double z) {
      const double d2 = (Vec3(x, y, z) - q).squaredNorm();
      if (d2 < 1.0) seen.insert(j);
      return true;
    });
    std::set<int> want;
    for (int j = 0; j < 300; ++j) {
      if (c.Separation(q, pos[j]).squaredNorm() < 1.0) want.insert(j);
    }
    EXPECT_EQ(seen, want);
  }
}

// An expanded bed (one particle far above the rest, everything spread over a
// tall column) must not cost memory in proportion to the empty height.
TEST(CellListTest, MemoryFollowsParticlesNotHeight) {
  const Container c{2, 12.39, 0, Boundary::kWalls};
  std::vector<Vec3> pos = RandomPoints(c, 1000, 100, 3);
  CellList low(c, 1.0);
  low.Rebuild(pos);
  pos[0].z() = 1e7;
  for (auto& p : pos) p.z() *= 10;
  CellList high(c, 1.0);
  high.Rebuild(pos);
  EXPECT_LE(high.occupied_cells(), 1000);
  EXPECT_LT(high.MemoryBytes(), 3 * low.MemoryBytes());
  // Particles falling a long way leave no trail of empty cells behind.
  for (int step = 0; step < 200; ++step) {
    for (int i = 0; i < 1000; ++i) {
      pos[i].z() = std::max(0.5, pos[i].z() - 4.0);
      high.Move(i, pos[i]);
    }
  }
  EXPECT_LE(high.MemoryBytes(), 4 * low.MemoryBytes());
  std::vector<std::pair<int, int>> want = BruteForce(c, pos, 1.0);
  EXPECT_EQ(high.PairsWithin(1.0), want);
}

}  // namespace
}  // namespace tapsim::sim
