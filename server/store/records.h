// The domain records the store keeps: runs, their tasks, leases on tasks, the
// event log, and the filters and pages used to read them back. Plain
// aggregates; they know nothing of protobuf, gRPC or SQL. The sweep spec is an
// opaque canonical text with its hash (server/proto_convert.* makes both); the
// store never parses it.
#ifndef TAPSIM_SERVER_STORE_RECORDS_H_
#define TAPSIM_SERVER_STORE_RECORDS_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "sim/sweep/sample.h"

namespace tapsim::store {

enum class RunState { kQueued = 1, kRunning = 2, kSucceeded = 3, kFailed = 4, kCancelled = 5 };
enum class TaskState { kQueued = 1, kLeased = 2, kSucceeded = 3, kFailed = 4, kCancelled = 5 };

absl::string_view RunStateName(RunState s);  // "QUEUED", "RUNNING", ...
absl::string_view TaskStateName(TaskState s);
inline bool IsFinished(RunState s) {
  return s == RunState::kSucceeded || s == RunState::kFailed || s == RunState::kCancelled;
}

// What a submit hands to the store.
struct NewRun {
  std::string spec;       // canonical serialization, stored verbatim
  std::string spec_hash;  // canonical hash of `spec` (model version included)
  std::string model;      // "A".."D", for filtering
  std::string owner;
  std::string label;
  std::vector<std::string> tags;
  std::string request_id;    // empty: not idempotent
  std::string code_version;  // of the server that accepted it
  // One entry per task (one per point; one for an annealing run): the taps the
  // task makes, equilibration included. At least one task.
  std::vector<int64_t> taps_per_task;
};

struct CreateOptions {
  bool force = false;  // make a new run even if an identical spec exists
  // A new run is refused (RESOURCE_EXHAUSTED) when its owner already has
  // this many runs QUEUED or RUNNING; 0: no limit. A repeated request_id or
  // an identical spec still returns its run.
  int max_active_per_owner = 0;
};

struct CreateRunResult {
  enum class Outcome {
    kCreated,      // a new run
    kSameRequest,  // request_id seen before: that run, nothing stored
    kSameSpec,     // identical spec already queued, running or done: that run
  };
  int64_t run_id = 0;
  Outcome outcome = Outcome::kCreated;
};

struct RunRecord {
  int64_t id = 0;
  std::string spec, spec_hash;
  std::string model;
  std::string owner, label;
  std::vector<std::string> tags;  // sorted
  std::string request_id;
  absl::Time created;
  std::optional<absl::Time> started;   // first lease
  std::optional<absl::Time> finished;  // entered SUCCEEDED, FAILED or CANCELLED
  RunState state = RunState::kQueued;
  std::string code_version;
  int64_t taps_done = 0, taps_total = 0;  // sums over the tasks
  int tasks_total = 0, tasks_succeeded = 0;
  std::string error;  // FAILED: the failing task's error text
  // The newest event of this run when the record was read: a watcher shows
  // the record, then reads EventsAfter(id, last_event_seq) and misses nothing.
  int64_t last_event_seq = 0;
};

struct TaskRecord {
  int64_t run_id = 0;
  int task_index = 0;
  TaskState state = TaskState::kQueued;
  // The fencing token: incremented by every lease, never reused.
  int64_t attempt = 0;
  int failures = 0;      // failures the workers reported (FailTask); max_attempts ends it
  int lease_losses = 0;  // leases expired since the last checkpoint progress; max_lease_losses
  std::string lease_owner;  // worker id; empty unless LEASED
  std::optional<absl::Time> lease_expires, last_heartbeat;
  bool cancel_requested = false;  // LEASED, its run cancelled or failed
  // The blob itself comes only with a Lease (it may be large).
  int64_t checkpoint_bytes = 0;  // 0: no checkpoint yet
  int64_t checkpoint_taps_done = 0;
  int64_t taps_done = 0, taps_total = 0;
  std::string error;  // the last FailTask text
};

// Names one leased task, the lease's attempt number, its secret and the
// identity of its holder. Every write made under a lease carries it, and is
// refused: with ABORTED if the task is no longer LEASED under that attempt;
// then with PERMISSION_DENIED if the identity is not the one that took the
// lease (whatever the secret); then with ABORTED if the secret is not the
// one the lease was made with (the store keeps only its SHA-256). Neither
// the secret nor its hash is ever put in an error message, an event or a
// record read back.
struct LeaseToken {
  int64_t run_id = 0;
  int task_index = 0;
  int64_t attempt = 0;  // for messages and display; the secret fences
  std::string secret;
  std::string identity;  // the authenticated caller
};

// What a worker asks the lease queue for.
struct LeaseRequest {
  std::string worker;    // the worker's own id, shown as the lease owner
  std::string identity;  // the authenticated caller; writes must come from it
  // The lease's fencing secret, made by the caller (random, at least 16
  // bytes of entropy); the store keeps its SHA-256 only.
  std::string secret;
  // The identity may hold at most this many leased tasks (RESOURCE_EXHAUSTED
  // beyond); 0: no limit.
  int max_leases = 0;
};

// What LeaseTask hands a worker: everything it needs to start or resume.
// token.secret and token.identity are the request's.
struct Lease {
  LeaseToken token;
  std::string worker;
  absl::Time expires;
  std::string spec;        // the run's canonical spec text
  std::string checkpoint;  // resume from here; empty: from scratch
  int64_t checkpoint_taps_done = 0;
  int64_t taps_total = 0;
};

struct HeartbeatResult {
  absl::Time expires;
  bool cancel_requested = false;  // stop, then FailTask or ReleaseTask
};

// The queue at a glance, for the server's metrics.
struct QueueStats {
  std::map<TaskState, int64_t> tasks;  // tasks by state (states with none absent)
  // How many workers (distinct worker ids) hold leases now.
  int64_t workers = 0;
  // The identities holding leases now (the authenticated users their workers
  // call as), each with the latest heartbeat (or lease) of its tasks. Not by
  // worker id: an id is the worker's own text (it names a host and pid), and
  // one label per id would let workers grow the list at will.
  std::vector<std::pair<std::string, absl::Time>> identities;
  std::vector<std::pair<int64_t, int>> leased;  // (run id, task index) of LEASED tasks
};

struct AppendResult {
  int64_t inserted = 0;    // new samples stored
  int64_t duplicates = 0;  // already stored (a retried batch): acknowledged
};

// How a failed attempt counts (RunStore::FailTask).
enum class FailKind {
  kTransient,  // may succeed on another attempt: retried up to max_attempts
  kPermanent,  // cannot succeed (bad input to the model, a bug): fails the run now
};

struct TaskRef {
  int64_t run_id = 0;
  int task_index = 0;
};

enum class EventKind {
  kRunCreated = 1,
  kRunState = 2,    // payload: the new state's name
  kTaskState = 3,   // payload: "state=LEASED attempt=2 worker=w1" and the like
  kSamples = 4,     // payload: "inserted=N duplicates=M"
  kProgress = 5,    // payload: "taps_done=N"
  kCheckpoint = 6,  // payload: "taps_done=N bytes=M"
  kSummary = 7,     // point: the point whose summary changed; payload empty
};
absl::string_view EventKindName(EventKind k);

// One entry of the append-only event log. seq is monotonic over the whole
// store and never reused; a reader that resumes with the last seq it saw
// misses nothing.
struct Event {
  int64_t seq = 0;
  int64_t run_id = 0;
  int task_index = -1;  // -1: about the run as a whole
  EventKind kind = EventKind::kRunCreated;
  std::string payload;
  // The intensity point the event is about: set for kSummary, absent for the
  // other kinds.
  std::optional<int> point;
};

// All set fields must match (AND). Times are exclusive bounds.
struct RunFilter {
  std::optional<RunState> state;
  std::optional<std::string> model, label, tag, owner;
  std::optional<absl::Time> created_after, created_before;
};

struct PageRequest {
  int page_size = 0;       // 0: the default; above the maximum: the maximum
  std::string page_token;  // empty: the first page; else a next_page_token
};

inline constexpr int kDefaultPageSize = 100;
inline constexpr int kMaxRunPageSize = 1000;
inline constexpr int kMaxSamplePageSize = 100000;

struct RunPage {
  std::vector<RunRecord> runs;  // newest first
  std::string next_page_token;  // empty: no more
};

// The format of every stored packing: extended XYZ text
// (sim/analysis/packing_xyz.h).
inline constexpr char kPackingFormatXyz[] = "extxyz";

struct PackingRecord {
  int point = 0;
  int task_index = 0;
  std::string format;  // kPackingFormatXyz
  std::string data;
};

struct SamplePage {
  std::vector<sim::Sample> samples;  // by (point, tap)
  std::string next_page_token;
};

}  // namespace tapsim::store

#endif  // TAPSIM_SERVER_STORE_RECORDS_H_
