// Issue 15, "limits with clear errors", against a real tapsim-server (gRPC and
// --http on 127.0.0.1, OS-chosen ports, a temporary database, stopped by
// pid): the run size limits and their flags, text that must be printable
// UTF-8, the per-user limit on queued runs, and the caps on open watches of
// both faces, while the other calls keep answering.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "tests/testing/child_process.h"
#include "tests/testing/service_harness.h"
#include "tests/testing/subprocess.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim {
namespace {

namespace pb = ::tapsim::v1;
using ::tapsim::testing::WaitForFile;
using ::testing::AllOf;
using ::testing::HasSubstr;

// A model-C spec in protobuf's JSON mapping (3 points unless told).
std::string SpecJson(int seed, const std::string& label = "", int particles = 20, int average = 12,
                     const std::string& intensities = "0.5,1,2") {
  return absl::StrCat(R"({"model":"C","dim":2,"particles":)", particles,
                      R"(,"width":6,"boundary":"WALLS","intensityKind":"EPSILON","intensities":[)",
                      intensities, R"(],"equilibrate":4,"average":)", average,
                      R"(,"every":2,"seed":")", seed, R"(","protocol":"INDEPENDENT","label":")",
                      label, R"("})");
}

pb::SweepSpec SpecProto(int seed, int particles = 20) {
  pb::SweepSpec s;
  s.set_model(pb::SweepSpec::C);
  s.set_dim(2);
  s.set_particles(particles);
  s.set_width(6);
  s.set_boundary(pb::SweepSpec::WALLS);
  s.set_intensity_kind(pb::SweepSpec::EPSILON);
  s.add_intensities(0.5);
  s.set_equilibrate(4);
  s.set_average(12);
  s.set_every(2);
  s.set_seed(seed);
  s.set_protocol(pb::SweepSpec::INDEPENDENT);
  return s;
}

