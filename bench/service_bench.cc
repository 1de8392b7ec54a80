// The service's overhead and rates, through gRPC on 127.0.0.1:
// - one sweep run by a worker through the server vs by sim::RunTask alone
//   (target: under 3% more wall time);
// - samples ingested through a TaskStream into SQLite (target: 50,000/s);
// - submits per second (target: 500/s).
// The ingest and submit benchmarks run in three security modes, side by side
// (the last argument): 0 plaintext without tokens (tapsim-server --no-auth),
// 1 plaintext with a stored token on every call, 2 the same over TLS (a CA
// and a certificate for 127.0.0.1 made with openssl in a temporary folder).
//
//   build-bench/bench/tapsim_bench_service --benchmark_repetitions=5
//       --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
// (random interleaving runs the direct and the service sweeps alternately, so
// the machine's drift hits both alike).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/notification.h"
#include "benchmark/benchmark.h"
#include "grpcpp/grpcpp.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "proto/tapsim/v1/worker_queue.grpc.pb.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "server/auth.h"
#include "server/host/server.h"
#include "server/store/sqlite_store.h"
#include "sim/sweep/task_run.h"
#include "worker/worker.h"

namespace tapsim {
namespace {

namespace pb = ::tapsim::v1;

std::string FreshDatabase(const std::string& name) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A CA and a server certificate for 127.0.0.1, made once per process.
const std::string& CertificateFolder() {
  static const std::string dir = [] {
    const std::string d = (std::filesystem::temp_directory_path() / "tapsim_bench_tls").string();
    std::filesystem::create_directories(d);
    const std::string script = absl::StrCat(
        "cd '", d, "' && openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.pem ",
        "-days 2 -subj /CN=tapsim-bench-ca 2>/dev/null && ",
        "openssl req -newkey rsa:2048 -nodes -keyout server.key -out server.csr ",
        "-subj /CN=127.0.0.1 2>/dev/null && printf 'subjectAltName=IP:127.0.0.1\\n' > ext.cnf && ",
        "openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial ",
        "-out server.pem -days 2 -extfile ext.cnf 2>/dev/null");
    if (std::system(script.c_str()) != 0) std::abort();
    return d;
  }();
  return dir;
}

// A server on 127.0.0.1 and what a client needs to call it in `mode` (see
// the top of the file).
struct Served {
  std::unique_ptr<server::TapsimServer> server;
  std::shared_ptr<grpc::Channel> channel;
  std::string token;  // empty in mode 0

