#include "server/http/report_files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::server::internal {
namespace {

using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::HasSubstr;

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// DIR/{demo,other}/ with a report each, a secret beside DIR, and a folder
// without report.json.
class ReportsDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/report_files_test.XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    top_ = tmpl;
    dir_ = top_ + "/reports";
    ASSERT_EQ(mkdir(dir_.c_str(), 0755), 0);
    for (const char* name : {"demo", "other", "no-json"}) {
      ASSERT_EQ(mkdir((dir_ + "/" + name).c_str(), 0755), 0);
    }
    Write(dir_ + "/demo/report.json",
          R"({"name":"demo","scale":"quick","created":"2026-12-20T05:00:00Z"})");
    Write(dir_ + "/demo/index.html", "<!doctype html><p>demo</p>");
    Write(dir_ + "/demo/fig2.svg", "<svg xmlns='http://www.w3.org/2000/svg'/>");
    Write(dir_ + "/other/report.json", "not json");
    Write(dir_ + "/no-json/index.html", "x");
    Write(top_ + "/secret.txt", "SECRET");
    auto reports = ReportsDir::Open(dir_);
    ASSERT_TRUE(reports.ok()) << reports.status();
    reports_ = std::make_unique<ReportsDir>(*std::move(reports));
  }
  void TearDown() override {
    const std::string cmd = "rm -rf '" + top_ + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  }

  std::string top_, dir_;
  std::unique_ptr<ReportsDir> reports_;
};

TEST_F(ReportsDirTest, ServesTheAllowedFilesWithTheirTypes) {
  auto html = reports_->Read("demo", "index.html");
  ASSERT_TRUE(html.ok()) << html.status();
  EXPECT_EQ(html->bytes, "<!doctype html><p>demo</p>");
  EXPECT_EQ(html->content_type, "text/html; charset=utf-8");
  auto svg = reports_->Read("demo", "fig2.svg");
  ASSERT_TRUE(svg.ok()) << svg.status();
  EXPECT_EQ(svg->content_type, "image/svg+xml");
  EXPECT_EQ(*ReportContentType("fig7.png"), "image/png");
  EXPECT_EQ(*ReportContentType("fig1.pdf"), "application/pdf");
  EXPECT_EQ(*ReportContentType("report.md"), "text/markdown; charset=utf-8");
  EXPECT_EQ(*ReportContentType("report.json"), "application/json; charset=utf-8");
  EXPECT_EQ(reports_->Read("demo", "fig3.png").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ReportsDirTest, RefusesNamesThatAreNotReportNames) {
  for (const char* name :
       {"..", ".", "...", "a/b", "/etc", "a b", "a\nb", "a\x01", "\xc3\xa9t\xc3\xa9", ""}) {
    const absl::Status st = reports_->Read(name, "index.html").status();
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << name;
    EXPECT_THAT(st.message(), HasSubstr("name:")) << name;
  }
  EXPECT_TRUE(CheckReportName(std::string(48, 'a')).ok());
  EXPECT_EQ(CheckReportName(std::string(49, 'a')).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(CheckReportName("paper-reduced_2.v1").ok());
}

TEST_F(ReportsDirTest, ServesNoOtherFile) {
  for (const char* file : {"../../secret.txt", "secret.txt", "fig8.png", "fig1.exe", "fig10.png",
                           "index.htm", "report.json.bak", "/etc/passwd", "..", ""}) {
    const absl::Status st = reports_->Read("demo", file).status();
    EXPECT_EQ(st.code(), absl::StatusCode::kNotFound) << file;
    EXPECT_THAT(st.message(), HasSubstr("index.html, report.md")) << file;
  }
}

TEST_F(ReportsDirTest, FollowsSymlinksOnlyWithinTheFolder) {
  ASSERT_EQ(symlink((top_ + "/secret.txt").c_str(), (dir_ + "/demo/fig1.png").c_str()), 0);
  ASSERT_EQ(symlink(top_.c_str(), (dir_ + "/escape").c_str()), 0);
  Write(top_ + "/report.json", "{}");
  ASSERT_EQ(symlink((dir_ + "/demo/fig2.svg").c_str(), (dir_ + "/demo/fig3.svg").c_str()), 0);
  auto out = reports_->Read("demo", "fig1.png");
  EXPECT_EQ(out.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(out.status().message(), HasSubstr("outside the reports folder"));
  EXPECT_EQ(reports_->Read("escape", "report.json").status().code(), absl::StatusCode::kNotFound);
  auto inside = reports_->Read("demo", "fig3.svg");
  ASSERT_TRUE(inside.ok()) << inside.status();
  EXPECT_THAT(inside->bytes, HasSubstr("<svg"));
}

TEST_F(ReportsDirTest, RegularFilesOnlyAndBoundedInSize) {
  ASSERT_EQ(mkdir((dir_ + "/demo/fig4.png").c_str(), 0755), 0);
  EXPECT_EQ(reports_->Read("demo", "fig4.png").status().code(), absl::StatusCode::kNotFound);
  ASSERT_EQ(mkfifo((dir_ + "/demo/fig5.png").c_str(), 0644), 0);
  EXPECT_EQ(reports_->Read("demo", "fig5.png").status().code(), absl::StatusCode::kNotFound);
  const std::string big = dir_ + "/demo/fig6.pdf";
  Write(big, "");
  ASSERT_EQ(truncate(big.c_str(), kMaxReportFileBytes + 1), 0);  // sparse: no disk used
  EXPECT_EQ(reports_->Read("demo", "fig6.pdf").status().code(),
            absl::StatusCode::kResourceExhausted);
  ASSERT_EQ(truncate(big.c_str(), 1000), 0);
  EXPECT_EQ(reports_->Read("demo", "fig6.pdf")->bytes.size(), 1000u);
}

TEST_F(ReportsDirTest, ListsTheFoldersWithAReportJson) {
  ASSERT_EQ(symlink(top_.c_str(), (dir_ + "/escape").c_str()), 0);
  Write(top_ + "/report.json", "{}");
  auto list = reports_->List();
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_THAT(*list,
              ElementsAre(Field(&ReportEntry::name, "demo"), Field(&ReportEntry::name, "other")));
  EXPECT_EQ((*list)[0].scale, "quick");
  EXPECT_EQ((*list)[0].created, "2026-12-20T05:00:00Z");
  EXPECT_EQ((*list)[1].scale, "");  // its report.json is no JSON: listed, no fields
}

TEST(ReportsDirOpenTest, NeedsAnExistingDirectory) {
  const absl::Status st = ReportsDir::Open("/nonexistent/reports").status();
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("--reports-dir"));
  EXPECT_EQ(ReportsDir::Open("/dev/null").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace tapsim::server::internal
