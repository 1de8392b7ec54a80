// `tapsim run`: runs a sweep here and now and prints its results.
#ifndef TAPSIM_CLIENT_COMMANDS_RUN_H_
#define TAPSIM_CLIENT_COMMANDS_RUN_H_

#include <string>

#include "client/spec_options.h"

namespace tapsim::client {

struct RunOptions {
  SpecFlags spec;
  int workers = 0;               // 0: one per core
  bool samples = false;          // per-tap rows instead of per-point summaries
  std::string format = "table";  // table | csv | json
  std::string out;     // write the formatted results here (the table still goes to stdout)
  std::string plot;    // .png or .svg
  bool quiet = false;  // no progress
};

// Returns the process exit status: 0 done, 1 failure, 2 bad input.
int RunCommand(const RunOptions& options);

// Exit statuses of every command (DESIGN.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_RUN_H_
