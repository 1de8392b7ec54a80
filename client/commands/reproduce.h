// `tapsim reproduce`: the paper's seven figures and every number it quotes,
// side by side with ours, from one command. Submits one sweep per model
// (reproduce_plan.h) to the embedded server on --db (as `tapsim run`) or to
// a lab server (--server), follows them all with one progress view, then
// fetches the results and writes the report (report/reproduce_writer.h)
// into --out.
//
//   tapsim reproduce --scale quick --out reproduce-quick
//   tapsim reproduce --scale reduced --server lab:7070 --token-file ~/.tapsim-token
//
// Resumable: the same command again reuses the finished runs (same spec
// hash) and continues the unfinished ones (an embedded server resumes them
// from their checkpoints); Ctrl-C exits 130 and leaves them to the next call.
#ifndef TAPSIM_CLIENT_COMMANDS_REPRODUCE_H_
#define TAPSIM_CLIENT_COMMANDS_REPRODUCE_H_

#include <string>

#include "client/rpc.h"

namespace tapsim::client {

struct ReproduceOptions {
  std::string scale = "reduced";  // quick | reduced | paper
  std::string out;                // the report's folder; empty: reproduce-SCALE
  std::string name;               // empty: the last part of `out`
  std::string seed;               // empty: 2008
  std::string only;               // "fig2,fig5"; empty: every figure
  std::string format = "table";   // the quoted-numbers table on stdout: table | csv | json
  bool quiet = false;             // no progress or messages on stderr
  // Where the sweeps run: a lab server (`remote`, with `call`), or the
  // embedded one on `db` with `workers` slots (0: one per core).
  bool remote = false;
  CallOptions call;
  std::string db = "tapsim.db";
  int workers = 0;
};

// Returns the exit status: 0 the report is written, 1 a run failed or the
// server failed, 2 bad input (nothing submitted), 130 interrupted (the runs
// are kept, to be continued by the same command).
int ReproduceCommand(const ReproduceOptions& options);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_REPRODUCE_H_
