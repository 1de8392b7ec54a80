#include "report/reproduce_report.h"

#include <cmath>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "report/paper_values.h"
#include "report/reproduce_writer.h"

namespace tapsim::report {
namespace {

using ::testing::HasSubstr;

TEST(PaperValuesTest, TheEmbeddedFileParses) {
  absl::StatusOr<PaperValues> paper = EmbeddedPaperValues();
  ASSERT_TRUE(paper.ok()) << paper.status();
  ASSERT_EQ(paper->figures.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(paper->figures[i].id, "fig" + std::to_string(i + 1));
  EXPECT_EQ(paper->figures[1].series.size(), 3u);
  EXPECT_EQ(paper->figures[1].series[0].marker, "squares");
  EXPECT_EQ(paper->quoted.size(), 18u);
  EXPECT_EQ(paper->quoted[0].id, "fit-slope");
  EXPECT_EQ(paper->quoted[0].kind, "absolute");
  EXPECT_DOUBLE_EQ(paper->quoted[0].paper, 0.0159);
  EXPECT_DOUBLE_EQ(paper->quoted[0].tolerance, 0.0016);
  const QuotedNumber* range = nullptr;
  for (const QuotedNumber& q : paper->quoted) {
    if (q.id == "arch-size-2d") range = &q;
  }
  ASSERT_NE(range, nullptr);
  EXPECT_EQ(range->kind, "range");
  EXPECT_DOUBLE_EQ(range->low, 2.0);
  EXPECT_DOUBLE_EQ(range->high, 3.0);
}

TEST(PaperValuesTest, BadEntriesAreNamed) {
  EXPECT_FALSE(ParsePaperValues("not json").ok());
  absl::StatusOr<PaperValues> p = ParsePaperValues(
      R"({"figures":[{"id":"fig1","caption":"c","x":"Gamma","y":"A",
          "series":[{"model":"D","preset":"paper-D","marker":"circles"}]}],
          "quoted":[{"id":"q","figure":"fig1","what":"w","kind":"sideways"}]})");
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("sideways"));
  p = ParsePaperValues(
      R"({"figures":[{"id":"fig1","caption":"c","x":"Gamma","y":"A",
          "series":[{"model":"D","preset":"paper-D","marker":"circles"}]}],
          "quoted":[{"id":"q","figure":"fig9","what":"w","paper":1,"tolerance":1,
                     "tolerance_kind":"absolute"}]})");
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("fig9"));
}

TEST(ReproduceMathsTest, MinimumAndMaximumSkipNaN) {
  EXPECT_EQ(MinimumIndex({0.8, 0.78, std::nan(""), 0.79}), 1);
  EXPECT_EQ(MaximumIndex({0.8, 0.78, std::nan(""), 0.81}), 3);
  EXPECT_EQ(MinimumIndex({}), -1);
  EXPECT_EQ(MinimumIndex({std::nan("")}), -1);
}

TEST(ReproduceMathsTest, SlopeThroughTheOrigin) {
  // y = 0.0159 x exactly: the slope, and no residual error.
  std::vector<double> x = {4, 16, 36, 100}, y;
  for (double v : x) y.push_back(0.0159 * v);
  SlopeFit fit = FitSlopeThroughOrigin(x, y);
  EXPECT_NEAR(fit.slope, 0.0159, 1e-12);
  EXPECT_NEAR(fit.err, 0, 1e-12);
  EXPECT_EQ(fit.points, 4);
  // Scatter: slope = sum xy / sum xx, error from the residuals.
  fit = FitSlopeThroughOrigin({1, 2}, {1, 3});
  EXPECT_DOUBLE_EQ(fit.slope, 7.0 / 5.0);
  const double r1 = 1 - 1.4, r2 = 3 - 2.8;
  EXPECT_NEAR(fit.err, std::sqrt((r1 * r1 + r2 * r2) / 1 / 5), 1e-12);
  EXPECT_TRUE(std::isnan(FitSlopeThroughOrigin({2}, {1}).err));
}

TEST(ReproduceMathsTest, AbsoluteVerdictAllowsTwoSigma) {
  EXPECT_EQ(AbsoluteVerdict(0.790, 0, 0.785, 0.01), "agree");
  EXPECT_EQ(AbsoluteVerdict(0.800, 0, 0.785, 0.01), "disagree");
  EXPECT_EQ(AbsoluteVerdict(0.800, 0.003, 0.785, 0.01), "agree");  // 0.015 <= 0.01 + 0.006
  EXPECT_EQ(AbsoluteVerdict(std::nan(""), 0, 0.785, 0.01), "n/a");
}

