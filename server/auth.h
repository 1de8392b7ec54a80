// Who may do what on a tapsim server: identities (tokens), roles and the
// role x method policy that both faces (gRPC and REST) apply before they
// call the core.
//
// A token reads "tapsim_<id>_<secret>": the id finds its row in the store
// (server/store/token_store.h), which keeps only the SHA-256 of the secret;
// the hashes are compared in constant time. `tapsim-server token create`
// prints a token once; nothing can show it again.
//
//   viewer     reads: runs, results, packings, watches, metrics, reports
//   submitter  a viewer that also submits, and cancels and retries its own runs
//   admin      everything, anyone's runs included
//   worker     the WorkerQueue service only, and no user call
//
// A missing or unknown token is UNAUTHENTICATED; a known one without the
// right is PERMISSION_DENIED.
#ifndef TAPSIM_SERVER_AUTH_H_
#define TAPSIM_SERVER_AUTH_H_

#include <cstdint>
#include <string>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "server/store/token_store.h"
#include "util/constant_time.h"

namespace tapsim::server {

enum class Role { kViewer = 1, kSubmitter = 2, kAdmin = 3, kWorker = 4 };

// "viewer", "submitter", "admin", "worker".
absl::string_view RoleName(Role role);
absl::StatusOr<Role> ParseRole(absl::string_view name);

struct Principal {
  std::string user;
  Role role = Role::kViewer;
};

// Every call of the API, whichever face it comes through.
enum class Method {
  kSubmitSweep,
  kGetRun,
  kListRuns,
  kWatchRun,
  kCancelRun,
  kRetryRun,
  kGetResults,
  kGetPacking,
  kLeaseTask,
  kTaskStream,
  kCompleteTask,
  kFailTask,
  kMetrics,
  // GET /reports/...: the reports of `tapsim reproduce` (--reports-dir).
  kGetReport,
};
absl::string_view MethodName(Method method);

// OK if `who`'s role may call `method` at all; PERMISSION_DENIED naming the
// role and the method otherwise.
absl::Status Authorize(const Principal& who, Method method);
// For a call on one run (cancel, retry): OK for an admin or the run's owner;
// PERMISSION_DENIED otherwise. REQUIRES: Authorize(who, method) is OK.
absl::Status AuthorizeOwner(const Principal& who, absl::string_view owner,
                            absl::string_view run_name);

// A user name: 1 to 64 bytes of letters, digits and . _ @ -.
absl::Status CheckUserName(absl::string_view user);

// "tapsim_<id>_<secret>" and back; ParseToken refuses anything else with
// UNAUTHENTICATED (it never echoes the token).
std::string FormatToken(int64_t id, absl::string_view secret);
absl::StatusOr<std::pair<int64_t, std::string>> ParseToken(absl::string_view token);
// Whether `a` equals `b`, in time that depends on their lengths only (in
// util/, so that the store can compare lease secrets with it too).
using ::tapsim::ConstantTimeEquals;
// 32 bytes from the kernel's random source, as 64 hex digits.
absl::StatusOr<std::string> RandomHex(int bytes = 32);

// Makes a token for `user` in `role`: stores its hash and returns the token
// (to be shown once).
absl::StatusOr<std::string> CreateToken(store::TokenStore& tokens, absl::string_view user,
                                        Role role, absl::Time now);

// Turns an `authorization` value ("Bearer <token>") into the caller.
// Thread-safe.
class Authenticator {
 public:
  // Tokens looked up in `tokens` (not owned; outlives this).
  explicit Authenticator(store::TokenStore* tokens) : tokens_(tokens) {}
  // No tokens needed (tapsim-server --no-auth): every caller is an admin
  // named "anonymous".
  static Authenticator Disabled() { return Authenticator(nullptr); }

  Authenticator(const Authenticator&) = delete;
  Authenticator& operator=(const Authenticator&) = delete;
  Authenticator(Authenticator&& other) : tokens_(other.tokens_) {}

  bool enabled() const { return tokens_ != nullptr; }

  // UNAUTHENTICATED for a missing, malformed, unknown or revoked token.
  absl::StatusOr<Principal> Authenticate(absl::string_view authorization) const
      ABSL_LOCKS_EXCLUDED(mu_);

  // A token that lives in this process only (the embedded server of `tapsim
  // run` gives its CLI one): never stored, gone with the process.
  absl::StatusOr<std::string> AddProcessToken(const Principal& who) ABSL_LOCKS_EXCLUDED(mu_);

 private:
  store::TokenStore* tokens_;
  mutable absl::Mutex mu_;
  absl::flat_hash_map<std::string, Principal> process_tokens_ ABSL_GUARDED_BY(mu_);
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_AUTH_H_
