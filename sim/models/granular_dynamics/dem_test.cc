#include "sim/models/granular_dynamics/dem.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "sim/checkpoint.h"
#include "sim/models/granular_dynamics/restitution.h"

namespace tapsim::sim::granular_dynamics {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Restitution of the unclipped damped linear spring (the contact ends when
// the overlap returns to zero, half a damped period after it began):
// e = exp(-beta pi / w), beta = gamma / (2 m_eff), w = sqrt(k / m_eff - beta^2).
double AnalyticRestitution(double k, double gamma, double m_eff) {
  const double beta = gamma / (2 * m_eff);
  return std::exp(-beta * kPi / std::sqrt(k / m_eff - beta * beta));
}

DemEngine Make(const DemParams& p, double width, std::vector<double> x, std::vector<double> z) {
  absl::StatusOr<DemEngine> e = DemEngine::Create(p, width, std::move(x), std::move(z));
  EXPECT_TRUE(e.ok()) << e.status();
  return *std::move(e);
}

struct Collision {
  double restitution;
  int contact_steps;
};

// Runs until the one contact there is has formed and ended; `normal_speed`
// gives the approach speed along the contact normal.
template <class F>
Collision Collide(DemEngine& dem, F normal_speed) {
  const double v_in = normal_speed(dem);
  int steps = 0;
  for (int s = 0; s < 100000; ++s) {
    dem.Step(dem.container_z(), 0.0);
    if (!dem.Contacts().empty()) {
      ++steps;
    } else if (steps > 0) {
      break;
    }
  }
  return {-normal_speed(dem) / v_in, steps};
}

TEST(DemTest, TwoDisksHeadOn) {
  DemParams p;
  p.g = 0;
  DemEngine dem = Make(p, 10.0, {4.495, 5.505}, {5.0, 5.0});
  dem.SetVelocity(0, 0.5, 0, 0);
  dem.SetVelocity(1, -0.5, 0, 0);
  const Collision c = Collide(dem, [](const DemEngine& d) { return d.vx()[0] - d.vx()[1]; });
  const double analytic = AnalyticRestitution(p.k_n, p.gamma_n, 0.5);
  std::printf("head-on: e = %.5f (analytic %.5f), contact %d steps\n", c.restitution, analytic,
              c.contact_steps);
  EXPECT_NEAR(analytic, 0.0583, 1e-4);
  EXPECT_NEAR(c.restitution, 0.058, 0.006);
  EXPECT_GE(c.contact_steps, 85);
  EXPECT_LE(c.contact_steps, 105);
  // Head on: no tangential motion arises.
  EXPECT_EQ(dem.omega()[0], 0.0);
  EXPECT_EQ(dem.vz()[1], 0.0);
}

// The function `tapsim reproduce` quotes e_n from runs the same collision.
TEST(DemTest, CollideHeadOnIsTheHeadOnTest) {
  DemParams p;
  p.g = 0;
  DemEngine dem = Make(p, 10.0, {4.495, 5.505}, {5.0, 5.0});
  dem.SetVelocity(0, 0.5, 0, 0);
  dem.SetVelocity(1, -0.5, 0, 0);
  const Collision by_hand = Collide(dem, [](const DemEngine& d) { return d.vx()[0] - d.vx()[1]; });
  absl::StatusOr<HeadOnCollision> c = CollideHeadOn(DemParams{});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->restitution, by_hand.restitution);
  EXPECT_EQ(c->contact_steps, by_hand.contact_steps);
  EXPECT_NEAR(c->restitution, 0.058, 0.006);
  // More damping, less rebound.
  DemParams stiff_damping;
  stiff_damping.gamma_n = 400;
  absl::StatusOr<HeadOnCollision> damped = CollideHeadOn(stiff_damping);
  ASSERT_TRUE(damped.ok()) << damped.status();
  EXPECT_LT(damped->restitution, c->restitution);
}

TEST(DemTest, DiskHitsFloor) {
  DemParams p;
  p.g = 0;
  DemEngine dem = Make(p, 10.0, {5.0}, {0.505});
  dem.SetVelocity(0, 0, -1.0, 0);
  const Collision c = Collide(dem, [](const DemEngine& d) { return -d.vz()[0]; });
  const double analytic = AnalyticRestitution(p.k_n, p.gamma_n, 1.0);
  std::printf("floor: e = %.5f (analytic %.5f), contact %d steps\n", c.restitution, analytic,
              c.contact_steps);
  EXPECT_NEAR(c.restitution, analytic, 0.006);
}

TEST(DemTest, DiskAtRestOnFloorOverlapsByWeightOverStiffness) {
  DemParams p;
  DemEngine dem = Make(p, 10.0, {5.0}, {0.5});
  dem.Run(20000);
  const std::vector<DemContact> c = dem.Contacts();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].j, kFloor);
  EXPECT_NEAR(c[0].overlap, p.g / p.k_n, 1e-3 * p.g / p.k_n);
}

