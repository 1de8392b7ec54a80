// TapsimServer: one running tapsim service: the SQLite store, the service
// core, the gRPC server (TapSim, WorkerQueue, the standard health service and
// reflection) and, in embedded mode, N workers in the same process speaking
// to it over an in-process channel. `tapsim-server` and `tapsim run` are thin
// mains over it.
//
//   ServerOptions opt;
//   opt.db_path = "tapsim.db";
//   opt.listen = "127.0.0.1:0";  // the OS picks the port: server->port()
//   opt.embedded_workers = 2;
//   TAPSIM_ASSIGN_OR_RETURN(auto server, TapsimServer::Start(opt));
//   ...
//   server->Shutdown();  // graceful: workers release their tasks first
#ifndef TAPSIM_SERVER_HOST_SERVER_H_
#define TAPSIM_SERVER_HOST_SERVER_H_

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "grpcpp/grpcpp.h"
#include "server/auth.h"
#include "server/host/backup_schedule.h"
#include "server/http/rest_server.h"
#include "server/metrics.h"
#include "server/service_core.h"
#include "worker/worker.h"

namespace tapsim::server {

struct ServerOptions {
  std::string db_path = "tapsim.db";
  // HOST:PORT to listen on (port 0: the OS picks); empty: in-process only.
  std::string listen = "127.0.0.1:7070";
  // HOST:PORT of the REST/JSON face and the dashboard (port 0: the OS picks;
  // an empty HOST is 127.0.0.1); empty: no HTTP.
  std::string http_listen;
  // Host names (or addresses) the REST face answers to besides its listen
  // address (and, listening on loopback, localhost): every other Host header
  // gets 403 (server/http/http_guard.h). tapsim-server --http-allowed-host.
  std::vector<std::string> http_allowed_hosts;
  // The dashboard's files, served by the REST face at / and /static/.
  std::vector<StaticFile> web_files;
  // The folder of `tapsim reproduce`'s reports, served at /reports/ by the
  // REST face (RestOptions::reports_dir); empty: not served.
  std::string reports_dir;
  int embedded_workers = 0;  // worker slots run inside this process
  // Limits of a task's failed attempts (store::SqliteStore::Options): failures
  // its workers report, and leases lost in a row without progress.
  int max_attempts = 3;
  int max_lease_losses = 10;
  // The database may grow to this many bytes (0: no limit but the disk's);
  // past it, writes fail as on a full disk (RESOURCE_EXHAUSTED).
  int64_t db_max_bytes = 0;
  // How long Shutdown() waits for remote workers to checkpoint and give back
  // the tasks they hold (each is asked at its next heartbeat) before it stops
  // serving; tasks still leased then are requeued when their leases expire.
  absl::Duration drain_timeout = absl::Seconds(30);
  // Whether every call needs a token (server/auth.h). tapsim-server turns
  // it off only with --no-auth on loopback; off, every caller is an
  // anonymous admin. Embedded workers and LocalUserToken's holder get tokens
  // that live in this process only, so they need nothing either way.
  bool require_tokens = true;
  // PEM files: serve gRPC (and the REST face) over TLS with this certificate
  // and key. With tls_client_ca too, gRPC callers must present a client
  // certificate signed by that CA. Empty: plaintext.
  std::string tls_cert_file, tls_key_file, tls_client_ca_file;
  // Serve gRPC server reflection (grpc.reflection.v1alpha and v1); off by
  // default.
  bool reflection = false;
  // Watch streams open at once, on each face: the REST face's server-sent
  // events (RestOptions::max_watch_streams) and gRPC WatchRun; one more is
  // refused with RESOURCE_EXHAUSTED (HTTP 429). 0: no cap.
  int max_sse_watches = 16;
  int max_grpc_watches = 64;
  // Online backups of the database every backup_every into backup_dir,
  // the newest backup_keep kept (backup_schedule.h); empty dir: none.
  std::string backup_dir;
  absl::Duration backup_every = absl::Hours(24);
  int backup_keep = 7;
  ServiceOptions service;
  worker::WorkerOptions worker;  // for the embedded workers (slots ignored)
  // One line per event (start, health changes, shutdown); may be empty.
  std::function<void(absl::string_view)> log;
};

class TapsimServer {
 public:
  // Opens (or creates, migrating) the database and starts serving.
  static absl::StatusOr<std::unique_ptr<TapsimServer>> Start(ServerOptions options);
  TapsimServer(const TapsimServer&) = delete;
  TapsimServer& operator=(const TapsimServer&) = delete;
  ~TapsimServer();  // Shutdown()

  // The TCP port listened on (0 when in-process only).
  int port() const { return port_; }
  // The REST face's port (0 without one).
  int http_port() const { return rest_ ? rest_->port() : 0; }
  // A channel to this server that needs no network.
  std::shared_ptr<grpc::Channel> InProcessChannel();
  // A token for `user`, with the admin role, valid in this process only
  // (`tapsim run` gives it to its own CLI calls): never stored.
  absl::StatusOr<std::string> LocalUserToken(absl::string_view user);
  ServiceCore& core() { return *core_; }
  Metrics& metrics() { return metrics_; }

  // Graceful stop: health NOT_SERVING, no more leases, every worker (embedded
  // or remote) is asked to checkpoint and release its tasks, and the server
  // waits up to drain_timeout for them; then in-flight calls get `grace` to
  // finish. Idempotent.
  void Shutdown(absl::Duration grace = absl::Seconds(5));

 private:
  TapsimServer() = default;
  void HealthLoop();
  void SetServing(bool serving);
  void Log(absl::string_view line) const {
    if (options_.log) options_.log(line);
  }

  ServerOptions options_;
  std::unique_ptr<ServiceCore> core_;
  // Tokens are looked up in the core's store (it outlives this).
  std::unique_ptr<Authenticator> auth_;
  std::unique_ptr<grpc::Service> tapsim_service_, worker_service_, reflection_v1_;
  std::unique_ptr<grpc::Server> server_;
  Metrics metrics_;
  std::unique_ptr<RestServer> rest_;
  std::unique_ptr<worker::Worker> workers_;
  std::unique_ptr<BackupSchedule> backups_;
  int port_ = 0;
  std::thread health_;
  absl::Notification stop_health_;
  absl::Mutex mu_;
  bool shut_down_ ABSL_GUARDED_BY(mu_) = false;
  bool serving_ = false;  // health thread only
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_HOST_SERVER_H_
