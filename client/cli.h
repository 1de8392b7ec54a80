// The `tapsim` command line: parses argv with CLI11 and dispatches to the
// commands. The only translation unit that includes CLI11 (slow to compile).
#ifndef TAPSIM_CLIENT_CLI_H_
#define TAPSIM_CLIENT_CLI_H_

namespace tapsim::client {

// Returns the process exit status: 0 done, 1 failure, 2 bad input.
int Main(int argc, char** argv);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_CLI_H_
