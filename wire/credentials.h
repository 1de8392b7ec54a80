// What a client or a worker proves and checks when it connects: the access
// token it sends (`authorization: Bearer <token>` metadata; see
// server/auth.h) and the CA it trusts for the server's TLS certificate.
// The CLI and tapsim-worker take them the same way:
//
//   --token-file FILE   (else $TAPSIM_TOKEN, the token itself)
//   --tls-ca FILE       (else $TAPSIM_TLS_CA; PEM); none: plaintext
#ifndef TAPSIM_WIRE_CREDENTIALS_H_
#define TAPSIM_WIRE_CREDENTIALS_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "grpcpp/client_context.h"
#include "grpcpp/security/credentials.h"

namespace tapsim::wire {

inline constexpr char kAuthorizationMetadataKey[] = "authorization";

struct ClientCredentials {
  std::string token;   // empty: send none
  std::string ca_pem;  // empty: plaintext
};

// Reads --token-file (first line, whitespace trimmed) or $TAPSIM_TOKEN, and
// --tls-ca or $TAPSIM_TLS_CA. INVALID_ARGUMENT naming the option for a file
// that cannot be read, is empty, or holds a token with spaces or control
// characters; an empty path means "not given".
absl::StatusOr<ClientCredentials> LoadClientCredentials(absl::string_view token_file,
                                                        absl::string_view tls_ca_file);
// $TAPSIM_TLS_CA, or "" when unset.
std::string DefaultTlsCa();

// TLS channel credentials trusting `creds.ca_pem`, or insecure ones.
std::shared_ptr<grpc::ChannelCredentials> ChannelCredentialsFor(const ClientCredentials& creds);
// Adds the bearer token to a call's metadata (nothing if there is none).
void AddToken(const ClientCredentials& creds, grpc::ClientContext& context);

}  // namespace tapsim::wire

#endif  // TAPSIM_WIRE_CREDENTIALS_H_
