// `tapsim status RUN`: one run in detail, and each of its tasks when the
// server can give a snapshot (state, attempt number, taps, rate, worker,
// heartbeat age, and the last error of a task that has one). --format csv
// and json add each task's attempt and last error too (StatusCsv,
// StatusJson in client/output/run_format.h).
//
//   $ tapsim status 12
//   runs/12: RUNNING
//     spec      model C, 300 disks, ...
//     ...
//     task    points  state  attempt  taps  taps/s  worker  heartbeat
//               last error: ...
#ifndef TAPSIM_CLIENT_COMMANDS_STATUS_H_
#define TAPSIM_CLIENT_COMMANDS_STATUS_H_

#include <string>

#include "absl/status/statusor.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

struct StatusOptions {
  std::string run;  // "runs/N" or "N"
  CallOptions call;
  // json: the Run and its tasks; csv: its row as in `tapsim list`, then
  // task_attempts and task_errors.
  std::string format = "table";
};

// GetRun, with a deadline. `name` is "runs/N".
absl::StatusOr<tapsim::v1::Run> GetRun(tapsim::v1::TapSim::StubInterface& stub,
                                       const std::string& name, const CallOptions& call);
// The snapshot that opens a WatchRun stream (the stream is then cancelled);
// the whole exchange has the unary deadline. NOT_FOUND for an unknown run;
// UNKNOWN if the stream does not start with a snapshot.
absl::StatusOr<tapsim::v1::RunSnapshot> GetSnapshot(tapsim::v1::TapSim::StubInterface& stub,
                                                    const std::string& name,
                                                    const CallOptions& call);

int StatusCommand(const StatusOptions& options);
int StatusCommand(const StatusOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_STATUS_H_
