// `tapsim retry RUN`: requeues the failed and cancelled tasks of a FAILED or
// CANCELLED run (each resumes from its last checkpoint; tasks that succeeded
// are kept) and prints the run's new state. A run that is queued, running or
// has succeeded cannot be retried: the server's message, exit status 1.
//
//   $ tapsim retry runs/12
//   runs/12: RUNNING (120/400 taps done)
#ifndef TAPSIM_CLIENT_COMMANDS_RETRY_H_
#define TAPSIM_CLIENT_COMMANDS_RETRY_H_

#include <string>

#include "absl/status/statusor.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

struct RetryOptions {
  std::string run;
  CallOptions call;
  std::string format = "table";  // json: the Run; csv: its row as in `tapsim list`
};

// RetryRun, with a deadline: the run as it is after the requeue.
absl::StatusOr<tapsim::v1::Run> RetryRun(tapsim::v1::TapSim::StubInterface& stub,
                                         const std::string& name, const CallOptions& call);

int RetryCommand(const RetryOptions& options);
int RetryCommand(const RetryOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_RETRY_H_
