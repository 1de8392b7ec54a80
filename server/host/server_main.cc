// tapsim-server: the tapsim service on one SQLite database file.
//
//   tapsim-server --db lab.db --listen 127.0.0.1:7070 --embedded-workers 2
//
//   tapsim-server token create --db lab.db --user ada --role submitter
//   tapsim-server backup --db lab.db --to lab-copy.db   # online, while a server runs
//
// Calls need a token (`token create`; clients send it with --token-file or
// $TAPSIM_TOKEN) unless --no-auth, which is refused unless every listen
// address is loopback. A listen address beyond loopback needs --tls-cert
// and --tls-key (or --insecure-listen).
//
// SIGTERM or SIGINT: a graceful stop (health NOT_SERVING, no more leases,
// every worker is asked to checkpoint and release its tasks and the server
// waits for that up to --drain-timeout, in-flight calls finish), exit 0.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "CLI/CLI.hpp"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "server/host/listen_policy.h"
#include "server/host/server.h"
#include "server/host/token_command.h"
#include "server/store/backup.h"
#include "util/duration.h"
#include "web/web_assets.h"

namespace {

void LogLine(absl::string_view line) {
  absl::FPrintF(stderr, "%s tapsim-server: %s\n",
                absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", absl::Now(), absl::UTCTimeZone()), line);
}

// "500M", "2G", "64K" or a plain number of bytes; -1 if unreadable.
int64_t ParseBytes(std::string text) {
  int64_t scale = 1;
  if (!text.empty()) {
    switch (text.back()) {
      case 'K': case 'k': scale = int64_t{1} << 10; break;
      case 'M': case 'm': scale = int64_t{1} << 20; break;
      case 'G': case 'g': scale = int64_t{1} << 30; break;
      case 'T': case 't': scale = int64_t{1} << 40; break;
      default: break;
    }
    if (scale != 1) text.pop_back();
  }
  int64_t n = 0;
  if (!absl::SimpleAtoi(text, &n) || n < 0 || n > (int64_t{1} << 50) / scale) return -1;
  return n * scale;
}

// What the command line says: the server's options and this binary's own.
struct Flags {
  tapsim::server::ServerOptions opt;
  std::string port_file, http_port_file, db_max_size = "64G";
  std::string backup_every = "24h";
  // `tapsim-server backup`: the copy to write.
  CLI::App* backup = nullptr;
  std::string backup_to;
  // --max-work, read as a double so that 1e11 is accepted.
  double max_work = static_cast<double>(tapsim::server::RunLimits().max_work);
  double lease_ttl_s = 20, checkpoint_s = 60, drain_s = 30;
  bool quiet = false;
  bool no_auth = false, insecure_listen = false;
  // `tapsim-server token ...`: which subcommand was given, and its options.
  tapsim::server::TokenCommandOptions tokens;
  CLI::App *token_create = nullptr, *token_list = nullptr, *token_revoke = nullptr;
};

// Tokens, TLS and who may listen where.
void AddSecurityOptions(CLI::App& app, Flags& f) {
  app.add_flag("--no-auth", f.no_auth,
               "serve without tokens: every caller is an admin named 'anonymous'. Refused "
               "unless every listen address is loopback; logs a warning");
  app.add_option("--tls-cert", f.opt.tls_cert_file,
                 "PEM certificate (chain) to serve gRPC and --http over TLS with")
      ->type_name("FILE");
  app.add_option("--tls-key", f.opt.tls_key_file, "the certificate's PEM private key (unencrypted)")
      ->type_name("FILE");
  app.add_option("--tls-client-ca", f.opt.tls_client_ca_file,
                 "require gRPC callers (workers, clients) to present a certificate signed by "
                 "this PEM CA")
      ->type_name("FILE");
  app.add_flag("--insecure-listen", f.insecure_listen,
               "allow a listen address beyond loopback without TLS (behind a TLS proxy)");
  app.add_flag("--reflection", f.opt.reflection,
               "serve gRPC server reflection (grpc.reflection.v1 and v1alpha), for grpcurl");
}

// tapsim-server token create|list|revoke: the admin's tools for tokens.
void AddTokenCommands(CLI::App& app, Flags& f) {
  CLI::App* token = app.add_subcommand(
      "token", "make, list and revoke access tokens in the database (run on the server's host)");
  token->require_subcommand(1);
  tapsim::server::TokenCommandOptions& t = f.tokens;
  f.token_create = token->add_subcommand(
      "create", "a new token for USER in ROLE, printed once on the last line (only its hash is "
                "kept). viewer: reads; submitter: reads, submits, cancels and retries its own "
                "runs; admin: everything; worker: the WorkerQueue service only");
  f.token_create->add_option("--db", t.db_path, "the server's database file")
      ->required()
      ->type_name("FILE");
  f.token_create->add_option("--user", t.user, "who the token names: letters, digits, . _ @ -")
      ->required()
      ->type_name("NAME");
  f.token_create->add_option("--role", t.role, "viewer, submitter, admin or worker")
      ->required()
      ->type_name("ROLE");
  f.token_list = token->add_subcommand("list", "every token: id, user, role, created, revoked");
  f.token_list->add_option("--db", t.db_path, "the server's database file")
      ->required()
      ->type_name("FILE");
  f.token_list->add_option("--format", t.format, "table (default), csv or json")
      ->type_name("FORMAT");
  f.token_revoke = token->add_subcommand("revoke", "refuse the token with this id from now on");
  f.token_revoke->add_option("--db", t.db_path, "the server's database file")
      ->required()
      ->type_name("FILE");
  f.token_revoke->add_option("ID", t.id, "the token's id (token list)")->required();
}

// tapsim-server backup --db FILE --to FILE: an online copy (store/backup.h).
void AddBackupCommand(CLI::App& app, Flags& f) {
  f.backup = app.add_subcommand(
      "backup", "copy the database consistently, also while a server writes it (SQLite's online "
                "backup); a restore is starting a server on the copy. Never copy the .db, -wal "
                "or -shm files by hand");
  f.backup->add_option("--db", f.opt.db_path, "the server's database file")
      ->required()
      ->type_name("FILE");
  f.backup->add_option("--to", f.backup_to, "the copy to write; must not exist")
      ->required()
      ->type_name("FILE");
}

int RunBackupCommand(const Flags& f) {
  const absl::Time start = absl::Now();
  if (absl::Status st = tapsim::store::BackupDatabase(f.opt.db_path, f.backup_to); !st.ok()) {
    absl::FPrintF(stderr, "tapsim-server backup: %s\n", st.message());
    return st.code() == absl::StatusCode::kAlreadyExists ||
                   st.code() == absl::StatusCode::kNotFound
               ? 2
               : 1;
  }
  absl::FPrintF(stderr, "tapsim-server backup: %s -> %s in %s (PRAGMA quick_check: ok)\n",
                f.opt.db_path, f.backup_to, absl::FormatDuration(absl::Now() - start));
  return 0;
}

// The exit status of a subcommand (token ..., backup), or nullopt if none was given.
std::optional<int> RunSubcommand(const Flags& f) {
  if (f.backup->parsed()) return RunBackupCommand(f);
  if (f.token_create->parsed()) return tapsim::server::TokenCreateCommand(f.tokens);
  if (f.token_list->parsed()) return tapsim::server::TokenListCommand(f.tokens);
  if (f.token_revoke->parsed()) return tapsim::server::TokenRevokeCommand(f.tokens);
  return std::nullopt;
}

// Where the server serves, and with how many embedded workers.
void AddServingOptions(CLI::App& app, Flags& f) {
  app.add_option("--db", f.opt.db_path,
                 "SQLite database file, created if missing (default tapsim.db)")
      ->type_name("FILE");
  app.add_option("--listen", f.opt.listen,
                 "HOST:PORT to serve on (default 127.0.0.1:7070, loopback only; port 0: the OS "
                 "picks, see --port-file). Use 0.0.0.0:PORT to serve other hosts.")
      ->type_name("HOST:PORT");
  app.add_option("--http", f.opt.http_listen,
                 "HOST:PORT to serve the REST/JSON API and the web dashboard on, e.g. "
                 "127.0.0.1:8080 (':8080' is 127.0.0.1 too; port 0: the OS picks, see "
                 "--http-port-file). Off unless given")
      ->type_name("HOST:PORT");
  app.add_option("--http-allowed-host", f.opt.http_allowed_hosts,
                 "a host name (or address) browsers and clients may use to reach --http, "
                 "besides its address (and localhost on loopback), e.g. the lab's DNS name or "
                 "a reverse proxy's; repeatable. Requests naming any other Host get 403 (a "
                 "defence against DNS rebinding)")
      ->type_name("NAME")
      ->allow_extra_args(false)
      ->check([](const std::string& name) -> std::string {
        if (name.empty() || name.size() > 253) return "must be a host name";
        for (char c : name) {
          if (!absl::ascii_isalnum(c) && c != '.' && c != '-' && c != ':' && c != '[' &&
              c != ']' && c != '_') {
            return "must be a host name or address (letters, digits, . - : [ ])";
          }
        }
        return "";
      });
  app.add_option("--reports-dir", f.opt.reports_dir,
                 "serve the reports of `tapsim reproduce` in DIR (one NAME/ folder each, with "
                 "its report.json) at /reports/ on --http, to viewers, and link runs to them on "
                 "the dashboard. Off unless given")
      ->type_name("DIR");
  app.add_option("--embedded-workers", f.opt.embedded_workers,
                 "run N worker slots inside this process (default 0: workers connect with "
                 "tapsim-worker)")
      ->type_name("N")
      ->check(CLI::Range(0, 4096));
}

// How leased tasks that fail or go silent are treated.
void AddLeaseOptions(CLI::App& app, Flags& f) {
  app.add_option("--lease-ttl", f.lease_ttl_s,
                 "seconds a task lease lives without a heartbeat before the task is requeued "
                 "(default 20)")
      ->type_name("SECONDS")
      ->check(CLI::Range(2.0, 3600.0));
  app.add_option("--max-attempts", f.opt.max_attempts,
                 "a task whose workers report a failure this many times is FAILED, and so is "
                 "its run (`tapsim retry RUN` requeues it); default 3. A task given back by a "
                 "worker that stops or is preempted (SIGTERM, SIGUSR1) or by this server's "
                 "drain never counts")
      ->type_name("N")
      ->check(CLI::Range(1, 1000));
  app.add_option("--max-lease-losses", f.opt.max_lease_losses,
                 "a task whose lease expires this many times in a row with no checkpoint "
                 "progress in between (its worker crashes or hangs at the same point each "
                 "time) is FAILED, and so is its run; a lease lost after progress starts the "
                 "count again. Default 10")
      ->type_name("N")
      ->check(CLI::Range(1, 1000));
  app.add_option("--max-leases-per-identity", f.opt.service.max_leases_per_identity,
                 "one worker identity (a worker token's user) holds at most N leased tasks at "
                 "once; a LeaseTask beyond them is refused with RESOURCE_EXHAUSTED and the "
                 "worker retries later (default 16; at least --embedded-workers). Give each "
                 "worker host its own token, or raise this for a token many hosts share")
      ->type_name("N")
      ->check(CLI::Range(1, 1000000));
}

// Stopping, the database's size, checkpoints, and what the binary writes.
void AddRunningOptions(CLI::App& app, Flags& f) {
  app.add_option("--drain-timeout", f.drain_s,
                 "on SIGTERM, seconds to wait for workers to checkpoint and give back their "
                 "tasks before stopping (default 30); tasks still leased then are requeued when "
                 "their leases expire")
      ->type_name("SECONDS")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--db-max-size", f.db_max_size,
                 "let the database file grow to at most this size, e.g. 500M or 20G (default "
                 "64G; 0: no limit but the disk's). Past it every write is refused with "
                 "RESOURCE_EXHAUSTED, as on a full disk, and health turns NOT_SERVING until "
                 "writes fit again; nothing already acknowledged is lost")
      ->type_name("BYTES");
  app.add_option("--checkpoint-every", f.checkpoint_s,
                 "embedded workers: seconds between checkpoints of a running task (default 60)")
      ->type_name("SECONDS")
      ->check(CLI::Range(1.0, 86400.0));
  app.add_option("--port-file", f.port_file,
                 "write the port listened on to FILE once serving (for scripts and tests)")
      ->type_name("FILE");
  app.add_option("--http-port-file", f.http_port_file,
                 "write the HTTP port listened on to FILE once serving (with --http)")
      ->type_name("FILE");
  app.add_flag("--quiet,-q", f.quiet, "log only errors");
  app.add_option("--backup-dir", f.opt.backup_dir,
                 "take an online backup of the database every --backup-every into DIR, as "
                 "<name>-<UTC time>.db, keeping the newest --backup-keep (default: none)")
      ->type_name("DIR");
  app.add_option("--backup-every", f.backup_every,
                 "time between backups, e.g. 6h, 1d (default 24h; with --backup-dir)")
      ->type_name("DURATION");
  app.add_option("--backup-keep", f.opt.backup_keep,
                 "backups kept in --backup-dir, the newest (default 7)")
      ->type_name("N")
      ->check(CLI::Range(1, 100000));
}

// How big a run may be, how many a user may queue, how many watches stay
// open: the admin's limits (server/run_limits.h, ServiceOptions).
void AddLimitOptions(CLI::App& app, Flags& f) {
  tapsim::server::RunLimits& l = f.opt.service.limits;
  const tapsim::server::RunLimits d;
  app.add_option("--max-points", l.max_points,
                 absl::StrCat("refuse a run of more than N intensity points (default ",
                              d.max_points, "; 0: no limit)"))
      ->type_name("N")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  app.add_option("--max-particles", l.max_particles,
                 absl::StrCat("refuse a run of more than N particles (default ", d.max_particles,
                              "; 0: up to the simulator's own ceiling of 1000000)"))
      ->type_name("N")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  app.add_option("--max-taps", l.max_taps,
                 absl::StrCat("refuse a run of more than N taps per point, equilibrate + "
                              "average (default ",
                              d.max_taps, "; 0: no limit)"))
      ->type_name("N")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  app.add_option("--max-work", f.max_work,
                 "refuse a run whose particles x taps per point x points exceeds N "
                 "particle-taps (default 1e11; the paper's largest run is 2.2e7; 0: no limit)")
      ->type_name("N")
      ->check(CLI::Range(0.0, 9e18));
  app.add_option("--max-queued-runs", f.opt.service.max_queued_runs,
                 absl::StrCat("refuse a user's submit (RESOURCE_EXHAUSTED, HTTP 429) while it has "
                              "N runs queued or running, admins included (default ",
                              tapsim::server::ServiceOptions().max_queued_runs, "; 0: no limit)"))
      ->type_name("N")
      ->check(CLI::Range(0, 1000000000));
  app.add_option("--max-sse-watches", f.opt.max_sse_watches,
                 absl::StrCat("REST watch streams (server-sent events) open at once; one more "
                              "gets 429 with Retry-After (default ",
                              f.opt.max_sse_watches,
                              "; the HTTP pool has 16 threads more for other calls)"))
      ->type_name("N")
      ->check(CLI::Range(1, 4096));
  app.add_option("--max-grpc-watches", f.opt.max_grpc_watches,
                 absl::StrCat("gRPC WatchRun streams open at once; one more gets "
                              "RESOURCE_EXHAUSTED (default ",
                              f.opt.max_grpc_watches, ")"))
      ->type_name("N")
      ->check(CLI::Range(1, 65536));
}

// The exit code when the command line asks for none of a server (--help) or
// is wrong; nullopt to go on.
std::optional<int> ParseFlags(int argc, char** argv, Flags& flags) {
  CLI::App app(
      "tapsim-server: queues tapping sweeps in a SQLite database and serves them to workers\n"
      "(gRPC services tapsim.v1.TapSim and tapsim.v1.WorkerQueue, plus grpc.health.v1 and,\n"
      "with --reflection, server reflection for grpcurl). Only this process opens the database.\n"
      "Every call needs a token (tapsim-server token create --help) unless --no-auth.\n"
      "Example: tapsim-server --db lab.db --listen 127.0.0.1:7070 --embedded-workers 2",
      "tapsim-server");
  AddServingOptions(app, flags);
  AddLeaseOptions(app, flags);
  AddRunningOptions(app, flags);
  AddLimitOptions(app, flags);
  AddSecurityOptions(app, flags);
  AddTokenCommands(app, flags);
  AddBackupCommand(app, flags);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    absl::FPrintF(stderr, "tapsim-server: %s\nRun 'tapsim-server --help' for the options.\n",
                  e.what());
    return 2;
  }
  return std::nullopt;
}

