// The byte format of each model's saved state, spelled out value by value as
// SaveState wrote it before the models listed their state once for both
// directions (sim/checkpoint_fields.h): a stored checkpoint of any model
// still restores, and saving it again gives the very same bytes.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "sim/checkpoint.h"
#include "sim/models/drop_and_roll/hybrid_model.h"
#include "sim/models/granular_dynamics/dem.h"
#include "sim/models/granular_dynamics/granular_dynamics_model.h"
#include "sim/models/monte_carlo/monte_carlo_model.h"
#include "sim/models/pseudodynamics/pseudodynamics_model.h"

namespace tapsim::sim {
namespace {

SweepSpec Spec(ModelKind model, const Container& container) {
  SweepSpec s;
  s.model = model;
  s.container = container;
  s.particles = 3;
  s.intensity_kind = model == ModelKind::kD ? IntensityKind::kGamma : IntensityKind::kExpansion;
  s.intensities = {2};
  return s;
}

// Three monodisperse particles: two on the floor, one resting on both.
Bed ThreeParticles(const Container& container) {
  Bed bed;
  bed.container = container;
  const double y = container.dim == 3 ? 1.5 : 0.0;
  bed.pos = {Vec3(1.0, y, 0.5), Vec3(2.0, y, 0.5), Vec3(1.5, y, 1.3660254037844386)};
  bed.radius = {0.5, 0.5, 0.5};
  return bed;
}

// The supports of ThreeParticles: 0 and 1 on the floor, 2 on 0 and 1 (and,
// in 3D, an empty third slot: a support recorded mid-deposition).
Supports ThreeSupports(int dim) {
  Supports s = Supports::Unsupported(3, dim);
  s.SetFloor(0);
  s.SetFloor(1);
  s.of[2][0] = 0;
  s.of[2][1] = 1;
  return s;
}

TEST(SavedStateFormatTest, ModelC) {
  const Container box{2, 6, 0, Boundary::kWalls};
  const Bed bed = ThreeParticles(box);
  ByteWriter w;
  w.Header(0x434D5354, 1);  // "TSMC"
  w.WriteBed(bed);
  w.F64(1.25);  // the last expansion
  w.I64(17);    // McStats: sweeps, trials, accepted, capped, max_recent_accepted
  w.I64(1234);
  w.I64(567);
  w.U8(1);
  w.U32(9);
  const std::string old = w.Release();

  MonteCarloModel m(Spec(ModelKind::kC, box), 0);
  ASSERT_TRUE(m.RestoreState(old).ok()) << m.RestoreState(old);
  EXPECT_EQ(m.SaveState(), old);
  EXPECT_EQ(m.bed().pos, bed.pos);
  EXPECT_EQ(m.Observe().expansion, 1.25);
  EXPECT_EQ(m.last_stats().sweeps, 17);
  EXPECT_EQ(m.last_stats().trials, 1234);
  EXPECT_EQ(m.last_stats().accepted, 567);
  EXPECT_TRUE(m.last_stats().capped);
  EXPECT_EQ(m.last_stats().max_recent_accepted, 9);

  // What a refused restore says, and that it leaves the model as it was.
  EXPECT_EQ(m.RestoreState(old + "x").code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(m.RestoreState(old.substr(0, old.size() - 1)).code(), absl::StatusCode::kDataLoss);
  SweepSpec four = Spec(ModelKind::kC, box);
  four.particles = 4;
  MonteCarloModel other(four, 0);
  EXPECT_EQ(other.RestoreState(old).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(m.SaveState(), old);
}

TEST(SavedStateFormatTest, ModelB) {
  const Container box{2, 6, 0, Boundary::kWalls};
  const Bed bed = ThreeParticles(box);
  const Supports supports = ThreeSupports(2);
  ByteWriter w;
  w.Header(0x42445354, 1);  // "TSDB"
  w.WriteBed(bed);
  w.WriteSupports(supports);
  w.F64(1.5);  // the last expansion
  w.I64(42);   // the last random displacements
  w.I64(300);  // PdStats: moves, falls, rolls, zero_moves, capped
  w.I64(120);
  w.I64(170);
  w.I64(10);
  w.U8(0);
  const std::string old = w.Release();

  PseudodynamicsModel m(Spec(ModelKind::kB, box), 0);
  ASSERT_TRUE(m.RestoreState(old).ok()) << m.RestoreState(old);
  EXPECT_EQ(m.SaveState(), old);
  EXPECT_EQ(m.bed().pos, bed.pos);
  EXPECT_EQ(m.supports()->of, supports.of);
  EXPECT_EQ(m.Observe().expansion, 1.5);
  EXPECT_EQ(m.last_displacements(), 42);
  EXPECT_EQ(m.last_stats().moves, 300);
  EXPECT_EQ(m.last_stats().falls, 120);
  EXPECT_EQ(m.last_stats().rolls, 170);
  EXPECT_EQ(m.last_stats().zero_moves, 10);
  EXPECT_FALSE(m.last_stats().capped);

  EXPECT_EQ(m.RestoreState(old + "x").code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(m.SaveState(), old);
}

TEST(SavedStateFormatTest, ModelA) {
  const Container box{3, 4, 4, Boundary::kPeriodic};
  const Bed bed = ThreeParticles(box);
  const Supports supports = ThreeSupports(3);
  ByteWriter w;
  w.Header(0x41524453, 1);  // "SDRA"
  w.WriteBed(bed);
  w.WriteSupports(supports);
  w.F64(3.0);  // the last expansion
  w.I64(500);  // DrStats: moves, falls, rolls, grooves, zero_moves, capped
  w.I64(200);
  w.I64(150);
  w.I64(100);
  w.I64(50);
  w.U8(1);
  w.I64(16000);  // CompactionStats: trials, accepted
  w.I64(7000);
  const std::string old = w.Release();

  HybridModel m(Spec(ModelKind::kA, box), 0);
  ASSERT_TRUE(m.RestoreState(old).ok()) << m.RestoreState(old);
  EXPECT_EQ(m.SaveState(), old);
  EXPECT_EQ(m.bed().pos, bed.pos);
  EXPECT_EQ(m.supports()->of, supports.of);
  EXPECT_EQ(m.Observe().expansion, 3.0);
  EXPECT_EQ(m.last_stats().moves, 500);
  EXPECT_EQ(m.last_stats().falls, 200);
  EXPECT_EQ(m.last_stats().rolls, 150);
  EXPECT_EQ(m.last_stats().grooves, 100);
  EXPECT_EQ(m.last_stats().zero_moves, 50);
  EXPECT_TRUE(m.last_stats().capped);
  EXPECT_EQ(m.last_compaction().trials, 16000);
  EXPECT_EQ(m.last_compaction().accepted, 7000);

  EXPECT_EQ(m.RestoreState(old.substr(0, old.size() - 3)).code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(m.SaveState(), old);
}

TEST(SavedStateFormatTest, ModelD) {
  const Container box{2, 6, 0, Boundary::kSoftWalls};
  auto dem = granular_dynamics::DemEngine::Create(granular_dynamics::DemParams{}, box.width,
                                                  {1.0, 2.0, 1.5}, {0.5, 0.5, 1.3660254037844386},
                                                  {0.5, 0.5, 0.5});
  ASSERT_TRUE(dem.ok()) << dem.status();
  ByteWriter w;
  w.Header(0x44445354, 1);  // "TSDD"
  dem->Save(w);             // the DEM engine's own format
  w.F64(1.0125);            // the last expansion
  w.F64(0.9);               // the highest centre-of-mass height of the last tap
  w.I64(31416);             // its steps
  w.U8(0);                  // capped
  const std::string old = w.Release();

  GranularDynamicsModel m(Spec(ModelKind::kD, box), 0);
  ASSERT_TRUE(m.RestoreState(old).ok()) << m.RestoreState(old);
  EXPECT_EQ(m.SaveState(), old);
  EXPECT_EQ(m.dem().x(), dem->x());
  EXPECT_EQ(m.Observe().expansion, 1.0125);
  EXPECT_EQ(m.last_steps(), 31416);
  EXPECT_FALSE(m.Observe().capped);

  EXPECT_EQ(m.RestoreState(old + "x").code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(m.SaveState(), old);
  SweepSpec four = Spec(ModelKind::kD, box);
  four.particles = 4;
  GranularDynamicsModel other(four, 0);
  EXPECT_EQ(other.RestoreState(old).code(), absl::StatusCode::kInvalidArgument);
}

// Issue 15: a checkpoint comes from a worker, so the bed it holds is checked
// like input. Each forged bed is refused with INVALID_ARGUMENT naming what is
// wrong, and the model keeps the state it had.
std::string ModelCState(const Bed& bed) {
  ByteWriter w;
  w.Header(0x434D5354, 1);  // "TSMC"
  w.WriteBed(bed);
  w.F64(1.25);
  w.I64(17);
  w.I64(1234);
  w.I64(567);
  w.U8(1);
  w.U32(9);
  return w.Release();
}

TEST(SavedStateFormatTest, ForgedBedsAreRefused) {
  const Container box{2, 6, 0, Boundary::kWalls};
  MonteCarloModel m(Spec(ModelKind::kC, box), 0);
  const std::string good = ModelCState(ThreeParticles(box));
  ASSERT_TRUE(m.RestoreState(good).ok());
  struct Forgery {
    const char* what;
    void (*edit)(Bed&);
    const char* says;
  };
  const Forgery forgeries[] = {
      {"coincident", [](Bed& b) { b.pos[1] = b.pos[0]; }, "overlap"},
      {"overlapping by 0.01 d", [](Bed& b) { b.pos[1].x() = 1.99; }, "overlap"},
      {"below the floor", [](Bed& b) { b.pos[0].z() = 0.2; }, "below the floor"},
      {"through a wall", [](Bed& b) { b.pos[0].x() = 0.3; }, "outside the side walls"},
      {"not finite", [](Bed& b) { b.pos[2].z() = std::nan(""); }, "finite"},
      {"far away", [](Bed& b) { b.pos[2].z() = 1e300; }, "finite"},
      {"another width", [](Bed& b) { b.container.width = 7; }, "does not match"},
      {"another boundary", [](Bed& b) { b.container.boundary = Boundary::kPeriodic; },
       "does not match"},
  };
  for (const Forgery& f : forgeries) {
    Bed bed = ThreeParticles(box);
    f.edit(bed);
    absl::Status st = m.RestoreState(ModelCState(bed));
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << f.what << ": " << st;
    EXPECT_NE(st.message().find(f.says), std::string::npos) << f.what << ": " << st;
    EXPECT_EQ(m.SaveState(), good) << f.what;
  }
}

TEST(SavedStateFormatTest, ForgedDemStatesAreRefused) {
  const Container box{2, 6, 0, Boundary::kSoftWalls};
  GranularDynamicsModel m(Spec(ModelKind::kD, box), 0);
  auto state = [&](std::vector<double> x, std::vector<double> z) {
    auto dem = granular_dynamics::DemEngine::Create(granular_dynamics::DemParams{}, box.width,
                                                    std::move(x), std::move(z), {0.5, 0.5, 0.5});
    EXPECT_TRUE(dem.ok()) << dem.status();
    ByteWriter w;
    w.Header(0x44445354, 1);
    dem->Save(w);
    w.F64(1.0125);
    w.F64(0.9);
    w.I64(31416);
    w.U8(0);
    return w.Release();
  };
  ASSERT_TRUE(m.RestoreState(state({1.0, 2.0, 1.5}, {0.5, 0.5, 1.3660254037844386})).ok());
  // Soft disks may overlap a little (here 0.05 d), not be piled on each other.
  EXPECT_TRUE(m.RestoreState(state({1.0, 1.95, 1.5}, {0.5, 0.5, 1.3660254037844386})).ok());
  absl::Status st = m.RestoreState(state({1.0, 1.3, 1.5}, {0.5, 0.5, 1.3660254037844386}));
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << st;
  EXPECT_NE(st.message().find("overlap"), std::string::npos) << st;
  st = m.RestoreState(state({1.0, 2.0, 1.5}, {0.5, 0.5, 2e7}));
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << st;
}

}  // namespace
}  // namespace tapsim::sim
