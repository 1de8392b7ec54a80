#include "wire/credentials.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "util/status_macros.h"

namespace tapsim::wire {
namespace {

constexpr size_t kMaxFileBytes = 1 << 20;

absl::StatusOr<std::string> ReadSmallFile(absl::string_view option, absl::string_view path) {
  std::ifstream in{std::string(path), std::ios::binary};
  if (!in) return absl::InvalidArgumentError(absl::StrCat(option, ": cannot read '", path, "'"));
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  if (s.size() > kMaxFileBytes) {
    return absl::InvalidArgumentError(absl::StrCat(option, ": '", path, "' is larger than 1 MiB"));
  }
  return s;
}

absl::Status CheckToken(absl::string_view where, absl::string_view token) {
  if (token.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": the token is empty"));
  for (char c : token) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u >= 0x7F) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": a token is one word of printable ASCII"));
    }
  }
  return absl::OkStatus();
}

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? "" : v;
}

}  // namespace

std::string DefaultTlsCa() { return Env("TAPSIM_TLS_CA"); }

absl::StatusOr<ClientCredentials> LoadClientCredentials(absl::string_view token_file,
                                                        absl::string_view tls_ca_file) {
  ClientCredentials creds;
  if (!token_file.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(std::string text, ReadSmallFile("--token-file", token_file));
    absl::string_view first = text;
    first = first.substr(0, first.find('\n'));
    creds.token = std::string(absl::StripAsciiWhitespace(first));
    TAPSIM_RETURN_IF_ERROR(CheckToken(absl::StrCat("--token-file '", token_file, "'"), creds.token));
  } else if (std::string env = Env("TAPSIM_TOKEN"); !env.empty()) {
    creds.token = std::string(absl::StripAsciiWhitespace(env));
    TAPSIM_RETURN_IF_ERROR(CheckToken("$TAPSIM_TOKEN", creds.token));
  }
  if (!tls_ca_file.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(creds.ca_pem, ReadSmallFile("--tls-ca", tls_ca_file));
    if (creds.ca_pem.find("-----BEGIN CERTIFICATE-----") == std::string::npos) {
      return absl::InvalidArgumentError(
          absl::StrCat("--tls-ca: '", tls_ca_file, "' holds no PEM certificate"));
    }
  }
  return creds;
}

std::shared_ptr<grpc::ChannelCredentials> ChannelCredentialsFor(const ClientCredentials& creds) {
  if (creds.ca_pem.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = creds.ca_pem;
  return grpc::SslCredentials(ssl);
}

void AddToken(const ClientCredentials& creds, grpc::ClientContext& context) {
  if (!creds.token.empty()) {
    context.AddMetadata(kAuthorizationMetadataKey, absl::StrCat("Bearer ", creds.token));
  }
}

}  // namespace tapsim::wire
