// Issue 15, "Browsers" and "Error hygiene", against a real server on
// 127.0.0.1 (OS-chosen ports, a temporary database, tokens required):
//
// - a text/plain POST from a foreign Origin created a run, a form POST
//   cancelled one, a foreign Host header got 200 (DNS rebinding): now 403
//   or 415, and nothing changes;
// - every response carries the Content-Security-Policy and its companions;
// - the dashboard's sign-in: POST /v1/session trades a token for an
//   HttpOnly, SameSite=Strict cookie that names the caller from then on;
// - error replies carried SQL text and the database path: a store failure
//   (the database full) now reaches REST and gRPC clients as a message and
//   a request id, and the server's log holds the id with the original.
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "server/auth.h"
#include "server/host/server.h"
#include "server/store/sqlite_store.h"
#include "tests/testing/subprocess.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim {
namespace {

namespace pb = ::tapsim::v1;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// A model-C spec of `points` intensity points, as the body of POST /v1/runs.
std::string SubmitBody(int seed, int points = 1) {
  std::string intensities;
  for (int i = 0; i < points; ++i) {
    absl::StrAppend(&intensities, i > 0 ? "," : "", 0.5 + 0.001 * i);
  }
  return absl::StrCat(R"({"spec":{"model":"C","dim":2,"particles":20,"width":5,)",
                      R"("boundary":"WALLS","intensityKind":"EPSILON","intensities":[)",
                      intensities, R"(],"equilibrate":1,"average":2,"every":1,"seed":")", seed,
                      R"(","protocol":"INDEPENDENT"},"force":true})");
}

google::protobuf::Struct ParseJson(const std::string& text) {
  google::protobuf::Struct s;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text, &s).ok()) << text;
  return s;
}

std::string ErrorField(const std::string& body, const std::string& name) {
  const google::protobuf::Struct s = ParseJson(body);
  const auto it = s.fields().find("error");
  if (it == s.fields().end()) return "";
  const auto& f = it->second.struct_value().fields();
  const auto field = f.find(name);
  return field == f.end() ? "" : field->second.string_value();
}

class HttpHardeningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("http_hardening");
    db_ = dir_ + "/lab.db";
    auto store = store::SqliteStore::Open(db_);
    ASSERT_TRUE(store.ok()) << store.status();
    auto make = [&](const char* user, server::Role role) {
      auto t = server::CreateToken(**store, user, role, absl::Now());
      EXPECT_TRUE(t.ok()) << t.status();
      return t.ok() ? *t : "";
    };
    admin_ = make("ada", server::Role::kAdmin);
    sam_ = make("sam", server::Role::kSubmitter);
  }
  void TearDown() override {
    if (server_) server_->Shutdown(absl::Seconds(1));
  }

  void Start(server::ServerOptions opt = {}) {
    opt.db_path = db_;
    opt.listen = "127.0.0.1:0";
    opt.http_listen = "127.0.0.1:0";
    opt.web_files = {{"/", "text/html; charset=utf-8", "<!doctype html>"},
                     {"/static/app.js", "text/javascript; charset=utf-8", "'use strict';"}};
    opt.log = [this](absl::string_view line) {
      absl::MutexLock lock(&log_mu_);
      absl::StrAppend(&log_, line, "\n");
    };
    auto s = server::TapsimServer::Start(opt);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
    http_ = std::make_unique<httplib::Client>("127.0.0.1", server_->http_port());
    http_->set_read_timeout(30, 0);
  }
  std::string Log() {
    absl::MutexLock lock(&log_mu_);
    return log_;
  }
  std::string Origin() const { return absl::StrCat("http://127.0.0.1:", server_->http_port()); }
  httplib::Headers As(const std::string& token, httplib::Headers more = {}) {
    more.emplace("Authorization", "Bearer " + token);
    return more;
  }
  int RunCount() {
    auto r = http_->Get("/v1/runs", As(admin_));
    EXPECT_TRUE(r && r->status == 200);
    if (!r) return -1;
    const google::protobuf::Struct s = ParseJson(r->body);
    const auto it = s.fields().find("runs");
    return it == s.fields().end() ? 0 : it->second.list_value().values_size();
  }
  // A fresh run of sam's, by REST; its id.
  std::string SamsRun(int seed) {
    auto r = http_->Post("/v1/runs", As(sam_), SubmitBody(seed), "application/json");
    EXPECT_TRUE(r && r->status == 200) << (r ? r->body : "no reply");
    if (!r) return "";
    const google::protobuf::Struct reply = ParseJson(r->body);
    const auto it = reply.fields().find("run");
    if (it == reply.fields().end()) return "";
    return it->second.struct_value().fields().at("name").string_value().substr(5);
  }
  std::string RunState(const std::string& id) {
    auto r = http_->Get("/v1/runs/" + id, As(admin_));
    if (!r || r->status != 200) return "?";
    const google::protobuf::Struct run = ParseJson(r->body);
    const auto it = run.fields().find("state");
    return it == run.fields().end() ? "" : it->second.string_value();
  }

  std::string dir_, db_, admin_, sam_;
  std::unique_ptr<server::TapsimServer> server_;
  std::unique_ptr<httplib::Client> http_;
  absl::Mutex log_mu_;
  std::string log_ ABSL_GUARDED_BY(log_mu_);
};

