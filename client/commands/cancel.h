// `tapsim cancel RUN`: cancels a queued or running run (its workers are told
// within 2 s) and prints the run's new state. A run that has already finished
// cannot be cancelled: the server's message, exit status 1.
//
//   $ tapsim cancel runs/12
//   runs/12: CANCELLED
#ifndef TAPSIM_CLIENT_COMMANDS_CANCEL_H_
#define TAPSIM_CLIENT_COMMANDS_CANCEL_H_

#include <string>

#include "absl/status/statusor.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

struct CancelOptions {
  std::string run;
  CallOptions call;
  std::string format = "table";  // json: the Run; csv: its row as in `tapsim list`
};

// CancelRun, with a deadline: the run as it is after the cancellation.
absl::StatusOr<tapsim::v1::Run> CancelRun(tapsim::v1::TapSim::StubInterface& stub,
                                          const std::string& name, const CallOptions& call);

int CancelCommand(const CancelOptions& options);
int CancelCommand(const CancelOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_CANCEL_H_
