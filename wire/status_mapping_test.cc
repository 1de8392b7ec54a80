#include "wire/status_mapping.h"

#include <string>
#include <vector>

#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::wire {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

// Captures what ForClient logs, for one test.
class ErrorLogCapture {
 public:
  ErrorLogCapture() {
    SetErrorLog([this](absl::string_view line) { lines_.emplace_back(line); });
  }
  ~ErrorLogCapture() { SetErrorLog(nullptr); }
  const std::vector<std::string>& lines() const { return lines_; }

 private:
  std::vector<std::string> lines_;
};

TEST(StatusMappingTest, GrpcKeepsCodeAndMessageBothWaysForWhatTheCallerCanActOn) {
  const absl::StatusCode codes[] = {
      absl::StatusCode::kCancelled,          absl::StatusCode::kInvalidArgument,
      absl::StatusCode::kDeadlineExceeded,   absl::StatusCode::kNotFound,
      absl::StatusCode::kAlreadyExists,      absl::StatusCode::kPermissionDenied,
      absl::StatusCode::kResourceExhausted,  absl::StatusCode::kFailedPrecondition,
      absl::StatusCode::kAborted,            absl::StatusCode::kOutOfRange,
      absl::StatusCode::kUnimplemented,      absl::StatusCode::kUnavailable,
      absl::StatusCode::kUnauthenticated};
  ErrorLogCapture log;
  for (absl::StatusCode code : codes) {
    const absl::Status st(code, "particles: must be between 1 and 1000000, got 0");
    const grpc::Status g = ToGrpcStatus(st);
    EXPECT_EQ(static_cast<int>(g.error_code()), static_cast<int>(code));
    EXPECT_EQ(g.error_message(), st.message());
    EXPECT_EQ(FromGrpcStatus(g), st);
  }
  EXPECT_TRUE(log.lines().empty()) << log.lines().front();
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  EXPECT_EQ(ToGrpcStatus(absl::InvalidArgumentError("x")).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(ToGrpcStatus(absl::AbortedError("stale lease")).error_code(),
            grpc::StatusCode::ABORTED);
}

// Issue 15: INTERNAL, DATA_LOSS and UNKNOWN reach clients as a message and a
// request id; the server's log has the id with the original.
TEST(StatusMappingTest, InternalErrorsReachClientsAsARequestIdOnly) {
  for (absl::StatusCode code : {absl::StatusCode::kInternal, absl::StatusCode::kDataLoss,
                                absl::StatusCode::kUnknown}) {
    ErrorLogCapture log;
    const absl::Status st(code, "run 7: stored spec unreadable: /var/lib/tapsim/lab.db");
    const grpc::Status g = ToGrpcStatus(st);
    EXPECT_EQ(static_cast<int>(g.error_code()), static_cast<int>(code));
    EXPECT_THAT(g.error_message(), MatchesRegex("internal error \\(request id [0-9a-f]{16}\\)"));
    const std::string id = g.error_message().substr(g.error_message().size() - 17, 16);
    ASSERT_EQ(log.lines().size(), 1u);
    EXPECT_THAT(log.lines()[0], HasSubstr("request " + id + ": "));
    EXPECT_THAT(log.lines()[0], HasSubstr(std::string(st.message())));
  }
  // Each error its own id.
  EXPECT_NE(ForClient(absl::InternalError("a")).request_id,
            ForClient(absl::InternalError("a")).request_id);
}

// The store's errors name the database file and the SQL statement: a client
// gets the SQLite reason (no path, no SQL) and the request id, with the
// code kept; also when the payload was lost by a caller that rewrapped it.
TEST(StatusMappingTest, DatabaseErrorsLoseTheirPathAndSql) {
  ErrorLogCapture log;
  absl::Status full(absl::StatusCode::kResourceExhausted,
                    "database /srv/lab.db: step [INSERT INTO runs (spec) VALUES (?)]: database or "
                    "disk is full; the disk or the --db-max-size limit is full");
  full.SetPayload("type.tapsim.dev/sqlite-result-code", absl::Cord("13"));
  const ClientStatus c = ForClient(full);
  EXPECT_EQ(c.status.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(c.status.message()),
              MatchesRegex("database error: database or disk is full; .*\\(request id [0-9a-f]{16}\\)"));
  for (const char* secret : {"/srv", "lab.db", "INSERT", "runs", "["}) {
    EXPECT_THAT(std::string(c.status.message()), Not(HasSubstr(secret)));
  }
  ASSERT_EQ(log.lines().size(), 1u);
  EXPECT_THAT(log.lines()[0], HasSubstr(c.request_id));
  EXPECT_THAT(log.lines()[0], HasSubstr("/srv/lab.db"));

  const absl::Status rewrapped = absl::UnavailableError(
      "database /srv/lab.db: exec: database is locked; no task is leased until it can be "
      "written again");
  const grpc::Status g = ToGrpcStatus(rewrapped);
  EXPECT_EQ(g.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_TRUE(absl::StartsWith(g.error_message(), "database error: database is locked"))
      << g.error_message();
  EXPECT_THAT(g.error_message(), Not(HasSubstr("/srv")));

  const ClientStatus memory = ForClient(absl::InternalError("step [SELECT 1]: no such table"));
  EXPECT_THAT(std::string(memory.status.message()), Not(HasSubstr("SELECT")));
}

TEST(StatusMappingTest, HttpCodesByWhatTheCallerShouldDo) {
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kOk), 200);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kInvalidArgument), 400);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kFailedPrecondition), 400);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kUnauthenticated), 401);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kPermissionDenied), 403);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kNotFound), 404);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kAborted), 409);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kResourceExhausted), 429);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kUnimplemented), 501);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kUnavailable), 503);
  EXPECT_EQ(HttpStatusCode(absl::StatusCode::kDeadlineExceeded), 504);
}

TEST(StatusMappingTest, TheHttpFaceMayMarkAStatusOfItsOwn) {
  const absl::Status st =
      WithHttpStatus(absl::InvalidArgumentError("Content-Type: must be application/json"), 415);
  EXPECT_EQ(HttpStatusCode(st), 415);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ToGrpcStatus(st).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(HttpStatusCode(absl::NotFoundError("x")), 404);
  EXPECT_EQ(HttpStatusCode(ForClient(st).status), 415);
}

}  // namespace
}  // namespace tapsim::wire
