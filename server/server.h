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
#ifndef TAPSIM_SERVER_SERVER_H_
#define TAPSIM_SERVER_SERVER_H_

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "grpcpp/grpcpp.h"
#include "server/service_core.h"
#include "worker/worker.h"

namespace tapsim::server {

struct ServerOptions {
  std::string db_path = "tapsim.db";
  // HOST:PORT to listen on (port 0: the OS picks); empty: in-process only.
  std::string listen = "127.0.0.1:7070";
  int embedded_workers = 0;  // worker slots run inside this process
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
  // A channel to this server that needs no network.
  std::shared_ptr<grpc::Channel> InProcessChannel();
  ServiceCore& core() { return *core_; }

  // Graceful stop: health NOT_SERVING, no more leases, embedded workers
  // checkpoint and release their tasks, then in-flight calls get `grace` to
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
  std::unique_ptr<grpc::Service> tapsim_service_, worker_service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<worker::Worker> workers_;
  int port_ = 0;
  std::thread health_;
  absl::Notification stop_health_;
  absl::Mutex mu_;
  bool shut_down_ ABSL_GUARDED_BY(mu_) = false;
  bool serving_ = false;  // health thread only
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_SERVER_H_
