// What every client command shares when it talks to a TapSim server: the
// channel, the per-call context (deadline and owner metadata), run names, and
// how a failed call becomes a message and an exit status.
//
// The command functions take a `tapsim::v1::TapSim::StubInterface&`, so the
// same code runs over a TCP channel (`tapsim submit --server HOST:PORT`), an
// embedded server's in-process channel (`tapsim run`) or a test's fake:
//
//   CallOptions call{.server = "127.0.0.1:7070", .timeout_seconds = 10};
//   auto stub = tapsim::v1::TapSim::NewStub(MakeChannel(call.server));
//   std::unique_ptr<grpc::ClientContext> ctx = NewCallContext(call);
//   grpc::Status st = stub->GetRun(ctx.get(), request, &run);
//   if (!st.ok()) return ReportError("status", wire::FromGrpcStatus(st), call);
#ifndef TAPSIM_CLIENT_RPC_H_
#define TAPSIM_CLIENT_RPC_H_

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "wire/credentials.h"

namespace tapsim::client {

// The metadata key a caller names itself with (tapsim.proto).
inline constexpr char kOwnerMetadataKey[] = "tapsim-owner";
// Used when --server is not given and $TAPSIM_SERVER is unset or empty.
inline constexpr char kDefaultServer[] = "127.0.0.1:7070";
// Exit status after Ctrl-C (128 + SIGINT, as shells report it).
inline constexpr int kExitInterrupted = 130;

struct CallOptions {
  // HOST:PORT of the server; used to make the channel and in messages.
  std::string server = kDefaultServer;
  // Deadline of each unary call, in seconds (> 0). Streams have none.
  double timeout_seconds = 30;
  // Sent as "tapsim-owner" on every call; empty: DefaultOwner(). Servers
  // that check tokens ignore it: a run's owner is the token's user.
  std::string owner;
  // --token-file and --tls-ca as given (empty: $TAPSIM_TOKEN, and
  // plaintext), and what they hold once the command line is parsed.
  std::string token_file;
  std::string tls_ca = wire::DefaultTlsCa();
  wire::ClientCredentials creds;
};

// $TAPSIM_SERVER if set and not empty, else kDefaultServer.
std::string DefaultServer();
// "$USER@hostname" (the login name from the password database when $USER is
// unset; "unknown" for a part that cannot be found), made a user name the
// server accepts: characters other than letters, digits and . _ @ - become
// '_', and it is cut to 64 bytes. `tapsim run` names its embedded server's
// local user so, and a long or odd host name must not stop it.
std::string DefaultOwner();
// The same from given parts (exposed for tests).
std::string OwnerName(absl::string_view login, absl::string_view host);

// The largest response the CLI accepts (gRPC's default is 4 MiB; a packing
// of a large bed is bigger). The server takes up to 64 MiB from workers.
inline constexpr int kMaxReceiveMessageBytes = 64 << 20;

// A channel to `call.server` (HOST:PORT), TLS when call.creds has a CA,
// that accepts responses of up to kMaxReceiveMessageBytes. Never fails:
// connection errors surface as UNAVAILABLE on the first call.
std::shared_ptr<grpc::Channel> MakeChannel(const CallOptions& call);

// A context for one unary call: its deadline `timeout_seconds` from now, the
// token (if any) and the owner metadata.
std::unique_ptr<grpc::ClientContext> NewCallContext(const CallOptions& call);
// A context for a server stream (WatchRun): token and owner, no deadline.
std::unique_ptr<grpc::ClientContext> NewStreamContext(const CallOptions& call);

// "runs/7" or "7" -> "runs/7". INVALID_ARGUMENT for an empty id or one with
// more path segments ("runs/7/tasks/0", "jobs/7").
absl::StatusOr<std::string> RunName(absl::string_view run);

// The CLI's exit status for a call's outcome: 0 OK, 2 INVALID_ARGUMENT (bad
// input), 1 anything else.
int ExitCode(const absl::Status& status);
// What to tell the user about a failed call. UNAVAILABLE says that the server
// at `call.server` is not reachable and how to start one; DEADLINE_EXCEEDED
// names the --timeout; other codes are the server's message.
std::string ErrorMessage(const absl::Status& status, const CallOptions& call);
// Prints "tapsim COMMAND: <ErrorMessage>" on stderr and returns ExitCode().
int ReportError(absl::string_view command, const absl::Status& status, const CallOptions& call);
// Prints "tapsim COMMAND: <message>" on stderr and returns 2 (bad input).
int ReportBadInput(absl::string_view command, absl::string_view message);

// INVALID_ARGUMENT unless `format` is one of table, csv, json.
absl::Status CheckFormat(absl::string_view format);
// INVALID_ARGUMENT unless the server address and timeout are usable.
absl::Status CheckCallOptions(const CallOptions& call);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_RPC_H_
