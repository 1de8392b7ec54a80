#include "server/host/listen_policy.h"

#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace tapsim::server {

bool IsLoopbackAddress(absl::string_view address) {
  if (address.empty()) return true;
  const size_t colon = address.rfind(':');
  absl::string_view host = colon == absl::string_view::npos ? address : address.substr(0, colon);
  if (host.empty()) return true;  // ":8080"
  if (host == "localhost" || host == "[::1]" || host == "::1") return true;
  return absl::StartsWith(host, "127.") && !absl::StrContains(host, "[");
}

absl::Status CheckListenPolicy(const ServerOptions& o, bool insecure_listen) {
  const bool tls = !o.tls_cert_file.empty();
  for (const auto& [flag, address] :
       {std::pair<absl::string_view, absl::string_view>{"--listen", o.listen},
        {"--http", o.http_listen}}) {
    if (IsLoopbackAddress(address)) continue;
    if (!o.require_tokens) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--no-auth: allowed only when every listen address is loopback, and ", flag, " ",
          address, " is not: give clients tokens (tapsim-server token create) instead"));
    }
    if (!tls && !insecure_listen) {
      return absl::InvalidArgumentError(absl::StrCat(
          flag, " ", address,
          ": a listen address beyond loopback needs TLS, or tokens cross the network in "
          "plaintext: give --tls-cert FILE --tls-key FILE (or --insecure-listen to serve "
          "plaintext anyway, behind a TLS proxy)"));
    }
  }
  return absl::OkStatus();
}

}  // namespace tapsim::server
