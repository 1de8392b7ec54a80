#include "client/spec_options.h"

#include <fstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "wire/spec_convert.h"
#include "wire/json.h"
#include "sim/sweep/presets.h"

namespace tapsim::client {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(ParseListTest, ListsAndRanges) {
  EXPECT_THAT(*ParseList("0.1,0.5,2", "eps"), ElementsAre(0.1, 0.5, 2));
  auto r = ParseList("0.1:0.5:0.1", "eps");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->size(), 5u);  // the stop is included despite rounding
  EXPECT_DOUBLE_EQ(r->back(), 0.5);
  EXPECT_THAT(*ParseList("2:2:1", "eps"), ElementsAre(2));
  EXPECT_THAT(std::string(ParseList("1:2", "eps").status().message()), HasSubstr("--eps"));
  EXPECT_THAT(std::string(ParseList("1:2:0", "eps").status().message()),
              HasSubstr("STEP must be > 0"));
  EXPECT_THAT(std::string(ParseList("0.1,x", "eps").status().message()),
              HasSubstr("'x' is not a finite"));
  EXPECT_FALSE(ParseList("3:1:0.5", "eps").ok());
}

TEST(BuildSpecTest, PresetThenOverrides) {
  SpecFlags f;
  f.preset = "paper-C2";
  f.particles = "200";
  f.eps = "0.5,1";
  f.params = {"window=50"};
  auto spec = BuildSpec(f);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->particles, 200);
  EXPECT_EQ(spec->container.width, 12.39);
  EXPECT_EQ(spec->average, 900);
  EXPECT_THAT(spec->intensities, ElementsAre(0.5, 1));
  EXPECT_EQ(spec->params.at("window"), 50);
}

TEST(BuildSpecTest, ThreeDimensionsDefaultToPeriodicSquareBox) {
  SpecFlags f;
  f.dim = "3";
  f.width = "5";
  auto spec = BuildSpec(f);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->container.boundary, sim::Boundary::kPeriodic);
  EXPECT_EQ(spec->container.depth, 5);
}

TEST(BuildSpecTest, BadInputNamesTheOption) {
  struct Case {
    void (*set)(SpecFlags&);
    const char* want;
  } cases[] = {
      {[](SpecFlags& f) { f.particles = "0"; },
       "--particles: must be between 1 and 1000000, got 0"},
      {[](SpecFlags& f) { f.particles = "-3"; }, "--particles"},
      {[](SpecFlags& f) { f.particles = "ten"; },
       "--particles: 'ten' is not an integer (allowed: an integer from 1 to 1000000)"},
      {[](SpecFlags& f) { f.width = "0.3"; }, "--width: must be at least 1"},
      {[](SpecFlags& f) { f.width = "1e"; },
       "--width: '1e' is not a finite number (allowed: a number >= 1)"},
      {[](SpecFlags& f) { f.params = {"window=abc"}; },
       "--param window: 'abc' is not a finite number (allowed: 1 to"},
      {[](SpecFlags& f) { f.expansion = "1,2"; }, "--expansion: must be in (1"},
      {[](SpecFlags& f) { f.expansion = "0.5"; }, "A > 1"},
      {[](SpecFlags& f) { f.preset = "paper-Z"; }, "--preset: 'paper-Z' is not one of"},
      {[](SpecFlags& f) { f.model = "E"; }, "--model: 'E' is not one of A, B, C, D"},
      {[](SpecFlags& f) { f.boundary = "lid"; }, "--boundary"},
      {[](SpecFlags& f) { f.params = {"window"}; }, "--param: 'window' is not NAME=VALUE"},
      {[](SpecFlags& f) { f.params = {"nope=1"}; }, "--param: model C has no parameter 'nope'"},
      {[](SpecFlags& f) { f.params = {"step_z=-1"}; }, "--param step_z: must be in"},
      {[](SpecFlags& f) {
         f.eps = "0.5";
         f.expansion = "2";
       },
       "only one of"},
      {[](SpecFlags& f) { f.seed = "-1"; }, "--seed"},
      {[](SpecFlags& f) { f.every = "0"; }, "--every"},
  };
  for (const Case& c : cases) {
    SpecFlags f;
    c.set(f);
    auto spec = BuildSpec(f);
    ASSERT_FALSE(spec.ok()) << c.want;
    EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(spec.status().message()), HasSubstr(c.want));
  }
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// paper-B measures every 10th tap: --average 15 would leave one tap "+- 0".
TEST(BuildSpecTest, AverageThePresetsEveryCannotServeIsRefused) {
  for (const char* average : {"5", "15", "79"}) {
    SpecFlags f;
    f.preset = "paper-B";
    f.average = average;
    const auto spec = BuildSpec(f);
    ASSERT_FALSE(spec.ok()) << average;
    EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(spec.status().message()), HasSubstr("--average"));
    EXPECT_THAT(std::string(spec.status().message()), HasSubstr("preset paper-B"));
    EXPECT_THAT(std::string(spec.status().message()), HasSubstr("--average 80 or more"));
  }
  SpecFlags enough;
  enough.preset = "paper-B";
  enough.average = "80";
  ASSERT_TRUE(BuildSpec(enough).ok());
  EXPECT_EQ(BuildSpec(enough)->every, 10);  // kept, not changed silently
  SpecFlags explicit_every;
  explicit_every.preset = "paper-B";
  explicit_every.average = "5";
  explicit_every.every = "1";
  ASSERT_TRUE(BuildSpec(explicit_every).ok());
  EXPECT_EQ(BuildSpec(explicit_every)->every, 1);
}