TEST_F(HttpHardeningTest, PostsFromOtherSitesChangeNothing) {
  Start();
  const std::string id = SamsRun(1);
  ASSERT_EQ(RunCount(), 1);

  // The finding: a text/plain POST from a foreign Origin created a run (a
  // page of another site can send one without a CORS preflight).
  auto r = http_->Post("/v1/runs", As(sam_, {{"Origin", "http://evil.example"}}), SubmitBody(2),
                       "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403) << r->body;
  EXPECT_EQ(ErrorField(r->body, "status"), "PERMISSION_DENIED");
  EXPECT_THAT(ErrorField(r->body, "message"), HasSubstr("Origin"));
  // The same, JSON-typed but foreign; and text/plain from no origin at all.
  r = http_->Post("/v1/runs", As(sam_, {{"Origin", "http://evil.example"}}), SubmitBody(3),
                  "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = http_->Post("/v1/runs", As(sam_), SubmitBody(4), "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415) << r->body;
  EXPECT_THAT(ErrorField(r->body, "message"), HasSubstr("application/json"));
  r = http_->Post("/v1/runs", As(sam_, {{"Origin", "null"}}), SubmitBody(5), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_EQ(RunCount(), 1) << "a refused POST stored a run";

  // The finding: a form POST (urlencoded, empty or not) cancelled a run.
  r = http_->Post(absl::StrCat("/v1/runs/", id, ":cancel"),
                  As(sam_, {{"Origin", "http://evil.example"}}), "", "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = http_->Post(absl::StrCat("/v1/runs/", id, ":cancel"), As(sam_), "x=1",
                  "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415);
  r = http_->Post(absl::StrCat("/v1/runs/", id, ":cancel"), As(sam_), "",
                  "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415);
  EXPECT_EQ(RunState(id), "QUEUED") << "a refused POST cancelled the run";

  // The dashboard's own calls: its origin, JSON.
  r = http_->Post(absl::StrCat("/v1/runs/", id, ":cancel"), As(sam_, {{"Origin", Origin()}}),
                  "{}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(RunState(id), "CANCELLED");
  r = http_->Post("/v1/runs", As(sam_, {{"Origin", Origin()}}), SubmitBody(6), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(RunCount(), 2);
}

TEST_F(HttpHardeningTest, AForeignHostIsRefusedAndAllowedHostsAreNot) {
  server::ServerOptions opt;
  opt.http_allowed_hosts = {"lab.example.org"};
  Start(opt);
  const std::string port = absl::StrCat(":", server_->http_port());
  // The finding: DNS rebinding (evil.example resolving to 127.0.0.1) got 200.
  for (const char* path : {"/v1/runs", "/", "/healthz", "/static/app.js"}) {
    auto r = http_->Get(path, As(admin_, {{"Host", "evil.example" + port}}));
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path << ": " << r->body;
    EXPECT_EQ(ErrorField(r->body, "status"), "PERMISSION_DENIED") << path;
    EXPECT_THAT(ErrorField(r->body, "message"), HasSubstr("--http-allowed-host")) << path;
  }
  auto r = http_->Post("/v1/runs", As(admin_, {{"Host", "evil.example" + port}}), SubmitBody(1),
                       "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_EQ(RunCount(), 0);
  for (const std::string& host : {"127.0.0.1" + port, "localhost" + port, "LOCALHOST" + port,
                                 "lab.example.org" + port, std::string("lab.example.org")}) {
    r = http_->Get("/v1/runs", As(admin_, {{"Host", host}}));
    ASSERT_TRUE(r) << host;
    EXPECT_EQ(r->status, 200) << host << ": " << r->body;
  }
}

TEST_F(HttpHardeningTest, EveryResponseCarriesTheSecurityHeaders) {
  Start();
  std::vector<std::pair<std::string, httplib::Result>> replies;
  replies.emplace_back("GET /", http_->Get("/"));
  replies.emplace_back("GET /static/app.js", http_->Get("/static/app.js"));
  replies.emplace_back("GET /healthz", http_->Get("/healthz"));
  replies.emplace_back("GET /v1/runs (401)", http_->Get("/v1/runs"));
  replies.emplace_back("GET /v1/runs", http_->Get("/v1/runs", As(admin_)));
  replies.emplace_back("GET /v1/nothing (404)", http_->Get("/v1/nothing", As(admin_)));
  replies.emplace_back("POST text/plain (415)",
                       http_->Post("/v1/runs", As(admin_), "{}", "text/plain"));
  replies.emplace_back("GET foreign Host (403)",
                       http_->Get("/", httplib::Headers{{"Host", "evil.example"}}));
  for (const auto& [what, r] : replies) {
    ASSERT_TRUE(r) << what;
    const std::string csp = r->get_header_value("Content-Security-Policy");
    EXPECT_THAT(csp, HasSubstr("default-src 'self'")) << what;
    EXPECT_THAT(csp, HasSubstr("frame-ancestors 'none'")) << what;
    EXPECT_THAT(csp, Not(HasSubstr("unsafe-inline"))) << what;
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff") << what;
    EXPECT_EQ(r->get_header_value("Referrer-Policy"), "no-referrer") << what;
    EXPECT_EQ(r->get_header_value("X-Frame-Options"), "DENY") << what;
  }
}

TEST_F(HttpHardeningTest, TheDashboardSignsInWithAnHttpOnlyCookie) {
  Start();
  const std::string id = SamsRun(1);
  // No token: 401, which is what makes the dashboard ask for one.
  auto r = http_->Get("/v1/runs");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);

  r = http_->Post("/v1/session", httplib::Headers{{"Origin", Origin()}},
                  absl::StrCat(R"({"token":")", sam_, R"("})"), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const google::protobuf::Struct who = ParseJson(r->body);
  ASSERT_TRUE(who.fields().contains("user") && who.fields().contains("role")) << r->body;
  EXPECT_EQ(who.fields().at("user").string_value(), "sam");
  EXPECT_EQ(who.fields().at("role").string_value(), "submitter");
  const std::string cookie = r->get_header_value("Set-Cookie");
  EXPECT_THAT(cookie, StartsWith("tapsim_token=" + sam_ + ";"));
  EXPECT_THAT(cookie, HasSubstr("; HttpOnly"));
  EXPECT_THAT(cookie, HasSubstr("; SameSite=Strict"));
  EXPECT_THAT(cookie, HasSubstr("; Path=/"));
  EXPECT_THAT(cookie, Not(HasSubstr("Secure")));  // plain HTTP here (tls_test: Secure)
  EXPECT_THAT(r->body, Not(HasSubstr(sam_))) << "the token is echoed";

  // The cookie names the caller: sam lists, and cancels his own run.
  const httplib::Headers with_cookie = {{"Cookie", "tapsim_token=" + sam_}};
  r = http_->Get("/v1/runs", with_cookie);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  httplib::Headers own_origin = with_cookie;
  own_origin.emplace("Origin", Origin());
  r = http_->Post(absl::StrCat("/v1/runs/", id, ":cancel"), own_origin, "{}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;

  // Bad tokens get no cookie.
  for (const std::string& bad : {std::string(""), std::string("tapsim_1_00"), sam_ + "x"}) {
    r = http_->Post("/v1/session", httplib::Headers{},
                    absl::StrCat(R"({"token":")", bad, R"("})"), "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401) << bad << ": " << r->body;
    EXPECT_FALSE(r->has_header("Set-Cookie")) << bad;
  }
  r = http_->Post("/v1/session", httplib::Headers{}, R"({"token":"x","user":"ada"})",
                  "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  // A page of another site cannot sign a browser in (or out).
  r = http_->Post("/v1/session", httplib::Headers{{"Origin", "http://evil.example"}},
                  absl::StrCat(R"({"token":")", sam_, R"("})"), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_FALSE(r->has_header("Set-Cookie"));

  // Sign-out clears the cookie.
  r = http_->Delete("/v1/session", httplib::Headers{{"Origin", Origin()}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_THAT(r->get_header_value("Set-Cookie"), StartsWith("tapsim_token=;"));
  EXPECT_THAT(r->get_header_value("Set-Cookie"), HasSubstr("Max-Age=0"));
}

// The finding: error replies carried SQL text and the database path. The
// database fills up (db_max_bytes, as a quota or a full disk would): the
// refused submits reach both faces as the SQLite reason and a request id.
TEST_F(HttpHardeningTest, AStoreFailureReachesClientsWithoutSqlOrPath) {
  server::ServerOptions opt;
  opt.db_max_bytes = 160 << 10;
  Start(opt);
  int status = 200;
  std::string body, header_id;
  for (int seed = 1; seed <= 400 && status == 200; ++seed) {
    auto r = http_->Post("/v1/runs", As(admin_), SubmitBody(seed, 100), "application/json");
    ASSERT_TRUE(r);
    status = r->status;
    body = r->body;
    header_id = r->get_header_value("X-Request-Id");
  }
  ASSERT_NE(status, 200) << "the database never filled up";
  EXPECT_EQ(status, 429) << body;
  EXPECT_EQ(ErrorField(body, "status"), "RESOURCE_EXHAUSTED") << body;
  const std::string message = ErrorField(body, "message");
  EXPECT_THAT(message, HasSubstr("database or disk is full")) << body;
  const std::string id = ErrorField(body, "requestId");
  EXPECT_EQ(id.size(), 16u) << body;
  EXPECT_THAT(message, HasSubstr("(request id " + id + ")"));
  EXPECT_EQ(header_id, id);
  for (const std::string& secret : {db_, dir_, std::string("lab.db"), std::string("INSERT"),
                                   std::string("SELECT"), std::string("[")}) {
    EXPECT_THAT(body, Not(HasSubstr(secret))) << body;
  }
  // The server's log has the id with the whole story.
  const std::string log = Log();
  EXPECT_THAT(log, HasSubstr(absl::StrCat("request ", id, ": RESOURCE_EXHAUSTED: database /")));
  const size_t at = log.find(absl::StrCat("request ", id));
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_THAT(log.substr(at, log.find('\n', at) - at), HasSubstr("lab.db"));

  // gRPC: the same message.
  auto channel = grpc::CreateChannel(absl::StrCat("127.0.0.1:", server_->port()),
                                     grpc::InsecureChannelCredentials());
  auto stub = pb::TapSim::NewStub(channel);
  pb::SubmitSweepRequest req;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(SubmitBody(999, 100), &req).ok());
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", "Bearer " + admin_);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  pb::SubmitSweepResponse resp;
  const grpc::Status st = stub->SubmitSweep(&ctx, req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  EXPECT_THAT(st.error_message(), HasSubstr("database or disk is full"));
  EXPECT_THAT(st.error_message(), HasSubstr("(request id "));
  EXPECT_THAT(st.error_message(), Not(HasSubstr(dir_)));
  EXPECT_THAT(st.error_message(), Not(HasSubstr("INSERT")));
  // /healthz, open to all, says as little.
  auto health = http_->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_THAT(health->body, Not(HasSubstr(dir_)));
}

}  // namespace
}  // namespace tapsim
