// How many worker slots one tapsim-server carries (issue 17, "How far one
// server goes"). For each slot count K (default 10, 100, 500):
//   - a fresh tapsim-server process (the real binary, its own SQLite file)
//     with enough queued tiny tasks (model B, 4 disks, 20 measured taps
//     each) to keep every slot busy;
//   - K slots in this process, each a loop of the real WorkerQueue protocol:
//     LeaseTask, then worker::TaskRunner (the worker's own code: the model
//     runs, samples stream in batches, heartbeats, CompleteTask); slots share
//     a channel per 10, as workers of 10 slots would;
//   - one user calling GetRun and ListRuns (page of 50) in turn, 10 times a
//     second, as `tapsim status` and `tapsim list` would;
//   - after a warm-up, a window of --seconds: samples acknowledged (stored)
//     per second, the LeaseTask latency (p50, p99) seen by the slots, the
//     user's GetRun and ListRuns latency (p50, p99), and the server
//     process's CPU (utime+stime over the window, in cores) and peak RSS.
// The tasks' simulation runs here, on the same machine: on a small machine
// it competes with the server for CPU, so the figures are a lower bound.
//
//   build/bench/tapsim_bench_scale [--slots 10,100,500] [--seconds 20]
//       [--server-bin build/server/tapsim-server]
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "proto/tapsim/v1/worker_queue.grpc.pb.h"
#include "wire/result_convert.h"
#include "worker/task_runner.h"
#include "worker/worker.h"

namespace tapsim {
namespace {

namespace pb = ::tapsim::v1;

constexpr int kPointsPerRun = 100;
constexpr int kSamplesPerTask = 20;

struct Config {
  std::vector<int> slots = {10, 100, 500};
  double seconds = 20;
  double warmup = 5;
  std::string server_bin;
};

// Latencies in milliseconds; thread-safe.
class Latencies {
 public:
  void Add(absl::Duration d) {
    absl::MutexLock lock(&mu_);
    ms_.push_back(absl::ToDoubleMilliseconds(d));
  }
  void Clear() {
    absl::MutexLock lock(&mu_);
    ms_.clear();
  }
  double Quantile(double q) {
    absl::MutexLock lock(&mu_);
    if (ms_.empty()) return 0;
    std::vector<double> v = ms_;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
  }
  size_t count() {
    absl::MutexLock lock(&mu_);
    return ms_.size();
  }

 private:
  absl::Mutex mu_;
  std::vector<double> ms_ ABSL_GUARDED_BY(mu_);
};

// A tapsim-server child process, stopped by its PID.
class ServerProcess {
 public:
  ServerProcess(const std::string& bin, const std::string& dir) {
    const std::string db = dir + "/scale.db", port_file = dir + "/port";
    pid_ = fork();
    if (pid_ == 0) {
      execl(bin.c_str(), bin.c_str(), "--db", db.c_str(), "--listen", "127.0.0.1:0",
            "--port-file", port_file.c_str(), "--no-auth", "--quiet",
            "--max-leases-per-identity", "1000000", "--max-queued-runs", "0", "--lease-ttl", "30",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 300 && port_ == 0; ++i) {
      absl::SleepFor(absl::Milliseconds(100));
      std::ifstream in(port_file);
      in >> port_;
    }
    if (port_ == 0) {
      std::fprintf(stderr, "tapsim_bench_scale: %s wrote no port\n", bin.c_str());
      std::abort();
    }
  }
  ~ServerProcess() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  int port() const { return port_; }
  // utime + stime in seconds, from /proc/PID/stat.
  double CpuSeconds() const {
    std::ifstream in(absl::StrCat("/proc/", pid_, "/stat"));
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const std::vector<std::string> f =
        absl::StrSplit(text.substr(text.rfind(')') + 2), ' ');  // fields from 3 on
    double ut = 0, st = 0;
    if (f.size() > 13 && absl::SimpleAtod(f[11], &ut) && absl::SimpleAtod(f[12], &st)) {
      return (ut + st) / static_cast<double>(sysconf(_SC_CLK_TCK));
    }
    return 0;
  }
  // "VmHWM" (peak RSS) in MiB.
  double PeakRssMib() const {
    std::ifstream in(absl::StrCat("/proc/", pid_, "/status"));
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("VmHWM:", 0) == 0) {
        double kb = 0;
        std::istringstream(line.substr(6)) >> kb;
        return kb / 1024;
      }
    }
    return 0;
  }