  void Authorize(grpc::ClientContext& ctx) const {
    if (!token.empty()) ctx.AddMetadata("authorization", absl::StrCat("Bearer ", token));
  }
};

Served StartOrDie(const std::string& db, int mode = 0) {
  Served s;
  server::ServerOptions opt;
  opt.db_path = FreshDatabase(db);
  opt.listen = "127.0.0.1:0";
  opt.require_tokens = mode >= 1;
  // BM_Submit queues thousands of runs and BM_IngestThroughTaskStream one of
  // 1e8 taps: far past a lab server's default limits, on purpose.
  opt.service.limits = server::RunLimits::None();
  opt.service.max_queued_runs = 0;
  if (mode >= 1) {
    auto store = store::SqliteStore::Open(opt.db_path);
    if (!store.ok()) std::abort();
    auto token = server::CreateToken(**store, "bench", server::Role::kAdmin, absl::Now());
    if (!token.ok()) std::abort();
    s.token = *token;
  }
  if (mode == 2) {
    opt.tls_cert_file = CertificateFolder() + "/server.pem";
    opt.tls_key_file = CertificateFolder() + "/server.key";
  }
  auto started = server::TapsimServer::Start(opt);
  if (!started.ok()) std::abort();
  s.server = std::move(*started);
  const std::string address = absl::StrCat("127.0.0.1:", s.server->port());
  if (mode == 2) {
    grpc::SslCredentialsOptions tls;
    tls.pem_root_certs = ReadFile(CertificateFolder() + "/ca.pem");
    s.channel = grpc::CreateChannel(address, grpc::SslCredentials(tls));
  } else {
    s.channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  }
  return s;
}

// Two points of a 150-disk model-C bed: a few seconds of physics in all.
sim::SweepSpec SweepSpec(uint64_t seed) {
  sim::SweepSpec s;
  s.container.dim = 2;
  s.container.width = 10;
  s.particles = 150;
  s.intensities = {0.5, 2};
  s.equilibrate = 5;
  s.average = 60;
  s.seed = seed;
  return s;
}

void BM_SweepDirect(benchmark::State& state) {
  uint64_t seed = 1;
  int64_t samples = 0;
  for (auto _ : state) {
    const sim::SweepSpec spec = SweepSpec(seed++);
    for (int t = 0; t < sim::TaskCount(spec); ++t) {
      if (!sim::RunTask(spec, t, {[&](const sim::Sample&) { ++samples; }, {}}).ok()) std::abort();
    }
  }
  state.counters["samples"] = static_cast<double>(samples);
}

// The same sweeps (same seeds), submitted to a server and run by one worker
// slot over TCP, timed from submit to SUCCEEDED as the watch sees it.
void BM_SweepThroughService(benchmark::State& state) {
  Served served = StartOrDie("tapsim_bench_service_sweep.db");
  worker::Worker worker(
      worker::MakeWorkerChannel(absl::StrCat("127.0.0.1:", served.server->port())),
      worker::WorkerOptions{});
  worker.Start();
  auto stub = pb::TapSim::NewStub(served.channel);
  uint64_t seed = 1;
  for (auto _ : state) {
    pb::SubmitSweepRequest req;
    *req.mutable_spec() = wire::ToProto(SweepSpec(seed++));
    req.set_force(true);
    pb::SubmitSweepResponse resp;
    grpc::ClientContext ctx;
    if (!stub->SubmitSweep(&ctx, req, &resp).ok()) std::abort();
    pb::WatchRunRequest watch;
    watch.set_name(resp.run().name());
    grpc::ClientContext wctx;
    auto reader = stub->WatchRun(&wctx, watch);
    pb::WatchRunEvent ev;
    pb::Run::State final_state = pb::Run::STATE_UNSPECIFIED;
    while (reader->Read(&ev)) {
      if (ev.has_run()) final_state = ev.run().state();
    }
    if (!reader->Finish().ok() || final_state != pb::Run::SUCCEEDED) std::abort();
  }
  worker.Shutdown();
  worker.Wait();
}

// A worker's sample stream: batches of state.range(0) samples, each acked
// (stored in one SQLite transaction) before the next is sent.
void BM_IngestThroughTaskStream(benchmark::State& state) {
  const Served served = StartOrDie("tapsim_bench_service_ingest.db", static_cast<int>(state.range(1)));
  auto channel = served.channel;
  sim::SweepSpec spec = SweepSpec(1);
  spec.intensities = {1};
  spec.average = 100000000;
  {
    pb::SubmitSweepRequest req;
    *req.mutable_spec() = wire::ToProto(spec);
    pb::SubmitSweepResponse resp;
    grpc::ClientContext ctx;
    served.Authorize(ctx);
    if (!pb::TapSim::NewStub(channel)->SubmitSweep(&ctx, req, &resp).ok()) std::abort();
  }
  auto queue = pb::WorkerQueue::NewStub(channel);
  pb::LeaseTaskResponse lease;
  {
    pb::LeaseTaskRequest req;
    req.set_worker("bench");
    grpc::ClientContext ctx;
    served.Authorize(ctx);
    if (!queue->LeaseTask(&ctx, req, &lease).ok() || !lease.has_lease()) std::abort();
  }
  grpc::ClientContext ctx;
  served.Authorize(ctx);
  auto stream = queue->TaskStream(&ctx);
  const int batch = static_cast<int>(state.range(0));
  // The server takes samples at the taps the spec measures only: from the
  // first after equilibration, every tap (every = 1).
  int64_t tap = spec.equilibrate, stored = 0, id = 0;
  for (auto _ : state) {
    pb::TaskStreamRequest req;
    req.set_task(lease.lease().task());
    req.set_attempt(lease.lease().attempt());
    req.set_lease_secret(lease.lease().lease_secret());
    req.set_message_id(++id);
    for (int i = 0; i < batch; ++i) {
      sim::Sample s;
      s.tap = ++tap;
      s.epsilon = 1;  // the point's (epsilon 1: A = 2)
      s.expansion = 2;
      s.phi = 0.78 + 1e-9 * tap;
      *req.mutable_samples()->add_samples() = wire::ToProto(s);
    }
    pb::TaskStreamResponse resp;
    if (!stream->Write(req) || !stream->Read(&resp)) std::abort();
    stored += resp.ack().samples_stored();
  }
  stream->WritesDone();
  stream->Finish();
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(stored), benchmark::Counter::kIsRate);
}

void BM_Submit(benchmark::State& state) {
  const Served served = StartOrDie("tapsim_bench_service_submit.db", static_cast<int>(state.range(0)));
  auto stub = pb::TapSim::NewStub(served.channel);
  uint64_t seed = 1;
  for (auto _ : state) {
    pb::SubmitSweepRequest req;
    sim::SweepSpec spec = SweepSpec(seed++);
    spec.intensities = {0.1, 0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5};  // 10 tasks
    *req.mutable_spec() = wire::ToProto(spec);
    pb::SubmitSweepResponse resp;
    grpc::ClientContext ctx;
    served.Authorize(ctx);
    if (!stub->SubmitSweep(&ctx, req, &resp).ok()) std::abort();
  }
  state.counters["submits_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_SweepDirect)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_SweepThroughService)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
// {batch, security mode}
BENCHMARK(BM_IngestThroughTaskStream)
    ->ArgsProduct({{100, 1000}, {0, 1, 2}})
    ->ArgNames({"batch", "security"})
    ->UseRealTime();
BENCHMARK(BM_Submit)->DenseRange(0, 2)->ArgName("security")->UseRealTime();

}  // namespace
}  // namespace tapsim
