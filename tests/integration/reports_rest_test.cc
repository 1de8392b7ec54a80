// Issue 20: tapsim-server --reports-dir serves `tapsim reproduce`'s reports
// at /reports/, against a real server on 127.0.0.1 (OS-chosen ports, a
// temporary database, tokens required) with a copy of the fixture report
// tests/fixtures/reports/demo/:
//
// - the list, and each allowed file with its Content-Type; the report page
//   under a policy that renders its inline style and data: images and runs
//   no script, with nosniff;
// - nothing else: `..` (plain and %2e%2e), absolute paths, a symlink
//   leading outside the folder, a file not in the list, an over-long name,
//   control characters; nothing of the secret beside the folder in any
//   answer;
// - viewers may read, workers may not; without the flag, 404 saying how to
//   turn the routes on.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "server/auth.h"
#include "server/host/server.h"
#include "server/store/sqlite_store.h"
#include "tests/testing/subprocess.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr const char* kFixture = TAPSIM_SOURCE_DIR "/tests/fixtures/reports/demo";
constexpr const char* kSecret = "TOP-SECRET-BESIDE-THE-REPORTS";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string ErrorStatus(const std::string& body) {
  google::protobuf::Struct s;
  if (!google::protobuf::util::JsonStringToMessage(body, &s).ok()) return "";
  const auto it = s.fields().find("error");
  if (it == s.fields().end()) return "";
  const auto& f = it->second.struct_value().fields();
  const auto status = f.find("status");
  return status == f.end() ? "" : status->second.string_value();
}

class ReportsRestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("reports_rest");
    reports_ = dir_ + "/reports";
    ASSERT_EQ(mkdir(reports_.c_str(), 0755), 0);
    const std::string copy = absl::StrCat("cp -r '", kFixture, "' '", reports_, "/demo'");
    ASSERT_EQ(std::system(copy.c_str()), 0);
    std::ofstream(dir_ + "/secret.txt") << kSecret;
    std::ofstream(dir_ + "/report.json") << "{\"secret\":\"" << kSecret << "\"}";
    // A symlink out of the folder, as a figure and as a whole report.
    ASSERT_EQ(symlink((dir_ + "/secret.txt").c_str(), (reports_ + "/demo/fig1.png").c_str()), 0);
    ASSERT_EQ(symlink(dir_.c_str(), (reports_ + "/outside").c_str()), 0);
    auto store = store::SqliteStore::Open(dir_ + "/lab.db");
    ASSERT_TRUE(store.ok()) << store.status();
    viewer_ = *server::CreateToken(**store, "vera", server::Role::kViewer, absl::Now());
    worker_ = *server::CreateToken(**store, "node1", server::Role::kWorker, absl::Now());
  }
  void TearDown() override {
    if (server_) server_->Shutdown(absl::Seconds(1));
  }

  void Start(bool with_reports) {
    server::ServerOptions opt;
    opt.db_path = dir_ + "/lab.db";
    opt.listen = "127.0.0.1:0";
    opt.http_listen = "127.0.0.1:0";
    if (with_reports) opt.reports_dir = reports_;
    auto s = server::TapsimServer::Start(opt);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
    http_ = std::make_unique<httplib::Client>("127.0.0.1", server_->http_port());
    http_->set_url_encode(false);  // the path exactly as written here
  }

  httplib::Result Get(const std::string& path, const std::string& token) {
    httplib::Headers h;
    if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
    return http_->Get(path.c_str(), h);
  }
  httplib::Result Get(const std::string& path) { return Get(path, viewer_); }

  std::string dir_, reports_, viewer_, worker_;
  std::unique_ptr<server::TapsimServer> server_;
  std::unique_ptr<httplib::Client> http_;
};

TEST_F(ReportsRestTest, ServesEachFileWithItsTypeAndTheReportPolicy) {
  Start(true);
  struct Case {
    const char* file;
    const char* type;
  };
  for (const Case& c : {Case{"index.html", "text/html; charset=utf-8"},
                        Case{"report.md", "text/markdown; charset=utf-8"},
                        Case{"report.json", "application/json; charset=utf-8"},
                        Case{"fig2.png", "image/png"}, Case{"fig2.svg", "image/svg+xml"}}) {
    SCOPED_TRACE(c.file);
    auto r = Get(absl::StrCat("/reports/demo/", c.file));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), c.type);
    EXPECT_EQ(r->body, ReadFile(absl::StrCat(kFixture, "/", c.file)));
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
    // One policy, the report's: not the dashboard's beside it (two would
    // both apply, and the dashboard's forbids inline style).
    ASSERT_EQ(r->get_header_value_count("Content-Security-Policy"), 1u);
    const std::string csp = r->get_header_value("Content-Security-Policy");
    EXPECT_THAT(csp, HasSubstr("default-src 'none'"));
    EXPECT_THAT(csp, HasSubstr("img-src data: 'self'"));
    EXPECT_THAT(csp, HasSubstr("style-src 'unsafe-inline'"));
    EXPECT_THAT(csp, Not(HasSubstr("script-src")));
    EXPECT_THAT(csp, HasSubstr("frame-ancestors 'none'"));
    EXPECT_EQ(r->get_header_value("X-Frame-Options"), "DENY");
    EXPECT_EQ(r->get_header_value("Referrer-Policy"), "no-referrer");
  }
  // HEAD too, for link checkers.
  auto head = http_->Head("/reports/demo/index.html",
                          httplib::Headers{{"Authorization", "Bearer " + viewer_}});
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  // The dashboard keeps its own policy.
  auto page = Get("/");
  ASSERT_TRUE(page);
  EXPECT_THAT(page->get_header_value("Content-Security-Policy"), HasSubstr("default-src 'self'"));
}

