// The one place where domain errors (absl::Status) become transport errors:
// gRPC status codes for the gRPC services and HTTP statuses for the REST
// face. Both faces carry the same message; handlers never pick codes
// themselves.
//
// Abseil's codes are numbered as google.rpc.Code, so the gRPC mapping is the
// identity; the HTTP mapping follows google.rpc.Code's documented HTTP
// equivalents (the ones Google's API guidelines and grpc-gateway use).
#ifndef TAPSIM_WIRE_STATUS_MAPPING_H_
#define TAPSIM_WIRE_STATUS_MAPPING_H_

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace tapsim::wire {

grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

// 200 for OK; the table in the .cc (e.g. 400 INVALID_ARGUMENT and
// FAILED_PRECONDITION, 404 NOT_FOUND, 409 ABORTED, 503 UNAVAILABLE).
int HttpStatusCode(absl::StatusCode code);

}  // namespace tapsim::wire

#endif  // TAPSIM_WIRE_STATUS_MAPPING_H_
