// The one place where domain errors (absl::Status) become transport errors:
// gRPC status codes for the gRPC services and HTTP statuses for the REST
// face. Both faces carry the same message; handlers never pick codes
// themselves.
//
// Abseil's codes are numbered as google.rpc.Code, so the gRPC mapping is the
// identity; the HTTP mapping follows google.rpc.Code's documented HTTP
// equivalents (the ones Google's API guidelines and grpc-gateway use).
//
// Error hygiene (issue 15): a client is told what it can act on, never the
// server's insides. INTERNAL, DATA_LOSS and UNKNOWN, and every error of the
// server's database (server/store/sqlite_db.cc names the file and the SQL
// statement), reach a client as a short message with a request id:
//
//   internal error (request id 6f3a09c1d2e4b5a7)
//   database error: database or disk is full; nothing more can be stored
//     until there is room (request id 0b9e...)
//
// with the code kept (a worker still retries UNAVAILABLE), while the server's
// log gets the id with the original status: "request 6f3a...: INTERNAL: ...".
#ifndef TAPSIM_WIRE_STATUS_MAPPING_H_
#define TAPSIM_WIRE_STATUS_MAPPING_H_

#include <functional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "grpcpp/support/status.h"

namespace tapsim::wire {

// What a client is told of an error.
struct ClientStatus {
  absl::Status status;     // same code; the message redacted when it had to be
  std::string request_id;  // 16 hex digits, fresh for each call of ForClient
};

// `status` as a client may see it (see the file comment); logs the original
// with the request id when it redacts, unless `log` is false (a health
// probe's answer, asked every few seconds). OK stays OK (with an empty id).
ClientStatus ForClient(const absl::Status& status, bool log = true);
// Where ForClient logs (one line per redacted error); null: stderr.
// Thread-safe; the host sets it once, at start.
void SetErrorLog(std::function<void(absl::string_view)> log);

// ForClient(status) as a gRPC status.
grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

// 200 for OK; the table in the .cc (e.g. 400 INVALID_ARGUMENT and
// FAILED_PRECONDITION, 404 NOT_FOUND, 409 ABORTED, 503 UNAVAILABLE).
int HttpStatusCode(absl::StatusCode code);
// The same, unless the HTTP face gave `status` a status of its own with
// WithHttpStatus (415 for a body that is not JSON, 413 for one too large).
int HttpStatusCode(const absl::Status& status);
// `status` marked to be answered with `http_status` over HTTP (gRPC ignores
// the mark).
absl::Status WithHttpStatus(absl::Status status, int http_status);

}  // namespace tapsim::wire

#endif  // TAPSIM_WIRE_STATUS_MAPPING_H_
