// The embedded server of `tapsim run` and `tapsim reproduce`: the whole
// service in this process on a local database file, with N worker slots and
// nothing listening on the network. The CLI talks to it over an in-process
// channel as its own local user (a token that lives as long as the process).
// Runs left unfinished in the file (an earlier Ctrl-C) are continued from
// their checkpoints as soon as it starts.
//
//   auto embedded = StartEmbeddedServer("tapsim.db", 2, "run");
//   SubmitSpec(*embedded->stub, spec, embedded->call, false, "");
//   embedded->server->Shutdown();  // workers checkpoint and hand tasks back
#ifndef TAPSIM_CLIENT_COMMANDS_EMBEDDED_SERVER_H_
#define TAPSIM_CLIENT_COMMANDS_EMBEDDED_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "server/host/server.h"

namespace tapsim::client {

struct EmbeddedServer {
  std::unique_ptr<server::TapsimServer> server;
  std::unique_ptr<tapsim::v1::TapSim::Stub> stub;  // over the in-process channel
  CallOptions call;  // server = "the embedded server on DB", with the local token
};

// `workers` slots (> 0) on `db`. The error is the server's (a database that
// cannot be opened, a newer schema).
absl::StatusOr<EmbeddedServer> StartEmbeddedServer(const std::string& db, int workers);

// One worker slot per core (at least one) for 0, else `workers`.
int EmbeddedWorkerCount(int workers);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_EMBEDDED_SERVER_H_