TEST(ReproduceMathsTest, MinimumThenRise) {
  ShapeCheck c =
      CheckMinimumThenRise({0.82, 0.80, 0.78, 0.79, 0.80}, {0.001, 0.001, 0.001, 0.001, 0.001});
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.minimum, 2);
  // A minimum at the end is no minimum-then-rise.
  EXPECT_FALSE(CheckMinimumThenRise({0.82, 0.80, 0.78}, {}).ok());
  // A rise within the noise is not a rise.
  c = CheckMinimumThenRise({0.82, 0.78, 0.781}, {0.001, 0.001, 0.001});
  EXPECT_TRUE(c.interior);
  EXPECT_TRUE(c.falls);
  EXPECT_FALSE(c.rises);
}

TEST(ReproduceMathsTest, Interpolate) {
  EXPECT_DOUBLE_EQ(Interpolate({0, 1, 2}, {0, 10, 30}, 1.5), 20);
  EXPECT_TRUE(std::isnan(Interpolate({0, 1}, {0, 1}, 2)));
}

TEST(ReproduceMathsTest, RestitutionFromTheCollision) {
  sim::SweepSpec d;
  d.model = sim::ModelKind::kD;
  absl::StatusOr<double> e = ModelDRestitution(d);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_NEAR(*e, 0.058, 0.006);
  d.params["gamma_n"] = 100;  // less damping: a livelier bounce
  absl::StatusOr<double> lively = ModelDRestitution(d);
  ASSERT_TRUE(lively.ok());
  EXPECT_GT(*lively, *e);
}

// Hand-made results: a model with points (epsilon, phi, arches, size).
ModelResult Model(const std::string& name, std::vector<double> eps, std::vector<double> phi,
                  std::vector<double> arches = {}, std::vector<double> size = {}) {
  ModelResult m;
  m.model = name;
  m.preset = "paper-" + name;
  m.spec.particles = 100;
  m.spec.container.dim = name == "A" || name == "C3" ? 3 : 2;
  m.spec.container.width = 10;
  if (name == "D") m.spec.model = sim::ModelKind::kD;
  m.run.run = "runs/1";
  for (size_t i = 0; i < eps.size(); ++i) {
    ReproducePoint p;
    p.epsilon = eps[i];
    p.phi = phi[i];
    p.phi_half = phi[i] + 0.03;
    p.phi_err = p.phi_half_err = 0.001;
    p.arches = i < arches.size() ? arches[i] : std::nan("");
    p.mean_arch_size = i < size.size() ? size[i] : std::nan("");
    p.gamma = 2.0 * (i + 1);
    p.expansion = 0.0159 * p.gamma * p.gamma + 1;
    m.points.push_back(p);
  }
  return m;
}

const QuotedRow& Row(const std::vector<QuotedRow>& rows, const std::string& id) {
  for (const QuotedRow& r : rows) {
    if (r.id == id) return r;
  }
  static const QuotedRow kNone;
  ADD_FAILURE() << "no row " << id;
  return kNone;
}

TEST(ReproduceReportTest, VerdictsOnHandMadeResults) {
  absl::StatusOr<PaperValues> paper = EmbeddedPaperValues();
  ASSERT_TRUE(paper.ok());
  ReproduceInput in;
  in.scale = "quick";
  // B: minimum at 1, plateau 0.786 (paper 0.785), most arches at 0.1 (away
  // from the minimum); D denser than B everywhere; D's most arches at its
  // minimum of phi.
  in.models.push_back(Model("B", {0.1, 0.5, 1, 2, 3}, {0.80, 0.79, 0.78, 0.783, 0.786},
                            {30, 28, 25, 24, 23}, {2.4, 2.5, 2.6, 2.5, 2.4}));
  in.models.push_back(Model("D", {0.1, 0.5, 1, 2, 3}, {0.84, 0.83, 0.82, 0.825, 0.83},
                            {20, 22, 26, 22, 18}, {2.2, 2.3, 3.5, 2.3, 2.2}));
  const std::vector<QuotedRow> rows = QuotedRows(*paper, in);
  ASSERT_EQ(rows.size(), paper->quoted.size());
  EXPECT_EQ(Row(rows, "b-plateau").verdict, "agree");
  EXPECT_EQ(Row(rows, "b-plateau").ours, "0.786");
  EXPECT_EQ(Row(rows, "b-plateau-half").verdict, "agree");  // 0.816 vs 0.815
  EXPECT_EQ(Row(rows, "densest-2d").verdict, "agree");
  EXPECT_EQ(Row(rows, "densest-2d").ours, "D");
  EXPECT_EQ(Row(rows, "d-arch-peak-at-min").verdict, "agree");
  EXPECT_EQ(Row(rows, "b-arch-peak-off-min").verdict, "agree");
  EXPECT_EQ(Row(rows, "d-arches-never-vanish").verdict, "agree");
  // D's size 3.5 at epsilon 1 is outside [2, 3].
  EXPECT_EQ(Row(rows, "arch-size-2d").verdict, "disagree");
  EXPECT_THAT(Row(rows, "arch-size-2d").why, HasSubstr("D 3.5"));
  // Minima at epsilon 1 (B, D): 0.5 + 0.3 tolerance + half step 0.25 = 1.05.
  EXPECT_EQ(Row(rows, "min-2d").verdict, "agree");
  EXPECT_THAT(Row(rows, "min-2d").why, HasSubstr("not run: C2"));
  EXPECT_EQ(Row(rows, "fit-slope").verdict, "agree");
  EXPECT_EQ(Row(rows, "restitution").verdict, "agree");
  // A and C3 were not run.
  EXPECT_EQ(Row(rows, "a-max").verdict, "n/a");
  EXPECT_EQ(Row(rows, "denser-3d").verdict, "n/a");
  EXPECT_THAT(Row(rows, "min-a-vs-c3").why, HasSubstr("not run"));
}

