#include "sim/sweep/spec_hash.h"

#include <functional>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/sweep/presets.h"
#include "sim/testing/small_specs.h"

namespace tapsim::sim {
namespace {

using ::testing::HasSubstr;

SweepSpec Small() { return PinnedSmallSpec(); }

// Pinned: a change here changes every stored hash (see spec_hash.h).
TEST(SpecHashTest, CanonicalTextIsPinned) {
  EXPECT_EQ(CanonicalSpec(Small()),
            "tapsim-canonical-spec=1\n"
            "average=4\n"
            "boundary=walls\n"
            "depth=0\n"
            "dim=2\n"
            "equilibrate=2\n"
            "every=2\n"
            "intensities=0.1,0.5,2\n"
            "intensity_kind=epsilon\n"
            "model=C\n"
            "model_version=2\n"
            "param.column_phi=0.2\n"
            "param.max_sweeps=1e+06\n"
            "param.step_xy=0.02\n"
            "param.step_z=0.01\n"
            "param.threshold=0.003\n"
            "param.window=3000\n"
            "particles=30\n"
            "protocol=independent\n"
            "seed=42\n"
            "width=6.5\n");
}

TEST(SpecHashTest, GoldenHash) {
  EXPECT_EQ(SpecHash(Small()), "f159534b0c30be05015888663b6d4e5b4ec18c1a67d99bbf4e5f6dd73553e287");
}

TEST(SpecHashTest, IsLowercaseHexSha256) {
  const std::string h = SpecHash(Small());
  ASSERT_EQ(h.size(), 64u);
  EXPECT_EQ(h.find_first_not_of("0123456789abcdef"), std::string::npos);
}

TEST(SpecHashTest, ParamOrderDoesNotMatter) {
  SweepSpec a = Small(), b = Small();
  a.params.clear();
  a.params.emplace("window", 50);
  a.params.emplace("step_z", 0.03);
  b.params.clear();
  b.params.emplace("step_z", 0.03);
  b.params.emplace("window", 50);
  EXPECT_EQ(SpecHash(a), SpecHash(b));
}

TEST(SpecHashTest, ExplicitDefaultHashesLikeOmitted) {
  SweepSpec omitted = Small(), explicit_default = Small();
  omitted.params.clear();
  explicit_default.params = {{"window", 3000}, {"threshold", 0.003}, {"column_phi", 0.2}};
  EXPECT_EQ(SpecHash(omitted), SpecHash(explicit_default));
}

TEST(SpecHashTest, PresetNameDoesNotMatter) {
  SweepSpec a = Small(), b = Small();
  b.preset = "paper-C2";
  EXPECT_EQ(SpecHash(a), SpecHash(b));
}

TEST(SpecHashTest, DepthIsIgnoredIn2DOnly) {
  SweepSpec a = Small(), b = Small();
  b.container.depth = 7;
  EXPECT_EQ(SpecHash(a), SpecHash(b));

  auto three_d = [](double depth) {
    SweepSpec s = Small();
    s.container = Container{3, 7, depth, Boundary::kPeriodic};
    return s;
  };
  EXPECT_NE(SpecHash(three_d(7)), SpecHash(three_d(8)));
}

TEST(SpecHashTest, EverythingThatChangesResultsChangesTheHash) {
  const std::vector<std::pair<const char*, std::function<void(SweepSpec&)>>> changes = {
      {"model", [](SweepSpec& s) { s.model = ModelKind::kA; }},
      {"dim", [](SweepSpec& s) { s.container.dim = 3; }},
      {"width", [](SweepSpec& s) { s.container.width = 6.5000000000000009; }},
      {"boundary", [](SweepSpec& s) { s.container.boundary = Boundary::kPeriodic; }},
      {"particles", [](SweepSpec& s) { s.particles = 31; }},
      {"intensity kind", [](SweepSpec& s) { s.intensity_kind = IntensityKind::kExpansion; }},
      {"intensity value", [](SweepSpec& s) { s.intensities[1] = 0.50000000000000011; }},
      {"intensity order", [](SweepSpec& s) { std::swap(s.intensities[0], s.intensities[2]); }},
      {"intensity count", [](SweepSpec& s) { s.intensities.push_back(3); }},
      {"equilibrate", [](SweepSpec& s) { s.equilibrate = 3; }},
      {"average", [](SweepSpec& s) { s.average = 5; }},
      {"every", [](SweepSpec& s) { s.every = 1; }},
      {"seed", [](SweepSpec& s) { s.seed = 43; }},
      {"protocol", [](SweepSpec& s) { s.protocol = Protocol::kAnnealing; }},
      {"param value", [](SweepSpec& s) { s.params["step_xy"] = 0.03; }},
      {"param to default", [](SweepSpec& s) { s.params.erase("step_xy"); }},
      {"other param", [](SweepSpec& s) { s.params["window"] = 99; }},
  };
  const std::string base = SpecHash(Small());
  for (const auto& [what, change] : changes) {
    SweepSpec s = Small();
    change(s);
    EXPECT_NE(SpecHash(s), base) << what;
  }
}

TEST(SpecHashTest, PresetsHashDifferently) {
  std::vector<std::string> hashes;
  for (const std::string& name : PresetNames()) {
    absl::StatusOr<SweepSpec> spec = Preset(name);
    ASSERT_TRUE(spec.ok()) << spec.status();
    EXPECT_THAT(CanonicalSpec(*spec), HasSubstr("model_version="));
    const std::string h = SpecHash(*spec);
    for (const std::string& other : hashes) EXPECT_NE(h, other) << name;
    hashes.push_back(h);
  }
}

}  // namespace
}  // namespace tapsim::sim
