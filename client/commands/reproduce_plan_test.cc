#include "client/commands/reproduce_plan.h"

#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::client {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(ReproducePlanTest, OneRunPerModelTaggedWithItsFigures) {
  auto plan = PlanReproduce("reduced", "rep-1", "", "");
  ASSERT_TRUE(plan.ok()) << plan.status();
  std::vector<std::string> models;
  for (const PlannedRun& r : *plan) models.push_back(r.model);
  EXPECT_THAT(models, ElementsAre("A", "B", "C2", "C3", "D"));
  const PlannedRun& b = (*plan)[1];
  EXPECT_EQ(b.preset, "paper-B");
  EXPECT_EQ(b.flags.preset, "paper-B");
  EXPECT_EQ(b.flags.particles, "500");  // reproduce/model-b-disks.sh
  EXPECT_EQ(b.flags.seed, "2008");
  EXPECT_THAT(b.flags.tags,
              ElementsAre("reproduce", "report:rep-1", "scale:reduced", "fig2", "fig4", "fig5"));
  EXPECT_EQ(b.flags.label, "tapsim reproduce (reduced): model B, Figs. 2, 4, 5");
  EXPECT_EQ((*plan)[2].flags.label, "tapsim reproduce (reduced): model C2, Fig. 2");
  // Model D is tapped by Gamma.
  EXPECT_FALSE((*plan)[4].flags.gamma.empty());
  EXPECT_TRUE((*plan)[4].flags.eps.empty());
}

TEST(ReproducePlanTest, PaperScaleIsThePresetsAlone) {
  auto plan = PlanReproduce("paper", "p", "7", "");
  ASSERT_TRUE(plan.ok());
  for (const PlannedRun& r : *plan) {
    EXPECT_TRUE(r.flags.particles.empty()) << r.model;
    EXPECT_TRUE(r.flags.eps.empty() && r.flags.gamma.empty()) << r.model;
    EXPECT_EQ(r.flags.seed, "7");
  }
}

TEST(ReproducePlanTest, OnlyKeepsTheRunsThoseFiguresNeed) {
  auto plan = PlanReproduce("quick", "q", "", "fig1,5");
  ASSERT_TRUE(plan.ok());
  std::vector<std::string> models;
  for (const PlannedRun& r : *plan) models.push_back(r.model);
  EXPECT_THAT(models, ElementsAre("B", "D"));
  plan = PlanReproduce("quick", "q", "", "fig3");
  ASSERT_TRUE(plan.ok());
  ASSERT_EQ(plan->size(), 2u);
  EXPECT_EQ((*plan)[0].model, "A");
  EXPECT_EQ((*plan)[1].model, "C3");
}

TEST(ReproducePlanTest, BadInputNamesTheOption) {
  auto plan = PlanReproduce("huge", "q", "", "");
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("--scale"));
  plan = PlanReproduce("quick", "q", "", "fig8");
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("--only"));
  plan = PlanReproduce("quick", "q", "-1", "");
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("--seed"));
  EXPECT_FALSE(CheckReportName("").ok());
  EXPECT_FALSE(CheckReportName("a b").ok());
  EXPECT_FALSE(CheckReportName("x/y").ok());
  EXPECT_FALSE(CheckReportName(std::string(49, 'a')).ok());
  EXPECT_TRUE(CheckReportName(std::string(48, 'a')).ok());
  EXPECT_TRUE(CheckReportName("reproduce-quick_2.1").ok());
}

TEST(ReproducePlanTest, NameFromOut) {
  EXPECT_EQ(ReportNameFromOut("out/rep-1/"), "rep-1");
  EXPECT_EQ(ReportNameFromOut("reproduce-quick"), "reproduce-quick");
  EXPECT_EQ(ReportNameFromOut("/tmp/a.b"), "a.b");
}

}  // namespace
}  // namespace tapsim::client
