// integration.reproduce_quick: the real `tapsim reproduce --scale quick` on
// an embedded server with a temporary database and output folder, as a user
// (and CI) runs it. The report must be complete: every figure file (PNG, SVG,
// PDF by their magic bytes), every quoted number of report/paper_values.json
// in report.md and report.json, the provenance of every run. At this size it
// asserts the shapes, not the paper's values: phi(epsilon) of B, C2 and D has
// its minimum inside the range with both ends above it. A Ctrl-C in the
// first call exits 130 and the next call continues the runs; once done, the
// same command again submits nothing new and finishes in seconds.
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "tests/testing/child_process.h"
#include "tests/testing/subprocess.h"

namespace tapsim {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;
using ::testing::HasSubstr;
using testing::ProcessResult;
using testing::RunProcess;

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

Struct ParseJson(const std::string& text) {
  Struct s;
  const auto st = google::protobuf::util::JsonStringToMessage(text, &s);
  EXPECT_TRUE(st.ok()) << st.ToString();
  return s;
}

const Value& Field(const Struct& s, const std::string& name) {
  static const Value kNull;
  auto it = s.fields().find(name);
  EXPECT_NE(it, s.fields().end()) << "no field " << name;
  return it == s.fields().end() ? kNull : it->second;
}

std::vector<std::string> QuotedIds() {
  const Struct paper = ParseJson(ReadFile(TAPSIM_SOURCE_DIR "/report/paper_values.json"));
  std::vector<std::string> ids;
  for (const Value& q : Field(paper, "quoted").list_value().values()) {
    ids.push_back(Field(q.struct_value(), "id").string_value());
  }
  return ids;
}

std::vector<std::string> Reproduce(const std::string& dir) {
  return {TAPSIM_BINARY,     "reproduce", "--scale",    "quick",     "--db",
          dir + "/quick.db", "--out",     dir + "/rep", "--workers", "2"};
}

TEST(ReproduceQuickTest, WholeReportThenResumesWithNothingNew) {
  const testing::ScopedTempDir temp("reproduce_quick");
  const std::string out = temp.path() + "/rep";

  // Ctrl-C once the sweeps run: exit 130, the runs kept.
  {
    auto child = testing::ChildProcess::Start(Reproduce(temp.path()), temp.path() + "/first");
    ASSERT_NE(child, nullptr);
    for (int i = 0; i < 600 && !absl::StrContains(child->err(), "progress:"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::seconds(3));
    ASSERT_TRUE(child->Signal(SIGINT));
    EXPECT_EQ(child->Wait(120), 130) << child->err();
    EXPECT_THAT(child->err(), HasSubstr("5 new runs, 0 reused"));
    EXPECT_THAT(child->err(), HasSubstr("the same command again continues them"));
  }
  // The same command continues them to the end and writes the report.
  const ProcessResult first = RunProcess(Reproduce(temp.path()), 600);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.err, HasSubstr("0 new runs, 5 reused"));

  // Every figure, in three formats, by magic bytes.
  for (int n = 1; n <= 7; ++n) {
    const std::string base = absl::StrCat(out, "/fig", n);
    const std::string png = ReadFile(base + ".png"), svg = ReadFile(base + ".svg"),
                      pdf = ReadFile(base + ".pdf");
    EXPECT_TRUE(absl::StartsWith(png, "\x89PNG\r\n\x1a\n")) << base << ".png";
    EXPECT_THAT(svg.substr(0, 200), HasSubstr("<svg")) << base << ".svg";
    EXPECT_TRUE(absl::StartsWith(pdf, "%PDF-")) << base << ".pdf";
  }
  // One self-contained page: the figures inline, nothing fetched.
  const std::string html = ReadFile(out + "/index.html");
  size_t images = 0;
  for (size_t at = html.find("data:image/png;base64,"); at != std::string::npos;
       at = html.find("data:image/png;base64,", at + 1)) {
    ++images;
  }
  EXPECT_EQ(images, 7u);
  EXPECT_THAT(html, ::testing::Not(HasSubstr("src=\"http")));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<script")));

  // Every quoted number, in both texts; the provenance of every run.
  const std::string md = ReadFile(out + "/report.md");
  const Struct report = ParseJson(ReadFile(out + "/report.json"));
  EXPECT_EQ(Field(report, "name").string_value(), "rep");
  EXPECT_EQ(Field(report, "scale").string_value(), "quick");
  EXPECT_EQ(Field(report, "server").string_value(), "embedded");
  const std::vector<std::string> ids = QuotedIds();
  ASSERT_EQ(ids.size(), 18u);
  const auto& rows = Field(report, "rows").list_value().values();
  ASSERT_EQ(rows.size(), ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    const Struct& row = rows[i].struct_value();
    EXPECT_EQ(Field(row, "id").string_value(), ids[i]);
    const std::string verdict = Field(row, "verdict").string_value();
    EXPECT_TRUE(verdict == "agree" || verdict == "disagree") << ids[i] << ": " << verdict;
    EXPECT_FALSE(Field(row, "why").string_value().empty()) << ids[i];
    EXPECT_THAT(md, HasSubstr(absl::StrCat("| ", ids[i], " |")));
  }
  const auto& runs = Field(report, "runs").list_value().values();
  ASSERT_EQ(runs.size(), 5u);
  for (const Value& v : runs) {
    const Struct& run = v.struct_value();
    const std::string model = Field(run, "model").string_value();
    EXPECT_EQ(Field(run, "spec_hash").string_value().size(), 64u) << model;
    EXPECT_EQ(Field(run, "seed").number_value(), 2008) << model;
    EXPECT_GT(Field(run, "wall_seconds").number_value(), 0) << model;
    EXPECT_FALSE(Field(run, "code_version").string_value().empty()) << model;
    EXPECT_THAT(md, HasSubstr(Field(run, "spec_hash").string_value()));
    EXPECT_THAT(html, HasSubstr(Field(run, "spec_hash").string_value()));
    // The shape that holds at this size, for B, C2 and D: phi's minimum
    // lies inside the range, the gentlest taps stand above it by more than
    // 3 combined standard errors (reproduce/check-shape.awk's rule), and so
    // do the strongest for B and D; C2's rise at 150 disks is within its
    // noise (README, "The paper at once"), so only its minimum's place and
    // its fall are asserted.
    if (model != "B" && model != "C2" && model != "D") continue;
    std::vector<double> phi, err;
    for (const Value& p : Field(run, "points").list_value().values()) {
      phi.push_back(Field(p.struct_value(), "phi").number_value());
      err.push_back(Field(p.struct_value(), "phi_err").number_value());
    }
    ASSERT_GE(phi.size(), 4u) << model;
    size_t m = 0;
    for (size_t i = 1; i < phi.size(); ++i) {
      if (phi[i] < phi[m]) m = i;
    }
    const size_t last = phi.size() - 1;
    EXPECT_GT(m, 0u) << model << ": phi is lowest at the gentlest taps";
    EXPECT_LT(m, last) << model << ": phi is lowest at the strongest taps";
    EXPECT_GT(phi.front() - phi[m], 3 * std::hypot(err.front(), err[m])) << model << ": no fall";
    if (model != "C2") {
      EXPECT_GT(phi.back() - phi[m], 3 * std::hypot(err.back(), err[m])) << model << ": no rise";
    }
  }
  EXPECT_THAT(md, HasSubstr("## Shapes"));

  // Again: every run reused, nothing submitted, done in seconds.
  const auto start = std::chrono::steady_clock::now();
  const ProcessResult again = RunProcess(Reproduce(temp.path()), 120);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, HasSubstr("0 new runs, 5 reused"));
  EXPECT_LT(seconds, 20);
  EXPECT_EQ(ReadFile(out + "/report.md").size() > 0, true);
}

TEST(ReproduceQuickTest, BadInputSubmitsNothing) {
  const testing::ScopedTempDir temp("reproduce_bad");
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--scale", "huge"},
                                              {"--only", "fig9"},
                                              {"--name", "a b"},
                                              {"--format", "yaml"}}) {
    std::vector<std::string> args = {TAPSIM_BINARY,           "reproduce", "--db",
                                     temp.path() + "/bad.db", "--out",     temp.path() + "/rep"};
    args.insert(args.end(), bad.begin(), bad.end());
    const ProcessResult r = RunProcess(args, 60);
    EXPECT_EQ(r.exit_code, 2) << bad[0] << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(bad[0])) << r.err;
  }
  // Nothing was submitted: no database was even opened.
  EXPECT_FALSE(std::filesystem::exists(temp.path() + "/bad.db"));
}

}  // namespace
}  // namespace tapsim
