// How many tasks wait for a lease on a tapsim server, asked the way any
// client asks (TapSim.ListRuns, then each unfinished run's snapshot from
// TapSim.WatchRun), with a token of role viewer or above.
#ifndef TAPSIM_AUTOSCALE_QUEUE_PROBE_H_
#define TAPSIM_AUTOSCALE_QUEUE_PROBE_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"
#include "wire/credentials.h"

namespace tapsim::autoscale {

struct QueueCount {
  int64_t queued_tasks = 0;  // Task.State QUEUED, over every QUEUED or RUNNING run
  int64_t leased_tasks = 0;  // Task.State LEASED
  int runs = 0;              // unfinished runs looked at
};

// Counts over at most `max_runs` unfinished runs (the newest first); each
// call has `deadline`. The server's error as it is (UNAVAILABLE, ...).
absl::StatusOr<QueueCount> CountQueue(tapsim::v1::TapSim::StubInterface& stub,
                                      const wire::ClientCredentials& creds,
                                      absl::Duration deadline, int max_runs = 500);

}  // namespace tapsim::autoscale

#endif  // TAPSIM_AUTOSCALE_QUEUE_PROBE_H_