// A raw HTTP/1.1 connection to 127.0.0.1:port: a watch stream held open for
// as long as the object lives, read only as far as a test needs.
class RawHttp {
 public:
  explicit RawHttp(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    timeval tv{10, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    connected_ = connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  }
  RawHttp(const RawHttp&) = delete;
  RawHttp& operator=(const RawHttp&) = delete;
  ~RawHttp() {
    if (fd_ >= 0) close(fd_);
  }

  bool Send(const std::string& path) {
    const std::string req = absl::StrCat("GET ", path, " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    return connected_ && write(fd_, req.data(), req.size()) == static_cast<ssize_t>(req.size());
  }
  // What has arrived once `needle` has (or the 10 s read timeout passed).
  std::string ReadUntil(const std::string& needle) {
    char buf[4096];
    while (!absl::StrContains(got_, needle)) {
      const ssize_t n = read(fd_, buf, sizeof(buf));
      if (n <= 0) break;
      got_.append(buf, static_cast<size_t>(n));
    }
    return got_;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string got_;
};

class LimitsTest : public ::tapsim::testing::ServiceHarness {
 protected:
  void TearDown() override {
    if (server_ != nullptr) {
      server_->Signal(SIGTERM);
      EXPECT_EQ(server_->Wait(30), 0) << server_->err();
    }
    ServiceHarness::TearDown();
  }

  // The server (no workers: runs stay QUEUED) with its REST face, and `flags`.
  void StartServer(std::vector<std::string> flags) {
    flags.insert(flags.end(), {"--http", "127.0.0.1:0", "--http-port-file", dir_ + "/http-port"});
    ServiceHarness::StartServer(flags);
    if (HasFatalFailure()) return;
    const std::string port = WaitForFile(dir_ + "/http-port", 30);
    ASSERT_FALSE(port.empty()) << "server did not start: " << server_->err();
    ASSERT_TRUE(absl::SimpleAtoi(absl::StripAsciiWhitespace(port), &http_port_));
    stub_ = pb::TapSim::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
  }

  std::pair<int, std::string> Get(const std::string& path) {
    httplib::Client c("127.0.0.1", http_port_);
    c.set_read_timeout(30, 0);
    auto res = c.Get(path.c_str());
    if (!res) return {-1, httplib::to_string(res.error())};
    return {res->status, res->body};
  }
  std::pair<int, std::string> PostRun(const std::string& spec_json) {
    httplib::Client c("127.0.0.1", http_port_);
    c.set_read_timeout(30, 0);
    auto res = c.Post("/v1/runs", absl::StrCat(R"({"spec":)", spec_json, "}"), "application/json");
    if (!res) return {-1, httplib::to_string(res.error())};
    return {res->status, res->body};
  }
  grpc::Status GrpcSubmit(const pb::SweepSpec& spec, pb::SubmitSweepResponse* resp = nullptr) {
    pb::SubmitSweepRequest req;
    *req.mutable_spec() = spec;
    pb::SubmitSweepResponse ignored;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    return stub_->SubmitSweep(&ctx, req, resp != nullptr ? resp : &ignored);
  }
  // The runs gRPC ListRuns returns (-1 if it fails).
  int GrpcListed() {
    pb::ListRunsRequest req;
    pb::ListRunsResponse resp;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    const grpc::Status st = stub_->ListRuns(&ctx, req, &resp);
    EXPECT_TRUE(st.ok()) << st.error_message();
    return st.ok() ? resp.runs_size() : -1;
  }
  // How many times `"name":"runs/` occurs in GET /v1/runs (-1 unless 200).
  int RestListed() {
    const auto [status, body] = Get("/v1/runs");
    EXPECT_EQ(status, 200) << body;
    if (status != 200) return -1;
    int n = 0;
    for (size_t at = body.find("\"name\":\"runs/"); at != std::string::npos;
         at = body.find("\"name\":\"runs/", at + 1)) {
      ++n;
    }
    return n;
  }

  int http_port_ = 0;
  std::unique_ptr<pb::TapSim::Stub> stub_;
};

void ExpectRefused(const std::pair<int, std::string>& reply, int http, const std::string& status,
                   const std::string& part) {
  SCOPED_TRACE(reply.second);
  EXPECT_EQ(reply.first, http);
  EXPECT_THAT(reply.second,
              AllOf(HasSubstr(absl::StrCat("\"code\":", http)),
                    HasSubstr(absl::StrCat("\"status\":\"", status, "\"")), HasSubstr(part)));
}

TEST_F(LimitsTest, RunSizeLimitsNameTheFieldValueAndLimitAndStoreNothing) {
  StartServer({"--max-points", "4", "--max-particles", "50", "--max-taps", "100"});
  ExpectRefused(PostRun(SpecJson(1, "", 20, 12, "0.5,1,1.5,2,2.5")), 400, "INVALID_ARGUMENT",
                "intensities: 5 points; this server takes at most 4 per run (--max-points)");
  ExpectRefused(PostRun(SpecJson(1, "", 20, 12, "0.5,1,1.5,2,2.5")), 400, "INVALID_ARGUMENT",
                "\"field\":\"spec.intensities\"");
  ExpectRefused(PostRun(SpecJson(1, "", 20, 200)), 400, "INVALID_ARGUMENT",
                "4 + 200 = 204 taps per point; this server takes at most 100 (--max-taps)");
  const grpc::Status particles = GrpcSubmit(SpecProto(1, 60));
  EXPECT_EQ(particles.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(particles.error_message(),
              HasSubstr("particles: 60; this server takes at most 50 (--max-particles)"));
  EXPECT_EQ(RestListed(), 0);
  EXPECT_EQ(PostRun(SpecJson(1)).first, 200);
  EXPECT_EQ(RestListed(), 1);
}

TEST_F(LimitsTest, TheWorkLimitBitesOnTheProduct) {
  StartServer({"--max-work", "1000"});
  // 20 particles x 16 taps x 3 points = 960; 21 x 16 x 3 = 1008.
  EXPECT_EQ(PostRun(SpecJson(1, "", 20)).first, 200);
  ExpectRefused(PostRun(SpecJson(2, "", 21)), 400, "INVALID_ARGUMENT",
                "21 x 16 x 3 = 1008 particle-taps; this server takes at most 1000 per run "
                "(--max-work)");
  EXPECT_EQ(RestListed(), 1);
}

TEST_F(LimitsTest, LabelsMustBePrintableUtf8AndListingKeepsWorking) {
  StartServer({});
  // Raw bytes in the body: invalid UTF-8, and 255 bytes + the first half of
  // an e-acute (the issue's owner attack, as a label).
  ExpectRefused(PostRun(SpecJson(1, "bad \xff\xfe")), 400, "INVALID_ARGUMENT", "");
  ExpectRefused(PostRun(SpecJson(2, std::string(255, 'a') + "\xc3")), 400, "INVALID_ARGUMENT", "");
  // An OSC 52 sequence (writes a terminal's clipboard), as JSON escapes.
  ExpectRefused(PostRun(SpecJson(3, R"(x\u001b]52;c;SGVsbG8=\u0007)")), 400, "INVALID_ARGUMENT",
                "\"field\":\"spec.label\"");
  pb::SweepSpec osc = SpecProto(4);
  osc.set_label("x\x1b]52;c;SGVsbG8=\x07");
  const grpc::Status st = GrpcSubmit(osc);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("label: control character U+001B"));
  pb::SweepSpec tag = SpecProto(5);
  tag.add_tags("t\x1b[2J");
  EXPECT_EQ(GrpcSubmit(tag).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Nothing stored; both faces and the CLI list fine, with a good run too.
  EXPECT_EQ(RestListed(), 0);
  EXPECT_EQ(PostRun(SpecJson(6, "\\u03b5 scan, r\\u00e9sum\\u00e9")).first, 200);
  EXPECT_EQ(RestListed(), 1);
  EXPECT_EQ(GrpcListed(), 1);
  const auto list = Cli({"list"});
  EXPECT_EQ(list.exit_code, 0) << list.err;
}

TEST_F(LimitsTest, QueuedRunsPerUserAreCapped) {
  StartServer({"--max-queued-runs", "2"});
  ASSERT_EQ(PostRun(SpecJson(1)).first, 200);
  pb::SubmitSweepResponse second;
  ASSERT_TRUE(GrpcSubmit(SpecProto(2), &second).ok());
  ExpectRefused(PostRun(SpecJson(3)), 429, "RESOURCE_EXHAUSTED",
                "anonymous already has 2 runs queued or running, the most one user may have "
                "(--max-queued-runs 2)");
  const grpc::Status st = GrpcSubmit(SpecProto(4));
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(st.error_message(), HasSubstr("--max-queued-runs 2"));
  EXPECT_EQ(RestListed(), 2);
  // A finished run frees a place.
  httplib::Client c("127.0.0.1", http_port_);
  auto cancel =
      c.Post(absl::StrCat("/v1/", second.run().name(), ":cancel").c_str(), "", "application/json");
  ASSERT_TRUE(cancel);
  ASSERT_EQ(cancel->status, 200) << cancel->body;
  EXPECT_EQ(PostRun(SpecJson(3)).first, 200);
}

TEST_F(LimitsTest, SseWatchesAreCappedAndOtherCallsStillAnswer) {
  StartServer({"--max-sse-watches", "2"});
  const auto submitted = PostRun(SpecJson(1));
  ASSERT_EQ(submitted.first, 200) << submitted.second;
  std::vector<std::unique_ptr<RawHttp>> open;
  for (int i = 0; i < 2; ++i) {
    open.push_back(std::make_unique<RawHttp>(http_port_));
    ASSERT_TRUE(open.back()->Send("/v1/runs/1:watch"));
    const std::string got = open.back()->ReadUntil("event: snapshot");
    ASSERT_THAT(got, AllOf(HasSubstr("HTTP/1.1 200"), HasSubstr("event: snapshot"))) << i;
  }
  RawHttp third(http_port_);
  ASSERT_TRUE(third.Send("/v1/runs/1:watch"));
  const std::string refused = third.ReadUntil("}}");
  EXPECT_THAT(
      refused,
      AllOf(HasSubstr("HTTP/1.1 429"), HasSubstr("Retry-After: 5"), HasSubstr("application/json"),
            HasSubstr("\"status\":\"RESOURCE_EXHAUSTED\""), HasSubstr("(--max-sse-watches 2)")));
  // The short calls find a thread while the watches stay open.
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(Get("/healthz").first, 200);
    EXPECT_EQ(Get("/v1/runs/1").first, 200);
  }
  EXPECT_EQ(RestListed(), 1);
}

TEST_F(LimitsTest, GrpcWatchesAreCappedAndOtherCallsStillAnswer) {
  StartServer({"--max-grpc-watches", "2"});
  pb::SubmitSweepResponse run;
  ASSERT_TRUE(GrpcSubmit(SpecProto(1), &run).ok());
  pb::WatchRunRequest req;
  req.set_name(run.run().name());
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReader<pb::WatchRunEvent>>> readers;
  for (int i = 0; i < 2; ++i) {
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    readers.push_back(stub_->WatchRun(contexts.back().get(), req));
    pb::WatchRunEvent first;
    ASSERT_TRUE(readers.back()->Read(&first)) << i;
    EXPECT_TRUE(first.has_snapshot());
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    auto third = stub_->WatchRun(&ctx, req);
    pb::WatchRunEvent ev;
    EXPECT_FALSE(third->Read(&ev));
    const grpc::Status st = third->Finish();
    EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_THAT(st.error_message(), HasSubstr("(--max-grpc-watches 2)"));
  }
  EXPECT_EQ(GrpcListed(), 1);
  EXPECT_EQ(Get("/healthz").first, 200);
  // A watcher that goes away gives its place back.
  contexts[0]->TryCancel();
  readers[0]->Finish();
  const bool reopened = ::tapsim::testing::WaitUntil(
      [&] {
        grpc::ClientContext ctx;
        ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
        auto again = stub_->WatchRun(&ctx, req);
        pb::WatchRunEvent ev;
        const bool ok = again->Read(&ev);
        ctx.TryCancel();
        again->Finish();
        return ok;
      },
      20);
  EXPECT_TRUE(reopened);
  contexts[1]->TryCancel();
  readers[1]->Finish();
}

TEST_F(LimitsTest, HelpNamesEveryLimitAndTheDefaultDatabaseCap) {
  const auto help = ::tapsim::testing::RunProcess({TAPSIM_SERVER_BINARY, "--help"}, 30);
  EXPECT_EQ(help.exit_code, 0) << help.err;
  for (const char* flag :
       {"--max-points", "--max-particles", "--max-taps", "--max-work", "--max-queued-runs",
        "--max-sse-watches", "--max-grpc-watches", "--db-max-size"}) {
    EXPECT_THAT(help.out, HasSubstr(flag));
  }
  EXPECT_THAT(help.out, HasSubstr("64G"));
  const auto bad = ::tapsim::testing::RunProcess(
      {TAPSIM_SERVER_BINARY, "--db", dir_ + "/x.db", "--max-points", "-1"}, 30);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

}  // namespace
}  // namespace tapsim
