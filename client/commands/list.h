// `tapsim list`: runs, newest first, filtered by model, state, label, tags and
// creation time (ListRuns' filter syntax, tapsim.proto).
//
//   $ tapsim list --model C --state RUNNING --tag survey --owner alice@lab --limit 20
//   $ tapsim list --created-after 2026-01-01 --format csv > runs.csv
//
// Pages are followed until --limit runs are shown; when more remain, the
// token of the next page goes to stderr (give it back with --page-token).
#ifndef TAPSIM_CLIENT_COMMANDS_LIST_H_
#define TAPSIM_CLIENT_COMMANDS_LIST_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

struct ListFilter {
  std::string model;          // A-D (any case); empty: any
  std::string state;          // QUEUED, RUNNING, SUCCEEDED, FAILED, CANCELLED (any case)
  std::string label;          // the whole label
  std::string tag;            // one of the run's tags
  std::string owner;          // "user@host", as the runs record it
  std::string created_after;  // RFC 3339, or a date YYYY-MM-DD (midnight UTC)
  std::string created_before;
};

struct ListOptions {
  ListFilter filter;
  int limit = 50;  // runs to show, 1 to 100000
  std::string page_token;
  CallOptions call;
  std::string format = "table";
};

// The ListRunsRequest.filter text: terms joined by spaces, e.g.
//   model=C state=RUNNING label="C2 small" tag=survey owner=alice@lab
//   created>2026-01-01T00:00:00Z
// A label is quoted with \" and \\ escaped. INVALID_ARGUMENT, naming the
// option, for an unknown model or state, a bad time, or a tag or owner with
// spaces or quotes.
absl::StatusOr<std::string> BuildListFilter(const ListFilter& filter);

struct ListedRuns {
  std::vector<tapsim::v1::Run> runs;
  std::string next_page_token;  // empty when no more runs match
};

// ListRuns calls (each with a deadline) from `page_token` until `limit` runs
// are collected or the last page is read.
absl::StatusOr<ListedRuns> ListAllRuns(tapsim::v1::TapSim::StubInterface& stub,
                                       const std::string& filter, int limit,
                                       const std::string& page_token, const CallOptions& call);

int ListCommand(const ListOptions& options);
int ListCommand(const ListOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_LIST_H_