TEST(ReproduceReportTest, DisagreementsSayByHowMuch) {
  absl::StatusOr<PaperValues> paper = EmbeddedPaperValues();
  ASSERT_TRUE(paper.ok());
  ReproduceInput in;
  in.models.push_back(
      Model("A", {0.5, 1, 2, 3, 4}, {0.62, 0.60, 0.57, 0.575, 0.59}, {}, {5, 8, 12, 10, 8}));
  in.models.push_back(Model("C3", {0.5, 1, 2, 3, 4}, {0.63, 0.61, 0.56, 0.57, 0.58}));
  const std::vector<QuotedRow> rows = QuotedRows(*paper, in);
  // A's largest phi 0.62 vs 0.6 +- 0.015: off by 0.02.
  EXPECT_EQ(Row(rows, "a-max").verdict, "disagree");
  EXPECT_THAT(Row(rows, "a-max").why, HasSubstr("off by 0.02"));
  // C3 above A at 0.5 and 1: the ordering fails at two of five points.
  EXPECT_EQ(Row(rows, "denser-3d").verdict, "disagree");
  EXPECT_EQ(Row(rows, "denser-3d").ours, "A above at 3/5");
  EXPECT_EQ(Row(rows, "min-3d").verdict, "agree");
  EXPECT_EQ(Row(rows, "min-a-vs-c3").verdict, "agree");
  EXPECT_EQ(Row(rows, "arch-size-3d-low").verdict, "agree");
  EXPECT_EQ(Row(rows, "arch-size-3d-min").verdict, "agree");
  EXPECT_EQ(Row(rows, "sphere-sequential").verdict, "agree");  // 0.59 at epsilon 4
}

TEST(ReproduceReportTest, FiguresFollowThePaper) {
  absl::StatusOr<PaperValues> paper = EmbeddedPaperValues();
  ASSERT_TRUE(paper.ok());
  ReproduceInput in;
  in.scale = "quick";
  in.models.push_back(Model("B", {0.1, 0.5, 1}, {0.80, 0.79, 0.795}, {30, 28, 25}, {2, 2, 2}));
  in.models.push_back(Model("D", {0.1, 0.5, 1}, {0.84, 0.83, 0.835}, {20, 22, 26}, {2, 2, 2}));
  in.models.back().figures = {"fig1", "fig2", "fig4", "fig5"};
  const std::vector<ReportFigure> figs = ReportFigures(*paper, in);
  std::vector<std::string> ids;
  for (const ReportFigure& f : figs) ids.push_back(f.id);
  EXPECT_THAT(ids, ::testing::ElementsAre("fig1", "fig2", "fig4", "fig5"));
  // Fig. 1: D's points, the paper's fit (dashed) and ours.
  const PlotPanel& f1 = figs[0].figure.panels[0];
  ASSERT_EQ(f1.series.size(), 3u);
  EXPECT_TRUE(f1.series[1].dashed);
  EXPECT_THAT(f1.series[2].label, HasSubstr("0.0159"));
  // Fig. 2: B squares, D circles, in the paper's order.
  const PlotPanel& f2 = figs[1].figure.panels[0];
  ASSERT_EQ(f2.series.size(), 2u);
  EXPECT_EQ(f2.series[0].marker, Marker::kSquare);
  EXPECT_EQ(f2.series[1].marker, Marker::kCircle);
  EXPECT_THAT(figs[1].caption, HasSubstr("100 disks"));
  // The report's text carries every row and the provenance.
  const ReproduceReport report = BuildReproduceReport(*paper, in);
  const std::string md = ReportMarkdown(*paper, report);
  const std::string json = ReportJson(report);
  for (const QuotedNumber& q : paper->quoted) {
    EXPECT_THAT(md, HasSubstr("| " + q.id + " |"));
    EXPECT_THAT(json, HasSubstr("\"" + q.id + "\""));
  }
  EXPECT_THAT(json, HasSubstr("\"spec_hash\""));
  EXPECT_THAT(ReportHtml(*paper, report, {"PNG"}), HasSubstr("data:image/png;base64,"));
}

}  // namespace
}  // namespace tapsim::report