TEST(DemTest, ColumnOverlapsCarryTheWeightAbove) {
  DemParams p;
  DemEngine dem = Make(p, 5.0, {2.5, 2.5, 2.5}, {0.5, 1.5, 2.5});
  dem.Run(30000);
  const std::vector<DemContact> c = dem.Contacts();
  ASSERT_EQ(c.size(), 3u);
  const double unit = p.g / p.k_n;  // one disk's weight over k_n
  // Pairs first, in (i, j) order, then the floor.
  EXPECT_EQ(c[0].i, 0);
  EXPECT_EQ(c[0].j, 1);
  EXPECT_NEAR(c[0].overlap, 2 * unit, 2e-3 * unit);
  EXPECT_EQ(c[1].i, 1);
  EXPECT_EQ(c[1].j, 2);
  EXPECT_NEAR(c[1].overlap, 1 * unit, 1e-3 * unit);
  EXPECT_EQ(c[2].j, kFloor);
  EXPECT_NEAR(c[2].overlap, 3 * unit, 3e-3 * unit);
}

TEST(DemTest, SlidingDiskEndsRollingAtTwoThirdsOfItsSpeed) {
  DemParams p;
  DemEngine dem = Make(p, 20.0, {2.0}, {0.5 - p.g / p.k_n});
  dem.Run(2000);
  const double v0 = 1.0;
  dem.SetVelocity(0, v0, dem.vz()[0], 0.0);
  dem.Run(15000);
  const double v = dem.vx()[0], roll = -dem.omega()[0] * dem.radius()[0];
  std::printf("sliding: v/v0 = %.6f, -omega r / v = %.6f\n", v / v0, roll / v);
  EXPECT_NEAR(v / v0, 2.0 / 3.0, 0.01 * 2.0 / 3.0);
  EXPECT_NEAR(roll / v, 1.0, 0.01);
}

// A spinning disk set down on the floor slides with the Coulomb force mu m g
// against its slip (acceleration mu g) until it rolls at r omega0 / 3.
TEST(DemTest, SpinningDiskStartsToMoveAsFrictionPredicts) {
  DemParams p;
  DemEngine dem = Make(p, 20.0, {10.0}, {0.5 - p.g / p.k_n});
  dem.Run(2000);
  const double omega0 = 4.0, r = dem.radius()[0];
  dem.SetVelocity(0, 0.0, dem.vz()[0], omega0);
  dem.Run(5000);  // t = 0.5: still slipping (it rolls from t = 4/3)
  const double v_half = dem.vx()[0];
  dem.Run(15000);
  const double v_end = dem.vx()[0];
  std::printf("spinning: v(0.5) = %.6f (Coulomb -%.3f), final v = %.6f (-r omega0 / 3 = %.6f)\n",
              v_half, p.mu * p.g * 0.5, v_end, -r * omega0 / 3);
  EXPECT_NEAR(v_half, -p.mu * p.g * 0.5, 0.01 * p.mu * p.g * 0.5);
  EXPECT_NEAR(v_end, -r * omega0 / 3, 0.01 * r * omega0 / 3);
}

// Disks on a jittered grid with random velocities, from a fixed seed.
DemEngine RandomBox(const DemParams& p, int columns, int rows, double width, uint32_t seed) {
  std::mt19937 gen(seed);
  auto uniform = [&gen] { return (gen() >> 8) * (1.0 / (1u << 24)); };
  std::vector<double> x, z;
  const double dx = width / columns;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      x.push_back((c + 0.5) * dx + 0.1 * (uniform() - 0.5));
      z.push_back(0.6 + 1.2 * r + 0.1 * uniform());
    }
  }
  DemEngine dem = Make(p, width, x, z);
  for (int k = 0; k < dem.size(); ++k) {
    dem.SetVelocity(k, 2 * uniform() - 1, 2 * uniform() - 1, 2 * uniform() - 1);
  }
  return dem;
}

