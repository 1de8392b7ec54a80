#include "client/rpc.h"

#include <pwd.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/channel_arguments.h"
#include "util/format.h"
#include "util/text.h"

namespace tapsim::client {
namespace {

std::string LoginName() {
  const char* user = std::getenv("USER");
  if (user != nullptr && *user != '\0') return user;
  if (const passwd* pw = getpwuid(getuid()); pw != nullptr && pw->pw_name != nullptr) {
    return pw->pw_name;
  }
  return "unknown";
}

std::string HostName() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0 || host[0] == '\0') return "unknown";
  return host;
}

std::unique_ptr<grpc::ClientContext> NewContext(const CallOptions& call) {
  auto context = std::make_unique<grpc::ClientContext>();
  wire::AddToken(call.creds, *context);
  context->AddMetadata(kOwnerMetadataKey, call.owner.empty() ? DefaultOwner() : call.owner);
  return context;
}

}  // namespace

std::string DefaultServer() {
  const char* env = std::getenv("TAPSIM_SERVER");
  return env != nullptr && *env != '\0' ? env : kDefaultServer;
}

std::string OwnerName(absl::string_view login, absl::string_view host) {
  std::string name = absl::StrCat(login, "@", host);
  for (char& c : name) {
    const bool ok = absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' ||
                    c == '@' || c == '-';
    if (!ok) c = '_';
  }
  if (name.size() > 64) name.resize(64);
  return name;
}

std::string DefaultOwner() {
  static const std::string* const kOwner = new std::string(OwnerName(LoginName(), HostName()));
  return *kOwner;
}

std::shared_ptr<grpc::Channel> MakeChannel(const CallOptions& call) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxReceiveMessageBytes);
  return grpc::CreateCustomChannel(call.server, wire::ChannelCredentialsFor(call.creds), args);
}

std::unique_ptr<grpc::ClientContext> NewCallContext(const CallOptions& call) {
  auto context = NewContext(call);
  const auto timeout = std::chrono::duration_cast<std::chrono::system_clock::duration>(
      std::chrono::duration<double>(call.timeout_seconds));
  context->set_deadline(std::chrono::system_clock::now() + timeout);
  return context;
}

std::unique_ptr<grpc::ClientContext> NewStreamContext(const CallOptions& call) {
  return NewContext(call);
}

absl::StatusOr<std::string> RunName(absl::string_view run) {
  absl::string_view id = absl::StripAsciiWhitespace(run);
  absl::ConsumePrefix(&id, "runs/");
  if (id.empty() || absl::StrContains(id, '/') || absl::StrContains(id, ' ')) {
    return absl::InvalidArgumentError(
        absl::StrCat("RUN: '", run, "' is not a run; give runs/N or N (tapsim list shows them)"));
  }
  return absl::StrCat("runs/", id);
}

int ExitCode(const absl::Status& status) {
  if (status.ok()) return 0;
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

std::string ErrorMessage(const absl::Status& status, const CallOptions& call) {
  switch (status.code()) {
    case absl::StatusCode::kUnavailable:
      // The server answered: it is its database that cannot be written now
      // (locked by another process); server/store/sqlite_db.cc names it first.
      if (absl::StartsWith(status.message(), "database ")) {
        return absl::StrCat("the server at ", call.server,
                            " cannot write its database now, so nothing was changed: ",
                            TerminalSafe(status.message()));
      }
      return absl::StrCat("the server at ", call.server, " is not reachable (",
                          TerminalSafe(status.message()),
                          "). Start one with `tapsim-server --db FILE`, or point --server "
                          "(or $TAPSIM_SERVER) at a running one.");
    case absl::StatusCode::kDeadlineExceeded:
      return absl::StrCat("the server at ", call.server, " did not answer within ",
                          ShortestDouble(call.timeout_seconds),
                          " s (--timeout): ", TerminalSafe(status.message()));
    default:
      return TerminalSafe(status.message(), /*keep_newlines=*/true);
  }
}

int ReportError(absl::string_view command, const absl::Status& status, const CallOptions& call) {
  absl::FPrintF(stderr, "tapsim %s: %s\n", command, ErrorMessage(status, call));
  return ExitCode(status);
}

int ReportBadInput(absl::string_view command, absl::string_view message) {
  absl::FPrintF(stderr, "tapsim %s: %s\n", command, message);
  return 2;
}

absl::Status CheckFormat(absl::string_view format) {
  if (format == "table" || format == "csv" || format == "json") return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("--format: '", format, "' is not one of table, csv, json"));
}

absl::Status CheckCallOptions(const CallOptions& call) {
  if (call.server.empty() || !absl::StrContains(call.server, ':')) {
    return absl::InvalidArgumentError(
        absl::StrCat("--server: '", call.server, "' is not HOST:PORT"));
  }
  if (!(call.timeout_seconds > 0) || !std::isfinite(call.timeout_seconds) ||
      call.timeout_seconds > 86400 * 365) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--timeout: ", ShortestDouble(call.timeout_seconds), " is not a number of seconds > 0"));
  }
  return absl::OkStatus();
}

}  // namespace tapsim::client
