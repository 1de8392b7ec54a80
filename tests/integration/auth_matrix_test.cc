// Issue 15: every gRPC method and REST route, called as each kind of caller
// (no token, a revoked token, viewer, submitter on its own run and on
// another's, worker, admin), against a real server on 127.0.0.1 (OS-chosen
// ports, a temporary database), with the code each must get. One table:
// adding an RPC or a route without its row here fails the completeness test
// at the bottom.
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "proto/tapsim/v1/reflection_v1.grpc.pb.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "proto/tapsim/v1/worker_queue.grpc.pb.h"
#include "server/auth.h"
#include "server/host/server.h"
#include "server/store/sqlite_store.h"
#include "tests/testing/subprocess.h"
#include "wire/json.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim {
namespace {

namespace pb = ::tapsim::v1;
using server::Role;

enum class Caller { kNone, kRevoked, kViewer, kSubmitterOwn, kSubmitterOther, kWorker, kAdmin };
constexpr Caller kCallers[] = {Caller::kNone,           Caller::kRevoked, Caller::kViewer,
                               Caller::kSubmitterOwn,   Caller::kSubmitterOther,
                               Caller::kWorker,         Caller::kAdmin};

std::string CallerName(Caller c) {
  switch (c) {
    case Caller::kNone: return "no token";
    case Caller::kRevoked: return "revoked token";
    case Caller::kViewer: return "viewer";
    case Caller::kSubmitterOwn: return "submitter (own run)";
    case Caller::kSubmitterOther: return "submitter (another's run)";
    case Caller::kWorker: return "worker";
    case Caller::kAdmin: return "admin";
  }
  return "?";
}

// What a call must get: let through (any code but 16 and 7: the call itself
// may still fail, e.g. NOT_FOUND), refused as unauthenticated, or denied.
enum class Want { kAllowed, kUnauthenticated, kDenied };

// Who may call what, by the issue's rules.
// kSignIn: the dashboard's POST /v1/session is open to every caller by
// nature (the token is in its body, not in a header): any valid token signs
// in; none or a revoked one is UNAUTHENTICATED.
enum class Kind { kRead, kChangeRun, kSubmit, kWorkerCall, kOpen, kSignIn };
Want Expected(Kind kind, Caller c) {
  if (kind == Kind::kOpen) return Want::kAllowed;
  if (kind == Kind::kSignIn) {
    return c == Caller::kNone || c == Caller::kRevoked ? Want::kUnauthenticated : Want::kAllowed;
  }
  if (c == Caller::kNone || c == Caller::kRevoked) return Want::kUnauthenticated;
  if (c == Caller::kAdmin) return Want::kAllowed;
  switch (kind) {
    case Kind::kRead:
      return c == Caller::kWorker ? Want::kDenied : Want::kAllowed;
    case Kind::kSubmit:
      return c == Caller::kSubmitterOwn || c == Caller::kSubmitterOther ? Want::kAllowed
                                                                        : Want::kDenied;
    case Kind::kChangeRun:
      return c == Caller::kSubmitterOwn ? Want::kAllowed : Want::kDenied;
    case Kind::kWorkerCall:
      return c == Caller::kWorker ? Want::kAllowed : Want::kDenied;
    case Kind::kOpen:
    case Kind::kSignIn:
      break;
  }
  return Want::kAllowed;
}

class AuthMatrixTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = testing::MakeTempDir("auth_matrix");
    const std::string db = dir + "/lab.db";
    {
      auto store = store::SqliteStore::Open(db);
      ASSERT_TRUE(store.ok()) << store.status();
      auto make = [&](const char* user, Role role) {
        auto t = server::CreateToken(**store, user, role, absl::Now());
        EXPECT_TRUE(t.ok()) << t.status();
        return *t;
      };
      tokens_[Caller::kRevoked] = make("gone", Role::kAdmin);
      ASSERT_TRUE((*store)->RevokeToken(1, absl::Now()).ok());
      tokens_[Caller::kViewer] = make("vera", Role::kViewer);
      tokens_[Caller::kSubmitterOwn] = make("sam", Role::kSubmitter);
      tokens_[Caller::kSubmitterOther] = make("tom", Role::kSubmitter);
      tokens_[Caller::kWorker] = make("node1", Role::kWorker);
      tokens_[Caller::kAdmin] = make("ada", Role::kAdmin);
      other_worker_token_ = make("node2", Role::kWorker);
    }
    // A report for the /reports/ routes (--reports-dir).
    const std::string reports = dir + "/reports";
    ASSERT_EQ(std::system(("mkdir -p '" + reports + "/demo'").c_str()), 0);
    std::ofstream(reports + "/demo/report.json") << R"({"name":"demo","runs":[],"rows":[]})";
    std::ofstream(reports + "/demo/index.html") << "<!doctype html><p>demo</p>";
    server::ServerOptions opt;
    opt.db_path = db;
    opt.reports_dir = reports;
    opt.listen = "127.0.0.1:0";
    opt.http_listen = "127.0.0.1:0";
    opt.reflection = true;
    auto s = server::TapsimServer::Start(opt);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
    channel_ = grpc::CreateChannel(absl::StrCat("127.0.0.1:", server_->port()),
                                   grpc::InsecureChannelCredentials());
    tapsim_ = pb::TapSim::NewStub(channel_);
    queue_ = pb::WorkerQueue::NewStub(channel_);
    reflection_ = grpc::reflection::v1::ServerReflection::NewStub(channel_);
    http_ = std::make_unique<httplib::Client>("127.0.0.1", server_->http_port());
  }
  void TearDown() override {
    if (server_) server_->Shutdown(absl::Seconds(1));
  }

  std::unique_ptr<grpc::ClientContext> Context(Caller c) {
    return ContextWithToken(tokens_.count(c) ? tokens_[c] : "");
  }
  // "": no token.
  std::unique_ptr<grpc::ClientContext> ContextWithToken(const std::string& token) {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
    return ctx;
  }
  httplib::Headers Headers(Caller c) {
    httplib::Headers h;
    if (tokens_.count(c)) h.emplace("Authorization", "Bearer " + tokens_[c]);
    return h;
  }

  // A fresh QUEUED run owned by sam (the submitter whose run "own" means).
  std::string SamsRun(int seed) {
    pb::SubmitSweepRequest req;
    EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(
                    absl::StrCat(R"({"model":"C","dim":2,"particles":20,"width":5,)",
                                 R"("boundary":"WALLS","intensityKind":"EPSILON",)",
                                 R"("intensities":[0.5],"equilibrate":1,"average":2,"every":1,)",
                                 R"("seed":")", seed, R"(","protocol":"INDEPENDENT"})"),
                    req.mutable_spec())
                    .ok());
    pb::SubmitSweepResponse resp;
    grpc::Status st = tapsim_->SubmitSweep(Context(Caller::kSubmitterOwn).get(), req, &resp);
    EXPECT_TRUE(st.ok()) << st.error_message();
    return resp.run().name();
  }

  std::map<Caller, std::string> tokens_;
  std::string other_worker_token_;  // a second worker identity, node2
  std::unique_ptr<server::TapsimServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<pb::TapSim::Stub> tapsim_;
  std::unique_ptr<pb::WorkerQueue::Stub> queue_;
  std::unique_ptr<grpc::reflection::v1::ServerReflection::Stub> reflection_;
  std::unique_ptr<httplib::Client> http_;
};

