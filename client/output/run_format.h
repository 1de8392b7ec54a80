// Text forms of runs (tapsim.v1.Run) for `tapsim submit`, `status`, `list`
// and `cancel`: a table and a detail view for people, CSV and protobuf's JSON
// mapping for scripts.
//
// Times are RFC 3339 in UTC to the second ("2026-01-31T17:04:05Z"); an unset
// time is an empty CSV field and "-" in tables. The CSV quotes a field (RFC
// 4180) only when it holds a comma, a quote or a line break.
#ifndef TAPSIM_CLIENT_OUTPUT_RUN_FORMAT_H_
#define TAPSIM_CLIENT_OUTPUT_RUN_FORMAT_H_

#include <string>
#include <vector>

#include "absl/time/time.h"
#include "google/protobuf/message.h"
#include "google/protobuf/timestamp.pb.h"
#include "proto/tapsim/v1/tapsim.pb.h"

namespace tapsim::client {

// The header of RunsCsv.
extern const char kRunsCsvHeader[];

// Empty for an unset timestamp (0 s, 0 ns).
std::string FormatTimestamp(const google::protobuf::Timestamp& t);
absl::Time ToAbslTime(const google::protobuf::Timestamp& t);
bool IsSet(const google::protobuf::Timestamp& t);

// "QUEUED", "RUNNING", ...; "C" for model C ("?" when unspecified).
std::string StateName(tapsim::v1::Run::State state);
std::string TaskStateName(tapsim::v1::Task::State state);
std::string ModelName(const tapsim::v1::SweepSpec& spec);
bool IsFinal(tapsim::v1::Run::State state);

// "1 point", "3 points": a count with its noun, plural unless it is 1.
std::string Count(int64_t n, absl::string_view noun);

// Percent of taps done, 0 to 100 (0 when the total is not known).
double ProgressPercent(int64_t done, int64_t total);

// Protobuf's JSON mapping (lowerCamelCase names, every field present, 64-bit
// integers as strings), indented, with a final newline.
std::string ProtoJson(const google::protobuf::Message& message);

// One row per run, newest first as given.
std::string RunsCsv(const std::vector<tapsim::v1::Run>& runs);

// A run after a state change (cancel, retry) in `format`: its protobuf JSON,
// a one-row RunsCsv, or one line "runs/12: QUEUED (0/200 taps done)".
std::string RunChange(const tapsim::v1::Run& run, const std::string& format);
// Aligned columns: run, model, state, progress %, label, created, owner.
std::string RunsTable(const std::vector<tapsim::v1::Run>& runs);
// Several lines about one run, for people: state, model and spec, label,
// tags, owner, times (with ages relative to `now`), progress, error; then,
// when `snapshot` is given, one line per task (points, state, attempt, taps,
// rate, worker and the age of its last heartbeat), and under a task whose
// last attempt failed, its error.
std::string RunDetails(const tapsim::v1::Run& run, const tapsim::v1::RunSnapshot* snapshot,
                       absl::Time now);

// `tapsim status --format csv`: RunsCsv's header and row with two columns
// appended: task_attempts, each task's attempt number in task order joined by
// ';' ("1;3;1"), and task_errors, the last error of each task that has one
// ("task 1: lease of worker w2/0 expired at ..."), joined by "; ". Without a
// snapshot both are empty.
extern const char kStatusCsvExtraColumns[];
std::string StatusCsv(const tapsim::v1::Run& run, const tapsim::v1::RunSnapshot* snapshot);
// `tapsim status --format json`: the Run in protobuf's JSON mapping with one
// member appended, "tasks": the snapshot's TaskProgress messages (attempt,
// error, failures and leaseLosses among their fields); [] without one.
std::string StatusJson(const tapsim::v1::Run& run, const tapsim::v1::RunSnapshot* snapshot);

// One line about a spec: "model C, 300 disks, W=12.39 walls; epsilon 0.1, 0.5;
// (20 + 100) taps per point, independent, seed 1".
std::string SpecSummary(const tapsim::v1::SweepSpec& spec);

// A CSV field, quoted when needed.
std::string CsvField(absl::string_view text);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_OUTPUT_RUN_FORMAT_H_