 private:
  pid_t pid_ = 0;
  int port_ = 0;
};

// This process's CPU (the slots: the model, the protocol, gRPC), in seconds.
double SelfCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

pb::SweepSpec TinySpec(uint64_t seed) {
  pb::SweepSpec s;
  s.set_model(pb::SweepSpec::B);
  s.set_dim(2);
  s.set_particles(4);
  s.set_width(3);
  s.set_boundary(pb::SweepSpec::WALLS);
  s.set_intensity_kind(pb::SweepSpec::EPSILON);
  for (int i = 0; i < kPointsPerRun; ++i) s.add_intensities(0.5 + 0.05 * i);
  s.set_equilibrate(0);
  s.set_average(kSamplesPerTask);
  s.set_every(1);
  s.set_seed(seed);
  s.set_protocol(pb::SweepSpec::INDEPENDENT);
  return s;
}

std::shared_ptr<grpc::Channel> Channel(int port, int index) {
  grpc::ChannelArguments args = worker::WorkerChannelArguments();
  args.SetInt("tapsim.bench.channel", index);  // a connection of its own
  return grpc::CreateCustomChannel(absl::StrCat("127.0.0.1:", port),
                                   grpc::InsecureChannelCredentials(), args);
}

struct Shared {
  std::atomic<bool> stop{false};
  std::atomic<int64_t> samples{0};
  std::atomic<int64_t> tasks{0};
  std::atomic<int64_t> errors{0};
  Latencies lease, get_run, list_runs;
  // What the errors were, for stderr: "LeaseTask UNAVAILABLE", "task kAbandoned", ...
  absl::Mutex mu;
  std::map<std::string, int64_t> kinds ABSL_GUARDED_BY(mu);
  void Error(const std::string& kind) {
    ++errors;
    absl::MutexLock lock(&mu);
    ++kinds[kind];
  }
};

void SlotLoop(pb::WorkerQueue::Stub* stub, int slot, Shared& shared) {
  const std::string name = absl::StrCat("bench/", slot);
  while (!shared.stop.load()) {
    pb::LeaseTaskRequest req;
    req.set_worker(name);
    req.set_code_version(worker::WorkerCodeVersion());
    *req.mutable_wait() = wire::ToProtoDuration(absl::Seconds(2));
    pb::LeaseTaskResponse resp;
    grpc::ClientContext ctx;
    ctx.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(30)));
    const absl::Time t0 = absl::Now();
    const grpc::Status st = stub->LeaseTask(&ctx, req, &resp);
    if (!st.ok() || !resp.has_lease()) {
      shared.Error(st.ok() ? "LeaseTask: no task (queue empty)"
                           : absl::StrCat("LeaseTask code ", st.error_code(), ": ",
                                          st.error_message().substr(0, 200)));
      absl::SleepFor(absl::Milliseconds(100));
      continue;
    }
    shared.lease.Add(absl::Now() - t0);
    worker::TaskRunner::Options options;
    options.checkpoint_interval = absl::Seconds(60);
    options.log = [&shared](absl::string_view line) {
      if (absl::StrContains(line, "failed") || absl::StrContains(line, "abandon") ||
          absl::StrContains(line, "refused")) {
        shared.Error(absl::StrCat("log: ", line.substr(line.find(':') + 1, 160)));
      }
    };
    worker::TaskRunner runner(stub, resp.lease(), name, options);
    const worker::TaskRunner::Outcome outcome = runner.Run();
    if (outcome == worker::TaskRunner::Outcome::kCompleted) {
      shared.samples += runner.samples_acked();
      ++shared.tasks;
    } else {
      shared.Error(absl::StrCat("task outcome ", static_cast<int>(outcome)));
    }
  }
}

void UserLoop(pb::TapSim::Stub* stub, const std::vector<std::string>& runs, Shared& shared) {
  for (size_t i = 0; !shared.stop.load(); ++i) {
    {
      pb::GetRunRequest req;
      req.set_name(runs[i % runs.size()]);
      pb::Run resp;
      grpc::ClientContext ctx;
      const absl::Time t0 = absl::Now();
      if (stub->GetRun(&ctx, req, &resp).ok()) shared.get_run.Add(absl::Now() - t0);
    }
    {
      pb::ListRunsRequest req;
      req.set_page_size(50);
      pb::ListRunsResponse resp;
      grpc::ClientContext ctx;
      const absl::Time t0 = absl::Now();
      if (stub->ListRuns(&ctx, req, &resp).ok()) shared.list_runs.Add(absl::Now() - t0);
    }
    absl::SleepFor(absl::Milliseconds(100));
  }
}