// No lid: gravity keeps the disks colliding, so the conserved energy is
// kinetic + elastic + m g z.
double TotalEnergy(const DemEngine& dem) {
  double e = dem.KineticEnergy() + dem.ElasticEnergy();
  for (int k = 0; k < dem.size(); ++k) e += dem.params().g * dem.z()[k];
  return e;
}

TEST(DemTest, EnergyConservedWithoutDampingAndFriction) {
  DemParams p;
  p.gamma_n = p.gamma_s = p.mu = 0;
  DemEngine dem = RandomBox(p, 5, 4, 6.0, 7);
  const double e0 = TotalEnergy(dem), k0 = dem.KineticEnergy();
  int64_t contact_steps = 0;
  double worst = 0;
  for (int s = 0; s < 100000; ++s) {
    dem.Step(0.0, 0.0);
    if (s % 100 == 0) {
      contact_steps += static_cast<int64_t>(dem.Contacts().size());
      worst = std::max(worst, std::abs(TotalEnergy(dem) - e0));
    }
  }
  const double drift = std::abs(TotalEnergy(dem) - e0) / e0;
  std::printf("energy: final drift %.3g of E0 = %.4g (KE0 %.4g), worst %.3g; %lld sampled contacts\n",
              drift, e0, k0, worst / e0, static_cast<long long>(contact_steps));
  EXPECT_GT(contact_steps, 100);  // many collisions happened
  EXPECT_LT(drift, 1e-4);
  EXPECT_LT(worst / e0, 1e-3);
}

void ExpectSameState(const DemEngine& a, const DemEngine& b) {
  EXPECT_EQ(a.step(), b.step());
  EXPECT_EQ(a.x(), b.x());
  EXPECT_EQ(a.z(), b.z());
  EXPECT_EQ(a.vx(), b.vx());
  EXPECT_EQ(a.vz(), b.vz());
  EXPECT_EQ(a.angle(), b.angle());
  EXPECT_EQ(a.omega(), b.omega());
  const std::vector<DemContact> ca = a.Contacts(), cb = b.Contacts();
  ASSERT_EQ(ca.size(), cb.size());
  for (size_t k = 0; k < ca.size(); ++k) {
    EXPECT_EQ(ca[k].i, cb[k].i);
    EXPECT_EQ(ca[k].j, cb[k].j);
    EXPECT_EQ(ca[k].formed_step, cb[k].formed_step);
    EXPECT_EQ(ca[k].zeta, cb[k].zeta);
    EXPECT_EQ(ca[k].overlap, cb[k].overlap);
  }
}

// FNV-1a over the bits of a whole engine state: disks and contacts.
uint64_t Fingerprint(const DemEngine& dem) {
  uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](uint64_t v) {
    for (int b = 0; b < 8; ++b, v >>= 8) h = (h ^ (v & 0xff)) * 1099511628211ull;
  };
  const auto mix_all = [&mix](const std::vector<double>& v) {
    for (double d : v) mix(std::bit_cast<uint64_t>(d));
  };
  mix_all(dem.x());
  mix_all(dem.z());
  mix_all(dem.vx());
  mix_all(dem.vz());
  mix_all(dem.angle());
  mix_all(dem.omega());
  for (const DemContact& c : dem.Contacts()) {
    mix(static_cast<uint64_t>(static_cast<uint32_t>(c.i)) << 32 | static_cast<uint32_t>(c.j));
    mix(static_cast<uint64_t>(c.formed_step));
    mix(std::bit_cast<uint64_t>(c.zeta));
  }
  return h;
}

// 64 disks thrown into a box, settling, shaken by the floor, settling: a
// run with impacts, slip and rolling contacts.
DemEngine PinnedRun(DemKernel kernel) {
  const DemParams p;
  DemEngine dem = RandomBox(p, 8, 8, 8.5, 23);
  dem.set_kernel(kernel);
  dem.Run(4000);
  for (int s = 1; s <= 3000; ++s) {
    const double t = s * p.dt, w = 20.0;
    dem.Step(0.05 * std::sin(w * t), 0.05 * w * std::cos(w * t));
  }
  dem.Run(3000);
  return dem;
}

// Recorded from main at c8700a3, before the vectorised pair loop of issue
// 19: every kernel must give these bits.
constexpr uint64_t kPinnedFingerprint = 0x0e3278566d01ce83ull;

