#include "client/commands/embedded_server.h"

#include <algorithm>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"

namespace tapsim::client {

int EmbeddedWorkerCount(int workers) {
  return workers > 0 ? workers
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

absl::StatusOr<EmbeddedServer> StartEmbeddedServer(const std::string& db, int workers) {
  server::ServerOptions options;
  options.db_path = db;
  options.listen = "";  // in-process only: nothing listens on the network
  options.embedded_workers = workers;
  absl::StatusOr<std::unique_ptr<server::TapsimServer>> started =
      server::TapsimServer::Start(options);
  if (!started.ok()) return started.status();
  EmbeddedServer e;
  e.server = *std::move(started);
  e.stub = tapsim::v1::TapSim::NewStub(e.server->InProcessChannel());
  e.call.server = absl::StrCat("the embedded server on ", db);
  // In-process: the CLI is the server's own user.
  absl::StatusOr<std::string> token = e.server->LocalUserToken(DefaultOwner());
  if (!token.ok()) {
    e.server->Shutdown();
    return token.status();
  }
  e.call.creds.token = *token;
  return e;
}

}  // namespace tapsim::client
