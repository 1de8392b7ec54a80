// `tapsim run`: the whole service in one process. Starts an embedded server
// on a local database file with N worker slots, submits the sweep, watches it
// live, and prints its results; the run stays in the database.
//
//   tapsim run --preset paper-C2 --particles 300 --eps 0.1:3:0.3 --plot phi.png
//
// An identical spec already done in the database is not run again (its
// results are printed; --force runs it anew), and one left unfinished (an
// earlier Ctrl-C) is continued from its checkpoints.
#ifndef TAPSIM_CLIENT_COMMANDS_RUN_H_
#define TAPSIM_CLIENT_COMMANDS_RUN_H_

#include <string>

#include "client/spec_options.h"

namespace tapsim::client {

struct RunOptions {
  SpecFlags spec;
  int workers = 0;               // worker slots; 0: one per core
  std::string db = "tapsim.db";  // the database file; ":memory:" keeps nothing
  bool force = false;            // run even if an identical spec is done already
  bool samples = false;          // per-tap rows instead of per-point summaries
  std::string format = "table";  // table | csv | json
  std::string out;     // write the formatted results here (the table still goes to stdout)
  std::string plot;    // .png, .svg or .pdf
  std::string plot_size;  // "WxH" of the figure; empty: the default
  double plot_dpi = 96;   // its PNG resolution
  std::string packings;  // write each point's final packing as DIR/point-K.xyz; empty: none
  bool quiet = false;  // no progress or messages
};

// Returns the process exit status: 0 done, 1 failure, 2 bad input, 130
// interrupted (the run is kept, checkpointed, to be continued).
int RunCommand(const RunOptions& options);

// Exit statuses of every command (DESIGN.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_RUN_H_
