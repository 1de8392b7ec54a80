#include "server/host/token_command.h"

#include <cstdio>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "server/auth.h"
#include "server/store/sqlite_store.h"
#include "util/format.h"

namespace tapsim::server {
namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

int Fail(absl::string_view command, const absl::Status& st) {
  absl::FPrintF(stderr, "tapsim-server token %s: %s\n", command, st.message());
  return st.code() == absl::StatusCode::kInvalidArgument ? kExitBadInput : kExitFailure;
}

absl::StatusOr<std::unique_ptr<store::SqliteStore>> OpenDb(const std::string& path) {
  if (path.empty()) return absl::InvalidArgumentError("--db: the server's database file is required");
  auto s = store::SqliteStore::Open(path);
  if (!s.ok()) {
    return absl::Status(s.status().code(), absl::StrCat("--db ", path, ": ", s.status().message()));
  }
  return s;
}

std::string Time(absl::Time t) { return absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", t, absl::UTCTimeZone()); }

std::string RoleOf(int role) {
  if (role < static_cast<int>(Role::kViewer) || role > static_cast<int>(Role::kWorker)) {
    return absl::StrCat("unknown(", role, ")");
  }
  return std::string(RoleName(static_cast<Role>(role)));
}

}  // namespace

int TokenCreateCommand(const TokenCommandOptions& o) {
  absl::StatusOr<Role> role = ParseRole(o.role);
  if (!role.ok()) return Fail("create", absl::InvalidArgumentError(absl::StrCat("--", role.status().message())));
  if (absl::Status st = CheckUserName(o.user); !st.ok()) {
    return Fail("create", absl::InvalidArgumentError(absl::StrCat("--", st.message())));
  }
  auto db = OpenDb(o.db_path);
  if (!db.ok()) return Fail("create", db.status());
  absl::StatusOr<std::string> token = CreateToken(**db, o.user, *role, absl::Now());
  if (!token.ok()) return Fail("create", token.status());
  absl::PrintF("token for user %s, role %s (shown only now: keep it in a file only you can read,\n"
               "and give it to clients with --token-file FILE or $TAPSIM_TOKEN):\n%s\n",
               o.user, RoleName(*role), *token);
  return 0;
}

int TokenListCommand(const TokenCommandOptions& o) {
  if (o.format != "table" && o.format != "csv" && o.format != "json") {
    return Fail("list", absl::InvalidArgumentError(
                            absl::StrCat("--format: '", o.format, "' is not one of table, csv, json")));
  }
  auto db = OpenDb(o.db_path);
  if (!db.ok()) return Fail("list", db.status());
  absl::StatusOr<std::vector<store::TokenRecord>> rows = (*db)->ListTokens();
  if (!rows.ok()) return Fail("list", rows.status());
  if (o.format == "csv") absl::PrintF("id,user,role,created,revoked\n");
  if (o.format == "table") absl::PrintF("%-5s %-24s %-10s %-21s %s\n", "id", "user", "role", "created", "revoked");
  if (o.format == "json") absl::PrintF("[");
  bool first = true;
  for (const store::TokenRecord& t : *rows) {
    const std::string revoked = t.revoked ? Time(*t.revoked) : "";
    if (o.format == "csv") {
      absl::PrintF("%d,%s,%s,%s,%s\n", t.id, t.user, RoleOf(t.role), Time(t.created), revoked);
    } else if (o.format == "table") {
      absl::PrintF("%-5d %-24s %-10s %-21s %s\n", t.id, t.user, RoleOf(t.role), Time(t.created),
                   revoked.empty() ? "-" : revoked);
    } else {
      absl::PrintF("%s\n  {\"id\": %d, \"user\": %s, \"role\": \"%s\", \"created\": \"%s\", "
                   "\"revoked\": %s}",
                   first ? "" : ",", t.id, JsonQuote(t.user), RoleOf(t.role), Time(t.created),
                   revoked.empty() ? "null" : JsonQuote(revoked));
    }
    first = false;
  }
  if (o.format == "json") absl::PrintF("%s]\n", first ? "" : "\n");
  return 0;
}

int TokenRevokeCommand(const TokenCommandOptions& o) {
  if (o.id < 1) return Fail("revoke", absl::InvalidArgumentError("ID: a token id from `token list`, >= 1"));
  auto db = OpenDb(o.db_path);
  if (!db.ok()) return Fail("revoke", db.status());
  if (absl::Status st = (*db)->RevokeToken(o.id, absl::Now()); !st.ok()) return Fail("revoke", st);
  absl::PrintF("token %d revoked: calls with it are refused from now on\n", o.id);
  return 0;
}

}  // namespace tapsim::server
