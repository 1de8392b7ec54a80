// The standard gRPC health check (grpc.health.v1.Health/Check) of a server,
// for tests: what a load balancer or `grpc_health_probe` would see. Debian's
// gRPC ships no generated client for it, so the one-field request and reply
// are written and read by hand.
#ifndef TAPSIM_TESTS_TESTING_HEALTH_CHECK_H_
#define TAPSIM_TESTS_TESTING_HEALTH_CHECK_H_

#include <string>

namespace tapsim::testing {

// "SERVING", "NOT_SERVING", "UNKNOWN", "SERVICE_UNKNOWN", or "error: <code>
// <message>" when the call fails, for the overall health (service "") of the
// server at `address` (HOST:PORT). Waits at most 5 s.
std::string HealthStatus(const std::string& address);

}  // namespace tapsim::testing

#endif  // TAPSIM_TESTS_TESTING_HEALTH_CHECK_H_