TEST_F(ReportsRestTest, ListsTheFoldersThatHoldAReport) {
  Start(true);
  for (const char* path : {"/reports/", "/reports"}) {
    auto r = Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body;
    google::protobuf::Struct s;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(r->body, &s).ok()) << r->body;
    const auto& list = s.fields().at("reports").list_value();
    ASSERT_EQ(list.values_size(), 1) << r->body;  // not "outside": it leads out of the folder
    const auto& f = list.values(0).struct_value().fields();
    EXPECT_EQ(f.at("name").string_value(), "demo");
    EXPECT_EQ(f.at("scale").string_value(), "quick");
    EXPECT_EQ(f.at("created").string_value(), "2026-12-20T05:00:00Z");
    EXPECT_EQ(f.at("index").string_value(), "/reports/demo/index.html");
    EXPECT_THAT(r->body, Not(HasSubstr(kSecret)));
  }
}

TEST_F(ReportsRestTest, ServesNothingOutsideTheListOrTheFolder) {
  Start(true);
  struct Case {
    std::string path;
    int status;  // 0: 400 or 404, whichever the router or the check answers
  };
  const Case cases[] = {
      {"/reports/../secret.txt", 400},
      {"/reports/%2e%2e/secret.txt", 400},
      {"/reports/%2E%2E/report.json", 400},
      {"/reports/demo/../../secret.txt", 0},
      {"/reports/demo/%2e%2e%2f%2e%2e%2fsecret.txt", 0},
      {"/reports/demo/..%2f..%2fsecret.txt", 0},
      {"/reports//etc/passwd", 0},
      {"/reports/demo//etc/passwd", 0},
      {"/reports/%2fetc/passwd", 0},
      {"/reports/demo/%2fetc%2fpasswd", 404},
      {"/reports/demo/fig1.png", 404},        // a symlink to the secret
      {"/reports/outside/report.json", 404},  // a symlink to the folder above
      {"/reports/outside/secret.txt", 404},
      {"/reports/demo/secret.txt", 404},  // not a report file
      {"/reports/demo/fig8.png", 404},
      {"/reports/demo/index.html.bak", 404},
      {"/reports/demo/fig3.png", 404},  // allowed, but absent
      {absl::StrCat("/reports/", std::string(49, 'a'), "/index.html"), 400},
      {"/reports/de%01mo/index.html", 400},
      {"/reports/de%0amo/index.html", 400},
      {"/reports/de%20mo/index.html", 400},
      {"/reports/nosuch/index.html", 404},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    auto r = Get(c.path);
    ASSERT_TRUE(r);
    if (c.status == 0) {
      EXPECT_TRUE(r->status == 400 || r->status == 404) << r->status << " " << r->body;
    } else {
      EXPECT_EQ(r->status, c.status) << r->body;
    }
    EXPECT_THAT(r->get_header_value("Content-Type"), HasSubstr("application/json"));
    EXPECT_THAT(r->body, Not(HasSubstr(kSecret)));
    EXPECT_THAT(r->body, Not(HasSubstr(dir_)));  // no server path in an error
  }
  auto r = Get("/reports/demo/fig8.png");
  ASSERT_TRUE(r);
  EXPECT_EQ(ErrorStatus(r->body), "NOT_FOUND");
  EXPECT_THAT(r->body, HasSubstr("index.html, report.md, report.json"));
  auto post = http_->Post("/reports/demo/index.html",
                          httplib::Headers{{"Authorization", "Bearer " + viewer_}}, "{}",
                          "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 405);
}

TEST_F(ReportsRestTest, ViewersReadWorkersAndStrangersDoNot) {
  Start(true);
  for (const char* path : {"/reports/", "/reports/demo/index.html"}) {
    SCOPED_TRACE(path);
    EXPECT_EQ(Get(path, viewer_)->status, 200);
    EXPECT_EQ(Get(path, worker_)->status, 403);
    EXPECT_EQ(Get(path, "")->status, 401);
  }
}

TEST_F(ReportsRestTest, WithoutTheFlagTheRoutesSayHowToTurnThemOn) {
  Start(false);
  for (const char* path : {"/reports/", "/reports/demo/index.html"}) {
    SCOPED_TRACE(path);
    auto r = Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404);
    EXPECT_EQ(ErrorStatus(r->body), "NOT_FOUND");
    EXPECT_THAT(r->body, HasSubstr("--reports-dir"));
  }
}

TEST_F(ReportsRestTest, AReportsDirThatIsNoDirectoryStopsTheStart) {
  server::ServerOptions opt;
  opt.db_path = dir_ + "/lab.db";
  opt.listen = "127.0.0.1:0";
  opt.http_listen = "127.0.0.1:0";
  opt.reports_dir = dir_ + "/secret.txt";
  auto s = server::TapsimServer::Start(opt);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.status().message(), HasSubstr("--reports-dir"));
}

}  // namespace
}  // namespace tapsim
