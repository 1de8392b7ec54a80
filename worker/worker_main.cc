// tapsim-worker: leases tasks from a tapsim server and runs them.
//
//   tapsim-worker --server 10.0.0.5:7070 --slots 8
//
// SIGTERM, SIGINT or SIGUSR1 (Slurm's warning before the wall time, e.g.
// `#SBATCH --signal=USR1@60`): stop leasing, checkpoint and release the
// running tasks (each stops at the end of its current tap), exit 0. A second
// signal exits at once (status 1); the server requeues those tasks when their
// leases expire. Bad flags exit 2.
//
// Elastic use (deploy/slurm/tapsim-worker.sbatch): --exit-when-idle 10m stops
// the worker (exit 0) once no slot has had a task for 10 minutes;
// --give-up-after 15m stops it (exit 3) once the server has been unreachable
// (or refused its token) for 15 minutes with no task running, so a job never
// holds its cores for nothing.
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <tuple>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "util/duration.h"
#include "worker/worker.h"
#include "wire/credentials.h"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitGaveUp = 3;

constexpr char kDescription[] =
    "tapsim-worker: runs the tasks of tapsim sweeps. Each slot leases one task (an intensity\n"
    "point, or a whole annealing walk) from the server, runs the model, and streams its samples,\n"
    "heartbeats and checkpoints back. Start as many workers on as many hosts as you like.\n"
    "SIGTERM/SIGINT/SIGUSR1 (Slurm preemption, or its warning before the wall time): running\n"
    "tasks stop after their current tap, are checkpointed and given back to the queue (another\n"
    "worker resumes them bit-identically; a task given back never counts as a failure); then\n"
    "the worker exits 0. A second signal exits at once (status 1).\n"
    "Events are logged to stderr, one line each, with a UTC timestamp.";

void LogLine(absl::string_view line) {
  const std::string text =
      absl::StrCat(absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone()),
                   " tapsim-worker: ", line, "\n");
  std::fputs(text.c_str(), stderr);  // one call per line: lines from threads do not mix
}

struct Flags {
  std::string server;
  int slots = 1;
  std::string id;
  double checkpoint_every = 60;
  double max_backoff = 10;
  bool quiet = false;
  std::string exit_when_idle, give_up_after;  // durations, "" = never
  absl::Duration idle_limit, give_up_limit;
  std::string token_file;
  std::string tls_ca = tapsim::wire::DefaultTlsCa();
  tapsim::wire::ClientCredentials creds;
};