// The dashboard: index.html at /, every file at /static/<name>.
void AddWebFiles(tapsim::server::ServerOptions& opt) {
  for (const tapsim::web::EmbeddedFile& f : tapsim::web::Files()) {
    const absl::string_view data(f.data.data(), f.data.size());
    opt.web_files.push_back({"/static/" + std::string(f.path), std::string(f.content_type), data});
    if (f.path == "index.html") opt.web_files.push_back({"/", std::string(f.content_type), data});
  }
}

// Completes flags.opt from the other flags; false (after saying why) when
// one of them is unreadable.
bool FinishOptions(Flags& flags) {
  tapsim::server::ServerOptions& opt = flags.opt;
  absl::StatusOr<absl::Duration> every = tapsim::ParseDuration(flags.backup_every);
  if (!every.ok()) {
    absl::FPrintF(stderr, "tapsim-server: --backup-every: %s\n", every.status().message());
    return false;
  }
  opt.backup_every = *every;
  opt.db_max_bytes = ParseBytes(flags.db_max_size);
  if (opt.db_max_bytes < 0) {
    absl::FPrintF(stderr, "tapsim-server: --db-max-size: '%s' is not a size such as 500M or 2G\n",
                  flags.db_max_size);
    return false;
  }
  opt.service.limits.max_work = static_cast<int64_t>(flags.max_work);
  opt.require_tokens = !flags.no_auth;
  if (absl::Status st = tapsim::server::CheckListenPolicy(opt, flags.insecure_listen); !st.ok()) {
    absl::FPrintF(stderr, "tapsim-server: %s\n", st.message());
    return false;
  }
  if (!opt.reports_dir.empty() && opt.http_listen.empty()) {
    absl::FPrintF(stderr, "tapsim-server: --reports-dir serves reports over --http: give both\n");
    return false;
  }
  if (flags.no_auth) LogLine("warning: --no-auth: every caller is an admin; serving loopback only");
  AddWebFiles(opt);
  opt.drain_timeout = absl::Seconds(flags.drain_s);
  opt.service.lease_ttl = absl::Seconds(flags.lease_ttl_s);
  opt.worker.checkpoint_interval = absl::Seconds(flags.checkpoint_s);
  if (!flags.quiet) {
    opt.log = LogLine;
    opt.worker.log = [](absl::string_view line) { LogLine(absl::StrCat("worker ", line)); };
  }
  return true;
}