TEST(DemTest, RunIsPinnedBitForBitOnEveryKernel) {
  for (DemKernel k : {DemKernel::kScalar, DemKernel::kAvx2, DemKernel::kAvx512}) {
    if (!KernelSupported(k)) {
      std::printf("kernel %s: not supported by this CPU, skipped\n", KernelName(k));
      continue;
    }
    const DemEngine dem = PinnedRun(k);
    std::printf("kernel %s: fingerprint 0x%016llx\n", KernelName(k),
                static_cast<unsigned long long>(Fingerprint(dem)));
    EXPECT_EQ(Fingerprint(dem), kPinnedFingerprint) << KernelName(k);
  }
}

TEST(DemTest, RunsAreBitIdentical) {
  const DemParams p;
  DemEngine a = RandomBox(p, 6, 5, 6.5, 11), b = RandomBox(p, 6, 5, 6.5, 11);
  a.Run(5000);
  b.Run(5000);
  ExpectSameState(a, b);
}

TEST(DemTest, SaveLoadContinuesBitIdentically) {
  const DemParams p;
  DemEngine straight = RandomBox(p, 6, 5, 6.5, 13), stopped = RandomBox(p, 6, 5, 6.5, 13);
  straight.Run(6000);
  stopped.Run(3000);
  int springs = 0;
  for (const DemContact& c : stopped.Contacts()) springs += c.zeta != 0;
  EXPECT_GT(springs, 0);  // the checkpoint has springs to carry
  ByteWriter w;
  stopped.Save(w);
  ByteReader r(w.bytes());
  absl::StatusOr<DemEngine> resumed = DemEngine::Load(r);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_TRUE(r.done());
  resumed->Run(3000);
  ExpectSameState(straight, *resumed);
}

TEST(DemTest, LoadRejectsTruncatedInput) {
  DemEngine dem = RandomBox(DemParams{}, 3, 2, 4.0, 3);
  ByteWriter w;
  dem.Save(w);
  const std::string bytes = w.bytes().substr(0, w.bytes().size() - 5);
  ByteReader r(bytes);
  EXPECT_FALSE(DemEngine::Load(r).ok());
}

// A disk slides off the top of another: the skin-0.1 run rebuilds its list
// while the contact lasts and must keep the spring; a run whose skin is so
// large that it never rebuilds is the reference. Bit-identical, not just to
// rounding: contacts sit in the list in (i, j) order either way and
// non-touching entries add nothing, so every disk sums the same forces in
// the same order.
TEST(DemTest, SpringsSurviveNeighborListRebuilds) {
  DemParams small, huge;
  huge.skin = 100.0;
  // B rests on the floor, A sits on B 0.2 off centre, both pressed by about
  // their weight, so A rolls and slides off B without a bounce.
  const double zb = 0.5 - 1e-5, za = zb + std::sqrt(1.0 - 0.04) - 1e-5;
  DemEngine a = Make(small, 10.0, {5.0, 5.2}, {zb, za});
  DemEngine b = Make(huge, 10.0, {5.0, 5.2}, {zb, za});
  // Over the last stretch of contact between the two: its formation step,
  // its length, the rebuilds within it and the steps with a stretched spring.
  int64_t formed = -1, length = 0, rebuilds_in_contact = 0, stretched = 0;
  for (int s = 0; s < 30000; ++s) {
    const int64_t before = a.rebuilds();
    a.Step(0.0, 0.0);
    b.Step(0.0, 0.0);
    for (const DemContact& c : a.Contacts()) {
      if (c.i != 0 || c.j != 1) continue;
      if (c.formed_step != formed) {  // a new contact: the spring starts again
        formed = c.formed_step;
        length = rebuilds_in_contact = stretched = 0;
      }
      ++length;
      rebuilds_in_contact += a.rebuilds() - before;
      stretched += c.zeta != 0;
    }
  }
  std::printf("contact of %lld steps (formed at step %lld) across %lld rebuilds; huge skin: %lld "
              "build(s) in all\n",
              static_cast<long long>(length), static_cast<long long>(formed),
              static_cast<long long>(rebuilds_in_contact), static_cast<long long>(b.rebuilds()));
  EXPECT_GT(length, 10000);
  EXPECT_GT(rebuilds_in_contact, 2);
  EXPECT_GT(stretched, length / 2);
  EXPECT_EQ(b.rebuilds(), 1);
  ExpectSameState(a, b);
}

}  // namespace
}  // namespace tapsim::sim::granular_dynamics
