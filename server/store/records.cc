#include "server/store/records.h"

namespace tapsim::store {

absl::string_view RunStateName(RunState s) {
  switch (s) {
    case RunState::kQueued:
      return "QUEUED";
    case RunState::kRunning:
      return "RUNNING";
    case RunState::kSucceeded:
      return "SUCCEEDED";
    case RunState::kFailed:
      return "FAILED";
    case RunState::kCancelled:
      return "CANCELLED";
  }
  return "UNKNOWN";
}

absl::string_view TaskStateName(TaskState s) {
  switch (s) {
    case TaskState::kQueued:
      return "QUEUED";
    case TaskState::kLeased:
      return "LEASED";
    case TaskState::kSucceeded:
      return "SUCCEEDED";
    case TaskState::kFailed:
      return "FAILED";
    case TaskState::kCancelled:
      return "CANCELLED";
  }
  return "UNKNOWN";
}

absl::string_view EventKindName(EventKind k) {
  switch (k) {
    case EventKind::kRunCreated:
      return "run_created";
    case EventKind::kRunState:
      return "run_state";
    case EventKind::kTaskState:
      return "task_state";
    case EventKind::kSamples:
      return "samples";
    case EventKind::kProgress:
      return "progress";
    case EventKind::kCheckpoint:
      return "checkpoint";
    case EventKind::kSummary:
      return "summary";
  }
  return "unknown";
}

}  // namespace tapsim::store
