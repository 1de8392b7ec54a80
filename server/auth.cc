#include "server/auth.h"

#include <sys/random.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "util/sha256.h"
#include "util/status_macros.h"

namespace tapsim::server {
namespace {

constexpr absl::string_view kTokenPrefix = "tapsim_";
constexpr absl::string_view kBearer = "Bearer ";
constexpr size_t kMaxTokenBytes = 256;

// The roles each method allows; cancel and retry also check the owner.
bool Allows(Role role, Method method) {
  switch (method) {
    case Method::kGetRun:
    case Method::kListRuns:
    case Method::kWatchRun:
    case Method::kGetResults:
    case Method::kGetPacking:
    case Method::kMetrics:
    case Method::kGetReport:
      return role == Role::kViewer || role == Role::kSubmitter || role == Role::kAdmin;
    case Method::kSubmitSweep:
    case Method::kCancelRun:
    case Method::kRetryRun:
      return role == Role::kSubmitter || role == Role::kAdmin;
    case Method::kLeaseTask:
    case Method::kTaskStream:
    case Method::kCompleteTask:
    case Method::kFailTask:
      return role == Role::kWorker || role == Role::kAdmin;
  }
  return false;
}

absl::Status Unauthenticated(absl::string_view why) {
  return absl::UnauthenticatedError(
      absl::StrCat(why, ": send 'authorization: Bearer <token>' (a token from "
                        "`tapsim-server token create`; clients take --token-file or $TAPSIM_TOKEN)"));
}

}  // namespace

absl::string_view RoleName(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kSubmitter:
      return "submitter";
    case Role::kAdmin:
      return "admin";
    case Role::kWorker:
      return "worker";
  }
  return "unknown";
}

absl::StatusOr<Role> ParseRole(absl::string_view name) {
  for (Role r : {Role::kViewer, Role::kSubmitter, Role::kAdmin, Role::kWorker}) {
    if (name == RoleName(r)) return r;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("role: must be viewer, submitter, admin or worker, got '",
                   absl::CEscape(name.substr(0, 32)), "'"));
}

absl::string_view MethodName(Method method) {
  switch (method) {
    case Method::kSubmitSweep: return "SubmitSweep";
    case Method::kGetRun: return "GetRun";
    case Method::kListRuns: return "ListRuns";
    case Method::kWatchRun: return "WatchRun";
    case Method::kCancelRun: return "CancelRun";
    case Method::kRetryRun: return "RetryRun";
    case Method::kGetResults: return "GetResults";
    case Method::kGetPacking: return "GetPacking";
    case Method::kLeaseTask: return "LeaseTask";
    case Method::kTaskStream: return "TaskStream";
    case Method::kCompleteTask: return "CompleteTask";
    case Method::kFailTask: return "FailTask";
    case Method::kMetrics: return "Metrics";
    case Method::kGetReport: return "GetReport";
  }
  return "unknown";
}

absl::Status Authorize(const Principal& who, Method method) {
  if (Allows(who.role, method)) return absl::OkStatus();
  return absl::PermissionDeniedError(absl::StrCat("the ", RoleName(who.role), " role of user '",
                                                  who.user, "' may not call ",
                                                  MethodName(method)));
}

absl::Status AuthorizeOwner(const Principal& who, absl::string_view owner,
                            absl::string_view run_name) {
  if (who.role == Role::kAdmin || who.user == owner) return absl::OkStatus();
  return absl::PermissionDeniedError(absl::StrCat(
      run_name, " belongs to another user: only its owner or an admin may change it"));
}

absl::Status CheckUserName(absl::string_view user) {
  if (user.empty() || user.size() > 64) {
    return absl::InvalidArgumentError("user: 1 to 64 characters");
  }
  for (char c : user) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' &&
        c != '@' && c != '-') {
      return absl::InvalidArgumentError(
          "user: letters, digits and . _ @ - only (no spaces or other characters)");
    }
  }
  return absl::OkStatus();
}

std::string FormatToken(int64_t id, absl::string_view secret) {
  return absl::StrCat(kTokenPrefix, id, "_", secret);
}

absl::StatusOr<std::pair<int64_t, std::string>> ParseToken(absl::string_view token) {
  if (token.size() > kMaxTokenBytes || !absl::ConsumePrefix(&token, kTokenPrefix)) {
    return Unauthenticated("not a tapsim token");
  }
  const size_t sep = token.find('_');
  int64_t id = 0;
  if (sep == absl::string_view::npos || !absl::SimpleAtoi(token.substr(0, sep), &id) || id < 0 ||
      sep + 1 >= token.size()) {
    return Unauthenticated("not a tapsim token");
  }
  return std::make_pair(id, std::string(token.substr(sep + 1)));
}

absl::StatusOr<std::string> RandomHex(int bytes) {
  std::string raw(static_cast<size_t>(bytes), '\0');
  size_t got = 0;
  while (got < raw.size()) {
    const ssize_t n = getrandom(raw.data() + got, raw.size() - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::InternalError(absl::StrCat("getrandom: ", std::strerror(errno)));
    }
    got += static_cast<size_t>(n);
  }
  return absl::BytesToHexString(raw);
}

absl::StatusOr<std::string> CreateToken(store::TokenStore& tokens, absl::string_view user,
                                        Role role, absl::Time now) {
  TAPSIM_RETURN_IF_ERROR(CheckUserName(user));
  TAPSIM_ASSIGN_OR_RETURN(std::string secret, RandomHex());
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, tokens.CreateToken(user, static_cast<int>(role),
                                                         Sha256Hex(secret), now));
  return FormatToken(id, secret);
}

absl::StatusOr<Principal> Authenticator::Authenticate(absl::string_view authorization) const {
  if (!enabled()) return Principal{"anonymous", Role::kAdmin};
  if (authorization.empty()) return Unauthenticated("no token");
  if (!absl::ConsumePrefix(&authorization, kBearer)) {
    return Unauthenticated("the authorization is not 'Bearer <token>'");
  }
  authorization = absl::StripAsciiWhitespace(authorization);
  TAPSIM_ASSIGN_OR_RETURN(auto parsed, ParseToken(authorization));
  const std::string hash = Sha256Hex(parsed.second);
  if (parsed.first == 0) {
    absl::MutexLock lock(&mu_);
    auto it = process_tokens_.find(hash);
    if (it == process_tokens_.end()) return Unauthenticated("unknown token");
    return it->second;
  }
  absl::StatusOr<store::TokenRecord> row = tokens_->GetToken(parsed.first);
  if (absl::IsNotFound(row.status())) return Unauthenticated("unknown token");
  if (!row.ok()) return row.status();
  if (!ConstantTimeEquals(hash, row->secret_hash)) return Unauthenticated("unknown token");
  if (row->revoked) return Unauthenticated("the token was revoked");
  const int r = row->role;
  if (r < static_cast<int>(Role::kViewer) || r > static_cast<int>(Role::kWorker)) {
    return Unauthenticated("the token's role is not known to this server");
  }
  return Principal{row->user, static_cast<Role>(r)};
}

absl::StatusOr<std::string> Authenticator::AddProcessToken(const Principal& who) {
  TAPSIM_ASSIGN_OR_RETURN(std::string secret, RandomHex());
  absl::MutexLock lock(&mu_);
  process_tokens_[Sha256Hex(secret)] = who;
  return FormatToken(0, secret);
}

}  // namespace tapsim::server