struct Row {
  std::string name;  // "TapSim.GetRun", "GET /v1/runs/{id}"
  Kind kind;
};

void Check(const std::string& what, Caller c, Want want, int grpc_code, int http_status) {
  SCOPED_TRACE(absl::StrCat(what, " as ", CallerName(c)));
  const bool is_http = http_status >= 0;
  const int unauth = is_http ? 401 : grpc::StatusCode::UNAUTHENTICATED;
  const int denied = is_http ? 403 : grpc::StatusCode::PERMISSION_DENIED;
  const int got = is_http ? http_status : grpc_code;
  switch (want) {
    case Want::kAllowed:
      EXPECT_NE(got, unauth);
      EXPECT_NE(got, denied);
      if (is_http) {
        EXPECT_NE(got, -1) << "no HTTP response";
      }
      break;
    case Want::kUnauthenticated:
      EXPECT_EQ(got, unauth);
      break;
    case Want::kDenied:
      EXPECT_EQ(got, denied);
      break;
  }
}

TEST_F(AuthMatrixTest, EveryMethodAndRouteAsEveryCaller) {
  std::set<std::string> covered;
  int seed = 100;
  for (Caller c : kCallers) {
    // Each caller gets its own runs to act on, so one caller's cancel does
    // not change what the next one sees. "Another's" run is sam's too: the
    // caller then is tom.
    const std::string run = SamsRun(++seed);
    const std::string id = run.substr(std::string("runs/").size());
    auto grpc_row = [&](const std::string& name, Kind kind, grpc::Status st) {
      covered.insert(name);
      Check(name, c, Expected(kind, c), st.error_code(), -1);
    };
    auto http_row = [&](const std::string& name, Kind kind, const httplib::Result& r) {
      covered.insert(name);
      Check(name, c, Expected(kind, c), 0, r ? r->status : -1);
    };

    {
      pb::SubmitSweepRequest req;
      pb::SubmitSweepResponse resp;
      grpc_row("TapSim.SubmitSweep", Kind::kSubmit,
               tapsim_->SubmitSweep(Context(c).get(), req, &resp));
    }
    {
      pb::GetRunRequest req;
      req.set_name(run);
      pb::Run resp;
      grpc_row("TapSim.GetRun", Kind::kRead, tapsim_->GetRun(Context(c).get(), req, &resp));
    }
    {
      // Reflection v1 describes the public contract: open, as v1alpha is.
      auto ctx = Context(c);
      auto stream = reflection_->ServerReflectionInfo(ctx.get());
      grpc::reflection::v1::ServerReflectionRequest req;
      req.set_list_services("");
      grpc::reflection::v1::ServerReflectionResponse resp;
      EXPECT_TRUE(stream->Write(req));
      EXPECT_TRUE(stream->Read(&resp));
      EXPECT_GE(resp.list_services_response().service_size(), 4);
      stream->WritesDone();
      grpc_row("ServerReflection.ServerReflectionInfo", Kind::kOpen, stream->Finish());
    }
    {
      pb::ListRunsRequest req;
      pb::ListRunsResponse resp;
      grpc_row("TapSim.ListRuns", Kind::kRead, tapsim_->ListRuns(Context(c).get(), req, &resp));
    }
    {
      pb::WatchRunRequest req;
      req.set_name(run);
      auto ctx = Context(c);
      ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(800));
      auto reader = tapsim_->WatchRun(ctx.get(), req);
      pb::WatchRunEvent ev;
      while (reader->Read(&ev)) {
      }
      grpc::Status st = reader->Finish();
      grpc_row("TapSim.WatchRun", Kind::kRead, st);
    }
    {
      pb::GetResultsRequest req;
      req.set_name(run);
      pb::GetResultsResponse resp;
      grpc_row("TapSim.GetResults", Kind::kRead,
               tapsim_->GetResults(Context(c).get(), req, &resp));
    }
    {
      pb::GetPackingRequest req;
      req.set_name(run);
      pb::Packing resp;
      grpc_row("TapSim.GetPacking", Kind::kRead,
               tapsim_->GetPacking(Context(c).get(), req, &resp));
    }
    {
      pb::CancelRunRequest req;
      req.set_name(run);
      pb::Run resp;
      grpc_row("TapSim.CancelRun", Kind::kChangeRun,
               tapsim_->CancelRun(Context(c).get(), req, &resp));
    }
    {
      pb::RetryRunRequest req;
      req.set_name(run);
      pb::Run resp;
      grpc_row("TapSim.RetryRun", Kind::kChangeRun,
               tapsim_->RetryRun(Context(c).get(), req, &resp));
    }
    {
      pb::LeaseTaskRequest req;
      req.set_worker("matrix/0");
      req.mutable_wait()->set_nanos(1000000);
      pb::LeaseTaskResponse resp;
      grpc_row("WorkerQueue.LeaseTask", Kind::kWorkerCall,
               queue_->LeaseTask(Context(c).get(), req, &resp));
      if (resp.has_lease()) {  // give it back, so later callers see a queued task
        // As its holder: a lease is bound to the identity that took it and
        // fenced by its secret.
        pb::FailTaskRequest fail;
        fail.set_task(resp.lease().task());
        fail.set_attempt(resp.lease().attempt());
        fail.set_lease_secret(resp.lease().lease_secret());
        fail.set_kind(pb::FailTaskRequest::RELEASED);
        pb::FailTaskResponse fr;
        const grpc::Status back = queue_->FailTask(Context(c).get(), fail, &fr);
        EXPECT_TRUE(back.ok()) << back.error_message();
      }
    }
    {
      auto ctx = Context(c);
      auto stream = queue_->TaskStream(ctx.get());
      pb::TaskStreamRequest req;
      req.set_task(run + "/tasks/0");
      req.set_attempt(1);
      req.mutable_heartbeat();
      stream->Write(req);
      stream->WritesDone();
      pb::TaskStreamResponse resp;
      while (stream->Read(&resp)) {
      }
      grpc_row("WorkerQueue.TaskStream", Kind::kWorkerCall, stream->Finish());
    }
    {
      pb::CompleteTaskRequest req;
      req.set_task(run + "/tasks/0");
      req.set_attempt(1);
      pb::CompleteTaskResponse resp;
      grpc_row("WorkerQueue.CompleteTask", Kind::kWorkerCall,
               queue_->CompleteTask(Context(c).get(), req, &resp));
    }
    {
      pb::FailTaskRequest req;
      req.set_task(run + "/tasks/0");
      req.set_attempt(1);
      req.set_kind(pb::FailTaskRequest::TRANSIENT);
      pb::FailTaskResponse resp;
      grpc_row("WorkerQueue.FailTask", Kind::kWorkerCall,
               queue_->FailTask(Context(c).get(), req, &resp));
    }

    // REST: the same API, and what only REST has.
    const httplib::Headers h = Headers(c);
    const std::string base = "/v1/runs/" + id;
    http_row("POST /v1/runs", Kind::kSubmit,
             http_->Post("/v1/runs", h, R"({"spec":{}})", "application/json"));
    http_row("GET /v1/runs", Kind::kRead, http_->Get("/v1/runs", h));
    http_row("GET /v1/runs/{id}", Kind::kRead, http_->Get(base, h));
    http_row("GET /v1/runs/{id}/points", Kind::kRead, http_->Get(base + "/points", h));
    http_row("GET /v1/runs/{id}/samples", Kind::kRead, http_->Get(base + "/samples", h));
    http_row("GET /v1/runs/{id}/packings/{point}", Kind::kRead,
             http_->Get(base + "/packings/0", h));
    http_row("GET /v1/runs/{id}/plot.png", Kind::kRead, http_->Get(base + "/plot.png", h));
    {
      httplib::Client watcher("127.0.0.1", server_->http_port());
      watcher.set_read_timeout(1, 0);
      http_row("GET /v1/runs/{id}:watch", Kind::kRead, watcher.Get(base + ":watch", h));
    }
    http_row("GET /metrics", Kind::kRead, http_->Get("/metrics", h));
    http_row("POST /v1/runs/{id}:cancel", Kind::kChangeRun,
             http_->Post(base + ":cancel", h, "{}", "application/json"));
    http_row("POST /v1/runs/{id}:retry", Kind::kChangeRun,
             http_->Post(base + ":retry", h, "{}", "application/json"));
    // Issue 20: tapsim reproduce's reports (--reports-dir), read as runs are.
    for (const char* path : {"/reports/", "/reports/demo/index.html"}) {
      const httplib::Result r = http_->Get(path, h);
      http_row(path[9] == '\0' ? "GET /reports/" : "GET /reports/{name}/{file}", Kind::kRead, r);
      if (Expected(Kind::kRead, c) == Want::kAllowed) {
        EXPECT_EQ(r ? r->status : -1, 200) << path << " as " << CallerName(c);
      }
    }
    http_row("GET /healthz", Kind::kOpen, http_->Get("/healthz", h));
    http_row("GET / (dashboard)", Kind::kOpen, http_->Get("/", h));
    // The session routes: the token in the body is what counts.
    http_row("POST /v1/session", Kind::kSignIn,
             http_->Post("/v1/session", httplib::Headers{},
                         absl::StrCat(R"({"token":")", tokens_.count(c) ? tokens_[c] : "", R"("})"),
                         "application/json"));
    http_row("DELETE /v1/session", Kind::kOpen, http_->Delete("/v1/session", h));
  }

  // Every method of both services has its rows.
  for (const char* full_name :
       {"tapsim.v1.TapSim", "tapsim.v1.WorkerQueue", "grpc.reflection.v1.ServerReflection"}) {
    const google::protobuf::ServiceDescriptor* service =
        google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(full_name);
    ASSERT_NE(service, nullptr) << full_name;
    for (int i = 0; i < service->method_count(); ++i) {
      const std::string name = absl::StrCat(service->name(), ".", service->method(i)->name());
      EXPECT_TRUE(covered.count(name)) << name << " has no row in the role x method table";
    }
  }
}