// Parses the command line; returns an exit status if the program should stop.
std::optional<int> Parse(int argc, char** argv, Flags& f) {
  const char* env = std::getenv("TAPSIM_SERVER");
  f.server = env != nullptr && env[0] != '\0' ? env : "127.0.0.1:7070";
  f.slots = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App app(kDescription, "tapsim-worker");
  app.add_option("--server", f.server,
                 "the tapsim server's worker endpoint (default: $TAPSIM_SERVER, then "
                 "127.0.0.1:7070)")
      ->type_name("HOST:PORT");
  app.add_option("--slots", f.slots, "tasks run at once, 1 to 4096 (default: one per core)")
      ->type_name("K");
  app.add_option("--id", f.id,
                 "worker name shown in the server's leases (default: HOSTNAME:PID); slot i "
                 "leases as NAME/i")
      ->type_name("NAME");
  app.add_option("--checkpoint-every", f.checkpoint_every,
                 "wall seconds between checkpoints of a running task, > 0 (default 60)")
      ->type_name("SECONDS");
  app.add_option("--max-backoff", f.max_backoff,
                 "longest wait, in seconds, between attempts to reach an unreachable server "
                 "(waits double from 0.1 s up to this, with jitter); also caps the channel's "
                 "reconnect backoff, so a restarted server is found within it (default 10)")
      ->type_name("SECONDS");
  app.add_option("--token-file", f.token_file,
                 "a file whose first line is this worker's token (role worker, from "
                 "`tapsim-server token create`); default: the token in $TAPSIM_TOKEN")
      ->type_name("FILE");
  app.add_option("--tls-ca", f.tls_ca,
                 "PEM CA that signed the server's certificate: connect over TLS (default "
                 "$TAPSIM_TLS_CA; none: plaintext)")
      ->type_name("FILE");
  app.add_option("--exit-when-idle", f.exit_when_idle,
                 "stop (exit 0) once no slot has run a task for this long, e.g. 30s, 10m, 2h "
                 "(default: never); for workers started on demand, such as Slurm jobs")
      ->type_name("DURATION");
  app.add_option("--give-up-after", f.give_up_after,
                 "stop (exit 3) once the server has been unreachable (or refusing this "
                 "worker's token) for this long with no task running, e.g. 15m (default: retry "
                 "forever)")
      ->type_name("DURATION");
  app.add_flag("--quiet,-q", f.quiet, "log nothing but startup errors");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    absl::FPrintF(stderr, "tapsim-worker: %s\nRun 'tapsim-worker --help' for the options.\n",
                  what.empty() ? "bad command line" : what);
    return kExitBadInput;
  }
  std::string error;
  if (f.server.empty()) error = "--server: must be HOST:PORT";
  if (f.slots < 1 || f.slots > 4096) error = "--slots: must be between 1 and 4096";
  if (!(f.checkpoint_every > 0) || f.checkpoint_every > 1e7) {
    error = "--checkpoint-every: must be a number of seconds > 0";
  }
  if (!(f.max_backoff >= 0.1) || f.max_backoff > 3600) {
    error = "--max-backoff: must be between 0.1 and 3600 seconds";
  }
  for (auto [flag, text, out] : {std::tuple{"--exit-when-idle", &f.exit_when_idle, &f.idle_limit},
                                  std::tuple{"--give-up-after", &f.give_up_after,
                                             &f.give_up_limit}}) {
    if (!error.empty() || text->empty()) continue;
    absl::StatusOr<absl::Duration> d = tapsim::ParseDuration(*text);
    if (d.ok() && *d <= absl::ZeroDuration()) {
      d = absl::InvalidArgumentError("must be longer than 0s");
    }
    if (d.ok()) {
      *out = *d;
    } else {
      error = absl::StrCat(flag, ": ", d.status().message());
    }
  }
  if (error.empty()) {
    absl::StatusOr<tapsim::wire::ClientCredentials> creds =
        tapsim::wire::LoadClientCredentials(f.token_file, f.tls_ca);
    if (creds.ok()) {
      f.creds = *std::move(creds);
    } else {
      error = std::string(creds.status().message());
    }
  }
  if (!error.empty()) {
    absl::FPrintF(stderr, "tapsim-worker: %s\n", error);
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  // Block the signals first, before any thread exists, so every thread
  // inherits the mask and only the sigwait thread below ever sees them; a
  // signal that comes while the flags are read waits for it.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  Flags flags;
  if (std::optional<int> exit = Parse(argc, argv, flags)) return *exit;

  tapsim::worker::WorkerOptions options;
  options.worker_id = flags.id;
  options.slots = flags.slots;
  options.checkpoint_interval = absl::Seconds(flags.checkpoint_every);
  options.max_backoff = absl::Seconds(flags.max_backoff);
  options.exit_when_idle = flags.idle_limit;
  options.give_up_after = flags.give_up_limit;
  if (!flags.quiet) options.log = LogLine;
  options.token = flags.creds.token;
  tapsim::worker::Worker worker(
      tapsim::worker::MakeWorkerChannel(flags.server, flags.creds.ca_pem, options.max_backoff),
      options);

  std::thread waiter([&worker, signals, quiet = flags.quiet] {
    int signal = 0;
    sigwait(&signals, &signal);
    if (!quiet) LogLine(absl::StrCat(strsignal(signal), ": releasing the running tasks"));
    worker.Shutdown();
    sigwait(&signals, &signal);
    if (!quiet) LogLine(absl::StrCat(strsignal(signal), " again: exiting now"));
    std::_Exit(1);
  });
  waiter.detach();  // after Wait() it only waits for a second signal

  if (!flags.quiet) {
    LogLine(absl::StrFormat("%s, %d slot%s, server %s, %s", worker.id(), flags.slots,
                            flags.slots == 1 ? "" : "s", flags.server,
                            tapsim::worker::WorkerCodeVersion()));
  }
  worker.Start();
  worker.Wait();
  const tapsim::worker::Worker::Stats s = worker.stats();
  if (!flags.quiet) {
    LogLine(absl::StrFormat(
        "exiting: %d tasks completed, %d released, %d failed, %d cancelled, %d abandoned",
        s.tasks_completed, s.tasks_released, s.tasks_failed, s.tasks_cancelled, s.tasks_abandoned));
  }
  if (worker.stop_reason() == tapsim::worker::Worker::StopReason::kGaveUp) {
    // Said even with --quiet: the job's log must show why it ended.
    LogLine(absl::StrFormat("gave up: the server was unreachable or refused the token for %s "
                            "(--give-up-after); is %s its worker address, and the token a "
                            "worker's?",
                            tapsim::FormatDurationShort(flags.give_up_limit), flags.server));
    return kExitGaveUp;
  }
  return 0;
}
