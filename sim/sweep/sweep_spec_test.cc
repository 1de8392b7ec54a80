#include "sim/sweep/sweep_spec.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/sweep/presets.h"
#include "sim/testing/small_specs.h"

namespace tapsim::sim {
namespace {

using ::testing::HasSubstr;

SweepSpec Small() {
  return SmallSweep(ModelKind::kC, {2, 6, 0, Boundary::kWalls}, 30, {0.5, 2},
                    {.equilibrate = 2, .average = 4, .every = 2});
}

TEST(SweepSpecTest, ValidSpecPasses) { EXPECT_TRUE(Validate(Small()).ok()); }

TEST(SweepSpecTest, ErrorsNameTheFieldAndTheRange) {
  struct Bad {
    void (*mutate)(SweepSpec&);
    const char* field;
  };
  const Bad cases[] = {
      {[](SweepSpec& s) { s.particles = 0; }, "particles: must be between 1"},
      {[](SweepSpec& s) { s.particles = -5; }, "particles"},
      {[](SweepSpec& s) { s.container.width = 0.5; }, "width: must be at least 1"},
      {[](SweepSpec& s) {
         s.intensity_kind = IntensityKind::kExpansion;
         s.intensities = {1.0};
       },
       "expansion: must be in (1"},
      {[](SweepSpec& s) { s.intensities = {-1}; }, "eps: must be in (0"},
      {[](SweepSpec& s) { s.intensities.clear(); }, "intensities"},
      {[](SweepSpec& s) { s.intensity_kind = IntensityKind::kGamma; }, "--gamma is for model D"},
      {[](SweepSpec& s) { s.average = 0; }, "average"},
      {[](SweepSpec& s) { s.every = 5; }, "every: must be between 1 and average (4)"},
      {[](SweepSpec& s) { s.equilibrate = -1; }, "equilibrate"},
      {[](SweepSpec& s) { s.params["bogus"] = 1; }, "no parameter 'bogus' (known: step_xy"},
      {[](SweepSpec& s) { s.params["window"] = 2.5; }, "param window: must be an integer"},
      {[](SweepSpec& s) { s.params["threshold"] = 0; }, "param threshold"},
      {[](SweepSpec& s) {
         s.container.dim = 3;
         s.container.depth = 0.2;
         s.container.boundary = Boundary::kPeriodic;
       },
       "depth"},
      {[](SweepSpec& s) { s.container.boundary = Boundary::kSoftWalls; },
       "soft-walls is for model D"},
  };
  for (const Bad& b : cases) {
    SweepSpec s = Small();
    b.mutate(s);
    const absl::Status st = Validate(s);
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << b.field;
    EXPECT_THAT(std::string(st.message()), HasSubstr(b.field));
  }
}

TEST(SweepSpecTest, PointsTasksAndIntensities) {
  SweepSpec s = Small();
  EXPECT_EQ(TaskCount(s), 2);
  EXPECT_EQ(PointsOfTask(s, 1), std::vector<int>{1});
  EXPECT_EQ(TapsPerTask(s, 0), 6);
  EXPECT_EQ(SamplesPerPoint(s), 2);
  EXPECT_DOUBLE_EQ(PointAt(s, 1).expansion, 5.0);
  EXPECT_TRUE(std::isnan(PointAt(s, 1).gamma));
  s.protocol = Protocol::kAnnealing;
  EXPECT_EQ(TaskCount(s), 1);
  EXPECT_EQ(TapsPerTask(s, 0), 12);
  s.intensity_kind = IntensityKind::kExpansion;
  s.intensities = {5.0};
  EXPECT_DOUBLE_EQ(PointAt(s, 0).epsilon, 2.0);
  EXPECT_EQ(Param(s, "window"), 3000);
  s.params["window"] = 50;
  EXPECT_EQ(Param(s, "window"), 50);
}

TEST(SweepSpecTest, ModelDTurnsEpsilonAndExpansionIntoGammaThroughThePapersFit) {
  SweepSpec s = *Preset("paper-D");
  const PointIntensity direct = PointAt(s, 0);
  EXPECT_DOUBLE_EQ(direct.gamma, s.intensities[0]);
  EXPECT_TRUE(std::isnan(direct.epsilon));  // measured, not set

  s.intensity_kind = IntensityKind::kEpsilon;
  s.intensities = {1.0, 2.0};
  ASSERT_TRUE(Validate(s).ok()) << Validate(s);
  // A - 1 = 0.0159 Gamma^2 = epsilon^2.
  const PointIntensity e = PointAt(s, 1);
  EXPECT_NEAR(e.gamma, 2.0 / std::sqrt(0.0159), 1e-12);
  EXPECT_NEAR(kModelDExpansionFit * e.gamma * e.gamma, 4.0, 1e-12);
  EXPECT_TRUE(std::isnan(e.epsilon));
  EXPECT_TRUE(std::isnan(e.expansion));
  EXPECT_DOUBLE_EQ(e.tap_argument(), e.gamma);

  s.intensity_kind = IntensityKind::kExpansion;
  s.intensities = {1.0159};
  EXPECT_NEAR(PointAt(s, 0).gamma, 1.0, 1e-12);
  s.intensities = {1.0};
  EXPECT_THAT(std::string(Validate(s).message()), HasSubstr("expansion: must be in (1"));
}

TEST(PresetTest, PaperTableOne) {
  auto c2 = Preset("paper-C2");
  ASSERT_TRUE(c2.ok());
  EXPECT_EQ(c2->particles, 1210);
  EXPECT_EQ(c2->container.width, 12.39);
  EXPECT_EQ(c2->equilibrate, 100);
  EXPECT_EQ(c2->average, 900);
  EXPECT_TRUE(Validate(*c2).ok());
  auto c3 = Preset("paper-C3");
  ASSERT_TRUE(c3.ok());
  EXPECT_EQ(c3->container.dim, 3);
  EXPECT_EQ(c3->particles, 864);
  EXPECT_TRUE(Validate(*c3).ok());
  auto a = Preset("paper-A");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->every, 10);
  EXPECT_THAT(std::string(Preset("paper-X").status().message()), HasSubstr("paper-C2"));
}

}  // namespace
}  // namespace tapsim::sim