// Issue 15: a lease is bound to the worker identity that took it. Another
// worker token (or an admin's), even with the task, the attempt and the
// lease's secret, is refused with PERMISSION_DENIED and changes nothing;
// the holder's own writes go through.
TEST_F(AuthMatrixTest, ALeaseIsBoundToTheWorkerIdentityThatTookIt) {
  SamsRun(8);
  pb::LeaseTaskRequest lease_req;
  lease_req.set_worker("node1:4242/0");
  pb::LeaseTaskResponse leased;
  ASSERT_TRUE(queue_->LeaseTask(Context(Caller::kWorker).get(), lease_req, &leased).ok());
  ASSERT_TRUE(leased.has_lease());
  const pb::Lease& lease = leased.lease();
  ASSERT_EQ(lease.lease_secret().size(), 32u);

  // One heartbeat under the lease as `token`; the stream's end.
  auto heartbeat = [&](const std::string& token, pb::TaskStreamResponse* ack) {
    auto ctx = ContextWithToken(token);
    auto stream = queue_->TaskStream(ctx.get());
    pb::TaskStreamRequest req;
    req.set_task(lease.task());
    req.set_attempt(lease.attempt());
    req.set_lease_secret(lease.lease_secret());
    req.set_message_id(1);
    req.mutable_heartbeat()->set_taps_done(1);
    stream->Write(req);
    stream->WritesDone();
    pb::TaskStreamResponse resp;
    while (stream->Read(&resp)) *ack = resp;
    return stream->Finish();
  };
  for (const std::string& token : {other_worker_token_, tokens_[Caller::kAdmin]}) {
    pb::TaskStreamResponse ack;
    EXPECT_EQ(heartbeat(token, &ack).error_code(), grpc::StatusCode::PERMISSION_DENIED);
    pb::CompleteTaskRequest complete;
    complete.set_task(lease.task());
    complete.set_attempt(lease.attempt());
    complete.set_lease_secret(lease.lease_secret());
    complete.set_taps_done(3);
    pb::CompleteTaskResponse completed;
    EXPECT_EQ(queue_->CompleteTask(ContextWithToken(token).get(), complete, &completed).error_code(),
              grpc::StatusCode::PERMISSION_DENIED);
    pb::FailTaskRequest fail;
    fail.set_task(lease.task());
    fail.set_attempt(lease.attempt());
    fail.set_lease_secret(lease.lease_secret());
    fail.set_kind(pb::FailTaskRequest::PERMANENT);
    fail.set_error("not yours");
    pb::FailTaskResponse failed;
    EXPECT_EQ(queue_->FailTask(ContextWithToken(token).get(), fail, &failed).error_code(),
              grpc::StatusCode::PERMISSION_DENIED);
  }
  // The holder's lease is as it was: its heartbeat is acked, and it gives
  // the task back.
  pb::TaskStreamResponse ack;
  const grpc::Status own = heartbeat(tokens_[Caller::kWorker], &ack);
  EXPECT_TRUE(own.ok()) << own.error_message();
  EXPECT_TRUE(ack.has_ack());
  pb::FailTaskRequest release;
  release.set_task(lease.task());
  release.set_attempt(lease.attempt());
  release.set_lease_secret(lease.lease_secret());
  release.set_kind(pb::FailTaskRequest::RELEASED);
  pb::FailTaskResponse released;
  const grpc::Status back =
      queue_->FailTask(Context(Caller::kWorker).get(), release, &released);
  EXPECT_TRUE(back.ok()) << back.error_message();
  EXPECT_TRUE(released.requeued());
}

TEST_F(AuthMatrixTest, TheOwnerOfARunIsTheTokensUserNeverAHeader) {
  pb::GetRunRequest req;
  req.set_name(SamsRun(7));
  auto ctx = Context(Caller::kAdmin);
  pb::Run run;
  ASSERT_TRUE(tapsim_->GetRun(ctx.get(), req, &run).ok());
  EXPECT_EQ(run.owner(), "sam");
  // A forged owner header changes nothing.
  httplib::Headers h = Headers(Caller::kSubmitterOther);
  h.emplace("X-Tapsim-Owner", "sam");
  auto r = http_->Post(absl::StrCat("/v1/", req.name(), ":cancel"), h, "{}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403) << r->body;
}

}  // namespace
}  // namespace tapsim