// Blocks the stop signals in every thread (call before any starts); one
// thread waits for them (WaitForStop).
sigset_t BlockStopSignals() {
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  return stop;
}

void WaitForStop(const sigset_t& stop) {
  int sig = 0;
  sigwait(&stop, &sig);
  LogLine(absl::StrCat("received ", sig == SIGTERM ? "SIGTERM" : "SIGINT"));
}

// Writes `port` to `file` (if given) so that the file appears whole.
void WritePortFile(const std::string& file, int port) {
  if (file.empty()) return;
  const std::string tmp = file + ".tmp";
  std::ofstream(tmp) << port << "\n";
  std::rename(tmp.c_str(), file.c_str());  // appears whole
}

int Main(int argc, char** argv) {
  Flags flags;
  if (std::optional<int> exit_code = ParseFlags(argc, argv, flags)) return *exit_code;
  if (std::optional<int> exit_code = RunSubcommand(flags)) return *exit_code;
  if (!FinishOptions(flags)) return 2;
  const sigset_t stop = BlockStopSignals();
  auto server = tapsim::server::TapsimServer::Start(flags.opt);
  if (!server.ok()) {
    absl::FPrintF(stderr, "tapsim-server: %s\n", server.status().message());
    return server.status().code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  WritePortFile(flags.port_file, (*server)->port());
  WritePortFile(flags.http_port_file, (*server)->http_port());
  WaitForStop(stop);
  (*server)->Shutdown();  // the drain: see the file comment
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Main(argc, argv); }
