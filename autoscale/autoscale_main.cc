// tapsim-autoscale: elastic workers on Slurm. Beside a tapsim server, it
// watches the queue the way any client does (a token of role viewer) and
// submits the project's job script (deploy/slurm/tapsim-worker.sbatch) with
// sbatch when tasks wait with no free slot, up to --slurm-max-jobs jobs of
// its name at once. The workers exit by themselves when idle
// (--exit-when-idle in the script), so it never cancels a job; a task a
// preempted job handed back waits QUEUED and is picked up by the next job it
// submits, without a person.
//
//   TAPSIM_SERVER=tapsim.lab.example:7070 tapsim-autoscale --token-file viewer.token
//       --job-script /usr/local/share/tapsim/slurm/tapsim-worker.sbatch
//       --slurm-max-jobs 8 --sbatch-arg=--cpus-per-task=16 --slots-per-job 16
//
// Every job's workers name themselves slurm-<job id>-<node>-<rank>, so each
// lease in `tapsim status RUN` shows the Slurm job holding it; each submit
// is logged with its job id. SIGTERM/SIGINT: exit 0 (jobs keep running).
// Bad flags exit 2.
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "autoscale/policy.h"
#include "autoscale/queue_probe.h"
#include "autoscale/slurm.h"
#include "grpcpp/create_channel.h"
#include "util/duration.h"
#include "wire/credentials.h"

namespace {

namespace v1 = ::tapsim::v1;
using tapsim::autoscale::ScaleInput;

void LogLine(absl::string_view line) {
  absl::FPrintF(stderr, "%s tapsim-autoscale: %s\n",
                absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone()),
                line);
}

struct Flags {
  std::string server;
  std::string token_file, tls_ca = tapsim::wire::DefaultTlsCa();
  std::string job_script, job_name = "tapsim-worker";
  std::vector<std::string> sbatch_args;
  std::string poll = "15s";
  absl::Duration poll_every;
  tapsim::autoscale::ScalePolicy policy;
  bool once = false;
  tapsim::wire::ClientCredentials creds;
};

std::optional<int> Parse(int argc, char** argv, Flags& f) {
  const char* env = std::getenv("TAPSIM_SERVER");
  f.server = env != nullptr && env[0] != '\0' ? env : "127.0.0.1:7070";
  CLI::App app(
      "tapsim-autoscale: submits Slurm jobs of tapsim workers (the project's job script) while\n"
      "tasks wait with no free worker slot, up to --slurm-max-jobs; idle workers exit by\n"
      "themselves. Talks to the server with a token like any client (role viewer is enough).",
      "tapsim-autoscale");
  app.add_option("--server", f.server,
                 "the tapsim server (default $TAPSIM_SERVER, then 127.0.0.1:7070)")
      ->type_name("HOST:PORT");
  app.add_option("--token-file", f.token_file,
                 "a file whose first line is a token (viewer or above); default $TAPSIM_TOKEN")
      ->type_name("FILE");
  app.add_option("--tls-ca", f.tls_ca, "PEM CA of the server's certificate (default $TAPSIM_TLS_CA)")
      ->type_name("FILE");
  app.add_option("--job-script", f.job_script,
                 "the Slurm job script to submit (deploy/slurm/tapsim-worker.sbatch, installed "
                 "under share/tapsim/slurm/)")
      ->required()
      ->type_name("FILE");
  app.add_option("--job-name", f.job_name,
                 "the jobs' --job-name; jobs of this name and user count against the cap "
                 "(default tapsim-worker)")
      ->type_name("NAME");
  app.add_option("--sbatch-arg", f.sbatch_args,
                 "an argument for sbatch before the script, repeatable: "
                 "--sbatch-arg=--cpus-per-task=16 --sbatch-arg=--partition=long")
      ->type_name("ARG")
      ->allow_extra_args(false);
  app.add_option("--slurm-max-jobs", f.policy.max_jobs,
                 "jobs of --job-name pending or running at once, at most (default 4)")
      ->type_name("N")
      ->check(CLI::Range(1, 100000));
  app.add_option("--slots-per-job", f.policy.slots_per_job,
                 "worker slots one job brings (its --cpus-per-task x tasks; default 1): how "
                 "many waiting tasks one job is for")
      ->type_name("N")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--max-submit-per-poll", f.policy.max_submit_per_poll,
                 "jobs submitted per poll, at most (default 4)")
      ->type_name("N")
      ->check(CLI::Range(1, 1000));
  app.add_option("--poll", f.poll, "time between looks at the queue, e.g. 15s (default), 1m")
      ->type_name("DURATION");
  app.add_flag("--once", f.once, "look twice, --poll apart, submit what is due, and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    absl::FPrintF(stderr, "tapsim-autoscale: %s\nRun 'tapsim-autoscale --help' for the options.\n",
                  e.what());
    return 2;
  }
  absl::StatusOr<absl::Duration> poll = tapsim::ParseDuration(f.poll);
  if (!poll.ok() || *poll < absl::Seconds(1)) {
    absl::FPrintF(stderr, "tapsim-autoscale: --poll: %s\n",
                  poll.ok() ? "must be at least 1s" : std::string(poll.status().message()));
    return 2;
  }
  f.poll_every = *poll;
  absl::StatusOr<tapsim::wire::ClientCredentials> creds =
      tapsim::wire::LoadClientCredentials(f.token_file, f.tls_ca);
  if (!creds.ok()) {
    absl::FPrintF(stderr, "tapsim-autoscale: %s\n", creds.status().message());
    return 2;
  }
  f.creds = *std::move(creds);
  return std::nullopt;
}

