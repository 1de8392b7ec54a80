// `tapsim status RUN`: one run in detail, and each of its tasks when the
// server can give a snapshot (state, taps, rate, worker, heartbeat age).
//
//   $ tapsim status 12
//   runs/12: RUNNING
//     spec      model C, 300 disks, ...
//     ...
//     task    points  state  taps  taps/s  worker  heartbeat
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
  std::string format = "table";  // json: the Run; csv: its row as in `tapsim list`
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
