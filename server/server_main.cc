// tapsim-server: the tapsim service on one SQLite database file.
//
//   tapsim-server --db lab.db --listen 127.0.0.1:7070 --embedded-workers 2
//
// SIGTERM or SIGINT: a graceful stop (health NOT_SERVING, no more leases,
// embedded workers release their tasks, in-flight calls finish), exit 0.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "server/server.h"

namespace {

void LogLine(absl::string_view line) {
  absl::FPrintF(stderr, "%s tapsim-server: %s\n",
                absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", absl::Now(), absl::UTCTimeZone()), line);
}

int Main(int argc, char** argv) {
  tapsim::server::ServerOptions opt;
  std::string port_file;
  double lease_ttl_s = 20, checkpoint_s = 60;
  bool quiet = false;
  CLI::App app(
      "tapsim-server: queues tapping sweeps in a SQLite database and serves them to workers\n"
      "(gRPC services tapsim.v1.TapSim and tapsim.v1.WorkerQueue, plus grpc.health.v1 and\n"
      "server reflection, so grpcurl works). Only this process opens the database.\n"
      "Example: tapsim-server --db lab.db --listen 127.0.0.1:7070 --embedded-workers 2",
      "tapsim-server");
  app.add_option("--db", opt.db_path, "SQLite database file, created if missing (default tapsim.db)")
      ->type_name("FILE");
  app.add_option("--listen", opt.listen,
                 "HOST:PORT to serve on (default 127.0.0.1:7070, loopback only; port 0: the OS "
                 "picks, see --port-file). Use 0.0.0.0:PORT to serve other hosts.")
      ->type_name("HOST:PORT");
  app.add_option("--embedded-workers", opt.embedded_workers,
                 "run N worker slots inside this process (default 0: workers connect with "
                 "tapsim-worker)")
      ->type_name("N")
      ->check(CLI::Range(0, 4096));
  app.add_option("--lease-ttl", lease_ttl_s,
                 "seconds a task lease lives without a heartbeat before the task is requeued "
                 "(default 20)")
      ->type_name("SECONDS")
      ->check(CLI::Range(2.0, 3600.0));
  app.add_option("--checkpoint-every", checkpoint_s,
                 "embedded workers: seconds between checkpoints of a running task (default 60)")
      ->type_name("SECONDS")
      ->check(CLI::Range(1.0, 86400.0));
  app.add_option("--port-file", port_file,
                 "write the port listened on to FILE once serving (for scripts and tests)")
      ->type_name("FILE");
  app.add_flag("--quiet,-q", quiet, "log only errors");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    absl::FPrintF(stderr, "tapsim-server: %s\nRun 'tapsim-server --help' for the options.\n",
                  e.what());
    return 2;
  }
  opt.service.lease_ttl = absl::Seconds(lease_ttl_s);
  opt.worker.checkpoint_interval = absl::Seconds(checkpoint_s);
  if (!quiet) {
    opt.log = LogLine;
    opt.worker.log = [](absl::string_view line) { LogLine(absl::StrCat("worker ", line)); };
  }

  // Block the stop signals in every thread; one thread waits for them.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);

  auto server = tapsim::server::TapsimServer::Start(opt);
  if (!server.ok()) {
    absl::FPrintF(stderr, "tapsim-server: %s\n", server.status().message());
    return server.status().code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  if (!port_file.empty()) {
    const std::string tmp = port_file + ".tmp";
    std::ofstream(tmp) << (*server)->port() << "\n";
    std::rename(tmp.c_str(), port_file.c_str());  // appears whole
  }
  int sig = 0;
  sigwait(&stop, &sig);
  LogLine(absl::StrCat("received ", sig == SIGTERM ? "SIGTERM" : "SIGINT"));
  (*server)->Shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Main(argc, argv); }
