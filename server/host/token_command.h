// `tapsim-server token create|list|revoke`: the lab admin's tools for access
// tokens (server/auth.h), run on the server's host against its database.
// They open the database file directly (as the server does), so they work
// whether or not a server is running on it.
#ifndef TAPSIM_SERVER_HOST_TOKEN_COMMAND_H_
#define TAPSIM_SERVER_HOST_TOKEN_COMMAND_H_

#include <cstdint>
#include <string>

namespace tapsim::server {

struct TokenCommandOptions {
  std::string db_path;
  std::string user;    // create
  std::string role;    // create: viewer, submitter, admin or worker
  int64_t id = 0;      // revoke
  std::string format = "table";  // list: table, csv or json
};

// Each prints to stdout (a new token alone on its last line, shown once),
// errors to stderr; returns the exit status: 0 done, 1 failure, 2 bad input.
int TokenCreateCommand(const TokenCommandOptions& o);
int TokenListCommand(const TokenCommandOptions& o);
int TokenRevokeCommand(const TokenCommandOptions& o);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_HOST_TOKEN_COMMAND_H_