TEST(BuildSpecTest, SpecFileThenOverrides) {
  sim::SweepSpec base = *sim::Preset("paper-C3");
  base.particles = 50;
  base.seed = 99;
  SpecFlags f;
  f.spec_file = WriteFile("spec.json", wire::SpecToJson(wire::ToProto(base)));
  f.average = "10";
  auto spec = BuildSpec(f);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->container.dim, 3);
  EXPECT_EQ(spec->particles, 50);
  EXPECT_EQ(spec->seed, 99u);
  EXPECT_EQ(spec->average, 10);
  EXPECT_EQ(spec->intensities, base.intensities);
}

TEST(BuildSpecTest, BadSpecFilesNameTheFileAndTheField) {
  SpecFlags missing;
  missing.spec_file = ::testing::TempDir() + "/no-such-spec.json";
  EXPECT_THAT(std::string(BuildSpec(missing).status().message()), HasSubstr("--spec: cannot read"));

  SpecFlags malformed;
  malformed.spec_file = WriteFile("bad.json", "{\"particles\": ");
  EXPECT_THAT(std::string(BuildSpec(malformed).status().message()), HasSubstr("--spec: "));
  EXPECT_THAT(std::string(BuildSpec(malformed).status().message()), HasSubstr("bad.json"));

  sim::SweepSpec zero = *sim::Preset("paper-C2");
  zero.particles = 0;
  SpecFlags invalid;
  invalid.spec_file = WriteFile("zero.json", wire::SpecToJson(wire::ToProto(zero)));
  EXPECT_THAT(std::string(BuildSpec(invalid).status().message()),
              HasSubstr("zero.json: particles: must be between 1"));

  SpecFlags both = invalid;
  both.preset = "paper-C2";
  EXPECT_THAT(std::string(BuildSpec(both).status().message()), HasSubstr("not both"));
}

TEST(BuildSpecProtoTest, CarriesLabelAndTags) {
  SpecFlags f;
  f.particles = "40";
  f.label = "C2 small";
  f.tags = {"survey", "paper"};
  auto proto = BuildSpecProto(f);
  ASSERT_TRUE(proto.ok()) << proto.status();
  EXPECT_EQ(proto->particles(), 40);
  EXPECT_EQ(proto->model(), tapsim::v1::SweepSpec::C);
  EXPECT_EQ(proto->label(), "C2 small");
  EXPECT_THAT(proto->tags(), ElementsAre("survey", "paper"));
}

TEST(BuildSpecProtoTest, SpecFileLabelAndTagsUnlessFlagsGiveThem) {
  tapsim::v1::SweepSpec file = wire::ToProto(*sim::Preset("paper-C2"));
  file.set_label("from the file");
  file.add_tags("filetag");
  SpecFlags f;
  f.spec_file = WriteFile("labelled.json", wire::SpecToJson(file));
  auto proto = BuildSpecProto(f);
  ASSERT_TRUE(proto.ok()) << proto.status();
  EXPECT_EQ(proto->label(), "from the file");
  EXPECT_THAT(proto->tags(), ElementsAre("filetag"));
  f.tags = {"mine"};
  proto = BuildSpecProto(f);
  ASSERT_TRUE(proto.ok()) << proto.status();
  EXPECT_EQ(proto->label(), "from the file");
  EXPECT_THAT(proto->tags(), ElementsAre("mine"));
}

TEST(BuildSpecProtoTest, LimitsNameTheOptions) {
  SpecFlags f;
  f.tags = {"two words"};
  EXPECT_THAT(std::string(BuildSpecProto(f).status().message()), HasSubstr("--tag: "));
  f.tags.clear();
  f.label = std::string(wire::kMaxLabelLength + 1, 'x');
  EXPECT_THAT(std::string(BuildSpecProto(f).status().message()), HasSubstr("--label: "));
  f.label.clear();
  f.particles = "0";
  EXPECT_THAT(std::string(BuildSpecProto(f).status().message()), HasSubstr("--particles"));
}

}  // namespace
}  // namespace tapsim::client
