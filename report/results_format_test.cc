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
            "1,0.5,0,1.25,,0.30000000000000004,3.3333333333333335e-05,0.8,0.001,,,,,,10,0,,");
}

// The blocking of phi's error: new columns after the contract's, in order.
TEST(ResultsFormatTest, SummaryCsvEndsWithPhiBlocksAndConvergence) {
  sim::PointSummary p = Point();
  p.phi.blocks = 16;
  p.phi.converged = false;
  const std::vector<std::string> lines = absl::StrSplit(SummaryCsv({p}), '\n');
  EXPECT_THAT(lines[0], ::testing::EndsWith(",in_arches,samples,capped_taps,phi_blocks,phi_converged"));
  EXPECT_THAT(lines[1], ::testing::EndsWith(",10,0,16,0"));
  p.phi.converged = true;
  EXPECT_THAT(SummaryCsv({p}), HasSubstr(",10,0,16,1\n"));
  EXPECT_THAT(ResultsJson(sim::SweepSpec{}, {p}, nullptr),
              HasSubstr("\"phi_blocks\":16,\"phi_converged\":1"));
}

// One measured tap: no error bar, and it says so; never "+- 0.00000".
TEST(ResultsFormatTest, TooFewTapsShowNoErrorAndWarn) {
  sim::PointSummary p = Point();
  p.phi = {0.7759, kNaN, 1, 1, false};
  p.phi_half = {0.77, kNaN, 1, 1, false};
  p.samples = 1;
  const std::string table = SummaryTable(sim::SweepSpec{}, {p});
  EXPECT_THAT(table, HasSubstr("0.77590 +- n/a"));
  EXPECT_FALSE(absl::StrContains(table, "+- 0.00000"));
  const std::vector<std::string> lines = absl::StrSplit(SummaryCsv({p}), '\n');
  EXPECT_THAT(lines[1], HasSubstr(",0.7759,,"));  // phi_err empty (NaN), not 0
  const std::vector<std::string> warnings = PrecisionWarnings({p});
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("point 1: phi rests on as few as 1 measured tap,"));
  EXPECT_THAT(warnings[0], HasSubstr("n/a"));
}

TEST(ResultsFormatTest, UnconvergedErrorIsMarkedInTheTable) {
  sim::PointSummary p = Point();
  p.phi.blocks = 8;
  p.phi.converged = false;
  const std::string table = SummaryTable(sim::SweepSpec{}, {p});
  EXPECT_THAT(table, HasSubstr("blocks"));
  EXPECT_THAT(table, HasSubstr("8?"));
  EXPECT_THAT(table, HasSubstr("not converged"));
  ASSERT_EQ(PrecisionWarnings({p}).size(), 1u);
  EXPECT_THAT(PrecisionWarnings({p})[0], HasSubstr("has not converged"));
  p.phi.converged = true;
  EXPECT_FALSE(absl::StrContains(SummaryTable(sim::SweepSpec{}, {p}), "8?"));
  EXPECT_TRUE(PrecisionWarnings({p}).empty());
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

// One title rule for `tapsim plot`, `run --plot` and REST: run, label,
// model, N, W in d, boundary; Greek symbols; the caption says what the
// error bars are.
TEST(ResultsFormatTest, FigureTitleAxesAndCaptionAreTalkReady) {
  sim::SweepSpec spec;
  spec.model = sim::ModelKind::kC;
  spec.particles = 1210;
  spec.container = sim::Container{2, 12.39, 0, sim::Boundary::kWalls};
  spec.average = 100;
  spec.every = 1;
  const Figure fig = ResultsFigure(spec, {Point()}, {"runs/4", "C2 small"});
  EXPECT_EQ(fig.title, "runs/4 \"C2 small\": model C, 1210 disks, W = 12.39 d, walls");
  EXPECT_EQ(FigureTitle(spec, {}), "model C, 1210 disks, W = 12.39 d, walls");
  EXPECT_THAT(fig.x_label, HasSubstr("\u03b5 = \u221a(A \u2212 1)"));     // epsilon = sqrt(A - 1)
  EXPECT_THAT(fig.panels[0].y_label, HasSubstr("\u03c6"));                  // phi
  EXPECT_THAT(fig.caption, HasSubstr("standard error of the mean (blocking) over 100 measured taps"));
  EXPECT_THAT(fig.caption, HasSubstr("fewer than 8"));
  spec.container = sim::Container{3, 7, 7, sim::Boundary::kPeriodic};
  EXPECT_THAT(FigureTitle(spec, {"runs/5", ""}), HasSubstr("runs/5: model C, 1210 spheres, W \u00d7 D = 7 \u00d7 7 d"));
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
