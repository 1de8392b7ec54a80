// What tapsim-server refuses to start with: a network listener without
// TLS, and --no-auth anywhere but on loopback. A lab server that any host can
// reach must check tokens and encrypt them on the wire; an unauthenticated
// one may serve this host's own users only.
#ifndef TAPSIM_SERVER_HOST_LISTEN_POLICY_H_
#define TAPSIM_SERVER_HOST_LISTEN_POLICY_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "server/host/server.h"

namespace tapsim::server {

// Whether HOST:PORT (or an empty address: in-process only) listens on this
// host's loopback alone: 127.0.0.0/8, localhost, [::1]. ":8080" counts as
// 127.0.0.1 (the REST face's rule).
bool IsLoopbackAddress(absl::string_view address);

// INVALID_ARGUMENT naming the flag for options tapsim-server must not run
// with: --no-auth (require_tokens false) with a listen address beyond
// loopback; or such an address without --tls-cert unless `insecure_listen`.
absl::Status CheckListenPolicy(const ServerOptions& options, bool insecure_listen);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_HOST_LISTEN_POLICY_H_
