// `tapsim watch RUN`: follows a run live until it ends.
//
//   $ tapsim watch 12          # on a terminal: per-point bars, rates, ETA, workers,
//                              # heartbeats, and the phi table filling in
//   $ tapsim watch 12 2> log   # elsewhere: a line per change, progress every 5 s
//
// Exit status: 0 when the run SUCCEEDED, 1 when it FAILED or was CANCELLED
// (the error is printed), 130 on Ctrl-C (the run goes on; `tapsim cancel`
// stops it). A stream that breaks (UNAVAILABLE; also CANCELLED, ABORTED,
// INTERNAL, UNKNOWN or DEADLINE_EXCEEDED not caused by us, as a restarting
// server gives) is resumed with after_seq, so no event is missed; refusals
// (NOT_FOUND, PERMISSION_DENIED, ...) end the watch, and so does a server
// that cannot be reached at the start.
#ifndef TAPSIM_CLIENT_COMMANDS_WATCH_H_
#define TAPSIM_CLIENT_COMMANDS_WATCH_H_

#include <atomic>
#include <cstdio>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

struct WatchViewOptions {
  CallOptions call;    // owner metadata; the stream itself has no deadline
  FILE* out = stderr;  // where the view goes
  bool tty = false;    // true: a frame redrawn in place; false: plain log lines
  bool quiet = false;  // show nothing (the function still watches)
  int columns = 100;   // terminal size for the frame; rows 0: unlimited
  int rows = 0;
  // false: the final frame leaves out the table of points (the caller
  // prints the results table itself, so it appears once).
  bool points_when_final = true;
  // Polled every few tens of ms; once true the watch stops with CANCELLED
  // (the run itself is not cancelled). May be null.
  const std::atomic<bool>* interrupted = nullptr;
  absl::Duration redraw_interval = absl::Milliseconds(250);  // frames at most this often
  absl::Duration log_interval = absl::Seconds(5);            // plain progress lines
  // Reconnection after the stream breaks (see above, or an end without a
  // final state): waits from initial_backoff doubling to max_backoff; gives
  // up after give_up_after without an event.
  absl::Duration initial_backoff = absl::Milliseconds(250);
  absl::Duration max_backoff = absl::Seconds(8);
  absl::Duration give_up_after = absl::Minutes(10);
};

// Watches `run_name` ("runs/N") from a snapshot to its final state,
// rendering the view to options.out, and returns the final Run (whatever
// its state). Errors: the server's status (NOT_FOUND, ...); UNAVAILABLE when
// the server cannot be reached at the start; the last error after
// give_up_after of failed reconnections; CANCELLED when interrupted.
// Thread-safe; starts one helper thread for the time of the call.
absl::StatusOr<tapsim::v1::Run> WatchUntilDone(tapsim::v1::TapSim::StubInterface& stub,
                                               const std::string& run_name,
                                               const WatchViewOptions& options);

// The view for this process's terminal: a frame redrawn on stderr if it is a
// terminal (else on stdout if that is one), sized to it; else plain lines on
// stderr.
WatchViewOptions TerminalWatchView(const CallOptions& call, bool quiet);

// 0 SUCCEEDED, 1 FAILED or CANCELLED (with a message on stderr).
int FinalRunExitCode(const tapsim::v1::Run& run, absl::string_view command);

struct WatchOptions {
  std::string run;
  CallOptions call;
  bool quiet = false;
};

// Installs a SIGINT/SIGTERM handler for the watch, picks the view (a
// terminal on stderr, else on stdout; else plain lines on stderr).
int WatchCommand(const WatchOptions& options);
int WatchCommand(const WatchOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_WATCH_H_
