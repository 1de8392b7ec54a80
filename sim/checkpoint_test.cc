#include "sim/checkpoint.h"

#include <cmath>

#include "gtest/gtest.h"

namespace tapsim::sim {
namespace {

TEST(CheckpointTest, BedRoundTripsBitExactly) {
  Bed bed;
  bed.container = Container{3, 7.0, 6.5, Boundary::kPeriodic};
  bed.pos = {Vec3(0.1, 0.2, 0.30000000000000004), Vec3(1.0 / 3.0, -0.0, 1e-300)};
  bed.radius = {0.5, 0.5};
  ByteWriter w;
  w.WriteBed(bed);
  w.F64(std::nan(""));
  w.Str("tail");
  ByteReader r(w.bytes());
  auto back = r.ReadBed();
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->container.dim, 3);
  EXPECT_EQ(back->container.depth, 6.5);
  EXPECT_EQ(back->container.boundary, Boundary::kPeriodic);
  ASSERT_EQ(back->size(), 2);
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(std::signbit(back->pos[i][k]), std::signbit(bed.pos[i][k]));
    EXPECT_EQ(back->pos[i], bed.pos[i]);
  }
  EXPECT_TRUE(std::isnan(*r.F64()));
  EXPECT_EQ(*r.Str(), "tail");
  EXPECT_TRUE(r.done());
}

TEST(CheckpointTest, TruncatedOrForeignInputIsDataLoss) {
  Bed bed;
  bed.pos = {Vec3(1, 0, 1)};
  bed.radius = {0.5};
  ByteWriter w;
  w.WriteBed(bed);
  const std::string bytes = w.bytes();
  for (size_t cut = 0; cut < bytes.size(); cut += 5) {
    ByteReader r(absl::string_view(bytes).substr(0, cut));
    EXPECT_EQ(r.ReadBed().status().code(), absl::StatusCode::kDataLoss) << cut;
  }
  ByteReader wrong("not a checkpoint at all");
  EXPECT_EQ(wrong.ReadBed().status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace tapsim::sim
