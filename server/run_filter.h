// The filter language of ListRuns (tapsim.proto): terms separated by spaces,
// all of which must hold.
//
//   model=C  state=RUNNING  label="some text"  tag=NAME  owner=alice@lab
//   created>2026-01-01T00:00:00Z  created<2026-02-01T00:00:00Z
//
//   TAPSIM_ASSIGN_OR_RETURN(store::RunFilter f, ParseRunFilter("model=C state=QUEUED"));
#ifndef TAPSIM_SERVER_RUN_FILTER_H_
#define TAPSIM_SERVER_RUN_FILTER_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/store/records.h"

namespace tapsim::server {

// INVALID_ARGUMENT naming the bad term and what is allowed. A key given twice
// is refused (the terms are ANDed, so it could only ever match nothing).
absl::StatusOr<store::RunFilter> ParseRunFilter(absl::string_view filter);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_RUN_FILTER_H_
