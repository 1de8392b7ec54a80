#include "wire/status_mapping.h"

#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <utility>

#include "absl/base/attributes.h"
#include "absl/base/thread_annotations.h"
#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/mutex.h"

namespace tapsim::wire {
namespace {

// The payload server/store/sqlite_db.cc puts on every SQLite error: the
// result code (the store sits beside wire, so the URL is repeated here).
constexpr char kSqlitePayload[] = "type.tapsim.dev/sqlite-result-code";
// WithHttpStatus's mark.
constexpr char kHttpStatusPayload[] = "type.tapsim.dev/http-status";

// What a person can be told of a SQLite error: its primary result code's
// text (sqlite3_errstr's words, which name nothing of the server) and what
// to do about it.
struct SqliteText {
  int code;
  const char* text;
  const char* advice;
};
constexpr SqliteText kSqliteTexts[] = {
    {5, "database is locked", "another process holds its write lock; retry later"},
    {6, "database table is locked", "retry later"},
    {13, "database or disk is full", "nothing more can be stored until there is room"},
    {8, "attempt to write a readonly database", "it cannot be written now"},
    {3, "access permission denied", "it cannot be written now"},
    {10, "disk I/O error", "the server's file system reported an error"},
    {11, "database disk image is malformed", ""},
    {14, "unable to open database file", ""},
    {26, "file is not a database", ""},
    {7, "out of memory", ""},
    {19, "constraint failed", ""},
};

bool IsInternalCode(absl::StatusCode code) {
  return code == absl::StatusCode::kInternal || code == absl::StatusCode::kDataLoss ||
         code == absl::StatusCode::kUnknown;
}

// Whether `status` comes from the database: its payload, or (when a caller
// rewrapped the message and lost the payload) the file name or a statement
// the store writes into its messages.
bool FromDatabase(const absl::Status& status) {
  if (status.GetPayload(kSqlitePayload).has_value()) return true;
  const absl::string_view m = status.message();
  return absl::StartsWith(m, "database /") || absl::StrContains(m, " database /") ||
         absl::StrContains(m, "step [") || absl::StrContains(m, "prepare [");
}

const SqliteText* SqliteTextOf(const absl::Status& status) {
  int rc = -1;
  if (auto payload = status.GetPayload(kSqlitePayload)) {
    if (!absl::SimpleAtoi(std::string(*payload), &rc)) rc = -1;
  }
  for (const SqliteText& t : kSqliteTexts) {
    if (rc >= 0 ? (rc & 0xff) == t.code : absl::StrContains(status.message(), t.text)) return &t;
  }
  return nullptr;
}

std::string NewRequestId() {
  thread_local std::mt19937_64 rng(std::random_device{}());
  return absl::StrFormat("%016x", rng());
}

ABSL_CONST_INIT absl::Mutex log_mu(absl::kConstInit);
std::function<void(absl::string_view)>* error_log ABSL_GUARDED_BY(log_mu) = nullptr;

void LogError(absl::string_view line) {
  absl::MutexLock lock(&log_mu);
  if (error_log != nullptr && *error_log) {
    (*error_log)(line);
  } else {
    absl::FPrintF(stderr, "%s\n", line);
  }
}

}  // namespace

ClientStatus ForClient(const absl::Status& status, bool log) {
  if (status.ok()) return {status, ""};
  ClientStatus out{status, NewRequestId()};
  const bool database = FromDatabase(status);
  if (!database && !IsInternalCode(status.code())) return out;
  std::string message;
  if (database) {
    message = "database error";
    if (const SqliteText* t = SqliteTextOf(status)) {
      absl::StrAppend(&message, ": ", t->text);
      if (t->advice[0] != '\0') absl::StrAppend(&message, "; ", t->advice);
    }
  } else {
    message = "internal error";
  }
  absl::StrAppend(&message, " (request id ", out.request_id, ")");
  out.status = absl::Status(status.code(), message);
  if (auto mark = status.GetPayload(kHttpStatusPayload)) {
    out.status.SetPayload(kHttpStatusPayload, *mark);
  }
  if (log) LogError(absl::StrCat("request ", out.request_id, ": ", status.ToString()));
  return out;
}

void SetErrorLog(std::function<void(absl::string_view)> log) {
  absl::MutexLock lock(&log_mu);
  delete error_log;
  error_log = log ? new std::function<void(absl::string_view)>(std::move(log)) : nullptr;
}

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const absl::Status client = ForClient(status).status;
  // absl::StatusCode and grpc::StatusCode share google.rpc.Code's numbers.
  return grpc::Status(static_cast<grpc::StatusCode>(client.code()), std::string(client.message()));
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

int HttpStatusCode(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kOk:
      return 200;
    case absl::StatusCode::kCancelled:
      return 499;
    case absl::StatusCode::kUnknown:
      return 500;
    case absl::StatusCode::kInvalidArgument:
      return 400;
    case absl::StatusCode::kDeadlineExceeded:
      return 504;
    case absl::StatusCode::kNotFound:
      return 404;
    case absl::StatusCode::kAlreadyExists:
      return 409;
    case absl::StatusCode::kPermissionDenied:
      return 403;
    case absl::StatusCode::kResourceExhausted:
      return 429;
    case absl::StatusCode::kFailedPrecondition:
      return 400;
    case absl::StatusCode::kAborted:
      return 409;
    case absl::StatusCode::kOutOfRange:
      return 400;
    case absl::StatusCode::kUnimplemented:
      return 501;
    case absl::StatusCode::kInternal:
      return 500;
    case absl::StatusCode::kUnavailable:
      return 503;
    case absl::StatusCode::kDataLoss:
      return 500;
    case absl::StatusCode::kUnauthenticated:
      return 401;
    default:
      return 500;
  }
}

int HttpStatusCode(const absl::Status& status) {
  int http = 0;
  if (auto mark = status.GetPayload(kHttpStatusPayload);
      mark && absl::SimpleAtoi(std::string(*mark), &http) && http >= 400 && http <= 599) {
    return http;
  }
  return HttpStatusCode(status.code());
}

absl::Status WithHttpStatus(absl::Status status, int http_status) {
  status.SetPayload(kHttpStatusPayload, absl::Cord(absl::StrCat(http_status)));
  return status;
}

}  // namespace tapsim::wire