void RunOne(const Config& config, int slots) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / absl::StrCat("tapsim_bench_scale_", getpid()))
          .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    ServerProcess server(config.server_bin, dir);
    auto user_channel = Channel(server.port(), -1);
    auto user = pb::TapSim::NewStub(user_channel);
    // Enough tasks for the window at the best rate seen so far, with room.
    const int runs_needed = 40 + slots / 10;
    std::vector<std::string> runs;
    for (int r = 0; r < runs_needed; ++r) {
      pb::SubmitSweepRequest req;
      *req.mutable_spec() = TinySpec(r + 1);
      pb::SubmitSweepResponse resp;
      grpc::ClientContext ctx;
      const grpc::Status st = user->SubmitSweep(&ctx, req, &resp);
      if (!st.ok()) {
        std::fprintf(stderr, "submit: %s\n", st.error_message().c_str());
        std::abort();
      }
      runs.push_back(resp.run().name());
    }
    Shared shared;
    std::vector<std::shared_ptr<grpc::Channel>> channels;
    std::vector<std::unique_ptr<pb::WorkerQueue::Stub>> stubs;
    for (int c = 0; c < (slots + 9) / 10; ++c) {
      channels.push_back(Channel(server.port(), c));
      stubs.push_back(pb::WorkerQueue::NewStub(channels.back()));
      // Connected before the load starts, as long-running workers are.
      if (!channels.back()->WaitForConnected(absl::ToChronoTime(absl::Now() + absl::Seconds(30)))) {
        std::fprintf(stderr, "channel %d did not connect\n", c);
      }
    }
    std::vector<std::thread> threads;
    for (int s = 0; s < slots; ++s) {
      threads.emplace_back([&, s] { SlotLoop(stubs[s / 10].get(), s, shared); });
    }
    threads.emplace_back([&] { UserLoop(user.get(), runs, shared); });

    absl::SleepFor(absl::Seconds(config.warmup));
    shared.lease.Clear();
    shared.get_run.Clear();
    shared.list_runs.Clear();
    const int64_t samples0 = shared.samples.load(), tasks0 = shared.tasks.load();
    const double cpu0 = server.CpuSeconds(), self0 = SelfCpuSeconds();
    const absl::Time t0 = absl::Now();
    absl::SleepFor(absl::Seconds(config.seconds));
    const double wall = absl::ToDoubleSeconds(absl::Now() - t0);
    const double cpu = server.CpuSeconds() - cpu0;
    const double self = SelfCpuSeconds() - self0;
    const int64_t samples = shared.samples.load() - samples0;
    const int64_t tasks = shared.tasks.load() - tasks0;
    std::printf(
        "| %4d | %9.0f | %7.1f | %6.1f | %7.1f | %7.1f | %7.1f | %8.1f | %8.1f | %5.2f | %6.0f "
        "| %5.2f | %lld |\n",
        slots, samples / wall, tasks / wall, shared.lease.Quantile(0.5),
        shared.lease.Quantile(0.99), shared.get_run.Quantile(0.5), shared.get_run.Quantile(0.99),
        shared.list_runs.Quantile(0.5), shared.list_runs.Quantile(0.99), cpu / wall,
        server.PeakRssMib(), self / wall, static_cast<long long>(shared.errors.load()));
    std::fflush(stdout);
    {
      absl::MutexLock lock(&shared.mu);
      for (const auto& [kind, n] : shared.kinds) {
        std::fprintf(stderr, "  %d slots: %lld x %s\n", slots, static_cast<long long>(n),
                     kind.c_str());
      }
    }
    shared.stop = true;
    for (std::thread& t : threads) t.join();
  }
  std::filesystem::remove_all(dir);
}

std::string DefaultServerBin() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return (self.parent_path().parent_path() / "server" / "tapsim-server").string();
}

}  // namespace
}  // namespace tapsim

int main(int argc, char** argv) {
  tapsim::Config config;
  config.server_bin = tapsim::DefaultServerBin();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--slots") {
      config.slots.clear();
      for (absl::string_view k : absl::StrSplit(value, ',')) {
        int n = 0;
        if (!absl::SimpleAtoi(k, &n) || n < 1) return 2;
        config.slots.push_back(n);
      }
    } else if (flag == "--seconds") {
      if (!absl::SimpleAtod(value, &config.seconds)) return 2;
    } else if (flag == "--server-bin") {
      config.server_bin = value;
    } else {
      std::fprintf(stderr, "usage: %s [--slots 10,100,500] [--seconds 20] [--server-bin FILE]\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf(
      "| slots | samples/s | tasks/s | lease p50 ms | lease p99 ms | GetRun p50 ms | GetRun p99 "
      "ms | ListRuns p50 ms | ListRuns p99 ms | server CPU (cores) | server peak RSS MiB | "
      "slots' CPU (cores) | errors |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int slots : config.slots) tapsim::RunOne(config, slots);
  return 0;
}
