#include "report/results_format.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/json.h"

namespace tapsim::report {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

sim::PointSummary Point() {
  sim::PointSummary p;
  p.point = 1;
  p.epsilon = {0.5, 0, 10};
  p.expansion = 1.25;
  p.gamma = kNaN;
  p.phi = {0.1 + 0.2, 1.0 / 3e4, 10};
  p.phi_half = {0.8, 0.001, 10};
  p.arches = p.mean_arch_size = p.in_arches = {kNaN, kNaN, 0};
  p.samples = 10;
  return p;
}

TEST(ResultsFormatTest, SummaryCsvHeaderIsTheContract) {
  const std::string csv = SummaryCsv({Point()});
  EXPECT_THAT(
      csv, StartsWith("point,epsilon,epsilon_err,expansion,gamma,phi,phi_err,phi_half,phi_half_err,"
                      "arches,arches_err,mean_arch_size,mean_arch_size_err,in_arches,samples"));
  std::vector<std::string> lines = absl::StrSplit(csv, '\n');
  ASSERT_GE(lines.size(), 2u);
  // Shortest round-trip numbers; model C has empty arch fields, A-C empty gamma.
  EXPECT_EQ(lines[1],
            "1,0.5,0,1.25,,0.30000000000000004,3.3333333333333335e-05,0.8,0.001,,,,,,10,0");
}

TEST(ResultsFormatTest, SamplesCsvHeaderIsTheContract) {
  sim::Sample s;
  s.point = 0;
  s.tap = 7;
  s.epsilon = 2;
  s.expansion = 5;
  s.phi = 0.75;
  s.arches = s.mean_arch_size = s.in_arches = kNaN;
  const std::string csv = SamplesCsv({s});
  EXPECT_THAT(csv,
              StartsWith("point,tap,epsilon,expansion,phi,phi_half,bed_height,cm_height,arches,"
                         "mean_arch_size,in_arches"));
  EXPECT_THAT(csv, HasSubstr("\n0,7,2,5,0.75,0,0,0,,,,0,0\n"));
}

TEST(ResultsFormatTest, JsonHasNullsForMissingValues) {
  sim::SweepSpec spec;
  spec.intensities = {0.5};
  spec.particles = 3;
  const std::string json = ResultsJson(spec, {Point()}, nullptr);
  EXPECT_THAT(json, HasSubstr("\"gamma\":null"));
  EXPECT_THAT(json, HasSubstr("\"phi\":0.30000000000000004"));
  EXPECT_THAT(json, HasSubstr("\"model\":\"C\""));
  EXPECT_FALSE(absl::StrContains(json, "samples\":["));
}

// The spec of a results file is protobuf's JSON mapping: it reads back as a
// --spec file does.
TEST(ResultsFormatTest, JsonSpecReadsBackAsASpecFile) {
  sim::SweepSpec spec;
  spec.intensities = {0.5, 2};
  spec.particles = 40;
  spec.container.width = 5;
  spec.seed = 3;
  spec.params["window"] = 25;
  spec.preset = "paper-C2";
  const std::string json = ResultsJson(spec, {Point()}, nullptr);
  EXPECT_THAT(json, StartsWith("{\"spec\":{\"model\":\"C\",\"dim\":2,\"particles\":40,"));
  EXPECT_THAT(json, HasSubstr("\"intensityKind\":\"EPSILON\""));
  EXPECT_THAT(json, HasSubstr("\"seed\":\"3\""));
  google::protobuf::Struct root;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &root).ok());
  std::string spec_json;
  ASSERT_TRUE(
      google::protobuf::util::MessageToJsonString(root.fields().at("spec"), &spec_json).ok());
  auto proto = wire::SpecFromJson(spec_json);
  ASSERT_TRUE(proto.ok()) << proto.status();
  auto back = wire::FromProto(*proto);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->intensities, spec.intensities);
  EXPECT_EQ(back->particles, 40);
  EXPECT_EQ(back->seed, 3u);
  EXPECT_EQ(back->params.at("window"), 25);
  EXPECT_EQ(back->preset, "paper-C2");
  // One line, and the run's label and tags when the spec carries them.
  tapsim::v1::SweepSpec with_label = wire::ToProto(spec);
  with_label.set_label("C2 \"small\"");
  with_label.add_tags("survey");
  const std::string labelled = ResultsJson(with_label, {Point()}, nullptr);
  EXPECT_THAT(labelled, HasSubstr("\"label\":\"C2 \\\"small\\\"\",\"tags\":[\"survey\"]"));
  EXPECT_EQ(std::count(labelled.begin(), labelled.end(), '\n'), 1);
}

TEST(ResultsFormatTest, TableShowsPhiWithError) {
  sim::SweepSpec spec;
  const std::string table = SummaryTable(spec, {Point()});
  EXPECT_THAT(table, HasSubstr("0.30000 +- 0.00003"));
  EXPECT_THAT(table, HasSubstr("phi_half"));
  EXPECT_FALSE(absl::StrContains(table, "arches"));
}

TEST(ResultsFormatTest, FigureHasOnePanelWithoutArches) {
  sim::SweepSpec spec;
  const Figure fig = ResultsFigure(spec, {Point(), Point()});
  ASSERT_EQ(fig.panels.size(), 1u);
  ASSERT_EQ(fig.panels[0].series.size(), 2u);
  EXPECT_EQ(fig.panels[0].series[0].x.size(), 2u);
}

}  // namespace
}  // namespace tapsim::report