// One look at the queue and the jobs; submits what the policy says. Returns
// whether tasks were waiting (for the next look's `queued_last_poll`).
bool Poll(const Flags& f, v1::TapSim::Stub& stub, const tapsim::autoscale::Slurm& slurm,
          bool queued_last_poll, bool& reported_error) {
  absl::StatusOr<tapsim::autoscale::QueueCount> queue =
      tapsim::autoscale::CountQueue(stub, f.creds, absl::Seconds(20));
  absl::StatusOr<tapsim::autoscale::SlurmJobs> jobs =
      queue.ok() ? slurm.CountJobs() : absl::StatusOr<tapsim::autoscale::SlurmJobs>();
  if (!queue.ok() || !jobs.ok()) {
    if (!reported_error) {
      LogLine(absl::StrCat(!queue.ok() ? "cannot read the queue: " : "cannot run squeue: ",
                           (!queue.ok() ? queue.status() : jobs.status()).ToString(),
                           "; retrying every poll"));
    }
    reported_error = true;
    return false;
  }
  if (reported_error) LogLine("the queue and squeue answer again");
  reported_error = false;
  const ScaleInput in{.queued_tasks = queue->queued_tasks,
                      .queued_last_poll = queued_last_poll,
                      .jobs_pending = jobs->pending,
                      .jobs_active = jobs->active};
  const int submit = tapsim::autoscale::JobsToSubmit(f.policy, in);
  for (int i = 0; i < submit; ++i) {
    absl::StatusOr<std::string> id = slurm.Submit();
    if (!id.ok()) {
      LogLine(absl::StrCat("sbatch failed: ", id.status().ToString()));
      break;
    }
    LogLine(absl::StrFormat(
        "submitted Slurm job %s (%d tasks waiting, %d leased; %d of our jobs were active, %d "
        "pending); its workers show as slurm-%s-<node>-<rank> in `tapsim status`",
        *id, queue->queued_tasks, queue->leased_tasks, jobs->active, jobs->pending, *id));
  }
  return queue->queued_tasks > 0;
}

}  // namespace

int main(int argc, char** argv) {
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);

  Flags flags;
  if (std::optional<int> exit = Parse(argc, argv, flags)) return *exit;
  auto channel = grpc::CreateChannel(flags.server, tapsim::wire::ChannelCredentialsFor(flags.creds));
  auto stub = v1::TapSim::NewStub(channel);
  const tapsim::autoscale::Slurm slurm(flags.job_name, flags.job_script, flags.sbatch_args);

  absl::Notification stopping;
  std::thread waiter([&stop, &stopping] {
    int sig = 0;
    sigwait(&stop, &sig);
    stopping.Notify();
  });
  waiter.detach();

  LogLine(absl::StrFormat("server %s, job script %s, at most %d jobs named %s, polling every %s",
                          flags.server, flags.job_script, flags.policy.max_jobs, flags.job_name,
                          tapsim::FormatDurationShort(flags.poll_every)));
  bool queued = false, reported_error = false;
  for (int looks = 0;; ++looks) {
    queued = Poll(flags, *stub, slurm, queued, reported_error);
    if (flags.once && looks == 1) break;
    if (stopping.WaitForNotificationWithTimeout(flags.poll_every)) break;
  }
  LogLine("stopping (jobs already submitted keep running)");
  return 0;
}
