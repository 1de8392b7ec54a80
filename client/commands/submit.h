// `tapsim submit`: queues a sweep on a server and prints its run id.
//
//   $ tapsim submit --preset paper-C2 --particles 300 --label "C2 small" --tag survey
//   new run runs/12: model C, 300 disks, ..., QUEUED
//   runs/12
//
// The run id is always the last line of stdout (`tail -n 1`), so scripts can
// chain `tapsim watch "$(tapsim submit ... | tail -n 1)"`.
#ifndef TAPSIM_CLIENT_COMMANDS_SUBMIT_H_
#define TAPSIM_CLIENT_COMMANDS_SUBMIT_H_

#include <string>

#include "absl/status/statusor.h"
#include "client/rpc.h"
#include "client/spec_options.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

struct SubmitOptions {
  SpecFlags spec;
  CallOptions call;
  bool force = false;      // a new run even if an identical spec has one
  std::string request_id;  // optional idempotency key, up to 128 characters
  std::string format = "table";
};

// One SubmitSweep call (with a deadline). The error is the server's status
// (INVALID_ARGUMENT names the field), or UNAVAILABLE/DEADLINE_EXCEEDED.
absl::StatusOr<tapsim::v1::SubmitSweepResponse> SubmitSpec(tapsim::v1::TapSim::StubInterface& stub,
                                                           const tapsim::v1::SweepSpec& spec,
                                                           const CallOptions& call, bool force,
                                                           std::string request_id);

// "new run runs/12: <spec>, QUEUED" or "existing run runs/12 (...)".
std::string DescribeSubmitted(const tapsim::v1::SubmitSweepResponse& response);

// Builds the spec from the flags, submits it, prints. Returns the exit status.
int SubmitCommand(const SubmitOptions& options);
// The same over a given stub (tests, embedded servers).
int SubmitCommand(const SubmitOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_SUBMIT_H_
