#include "autoscale/queue_probe.h"

#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "grpcpp/client_context.h"
#include "wire/status_mapping.h"

namespace tapsim::autoscale {
namespace {

namespace v1 = ::tapsim::v1;

void Prepare(grpc::ClientContext& context, const wire::ClientCredentials& creds,
             absl::Duration deadline) {
  context.set_deadline(absl::ToChronoTime(absl::Now() + deadline));
  wire::AddToken(creds, context);
}

// The names of the runs in `state`, newest first, up to `limit`.
absl::Status ListNames(v1::TapSim::StubInterface& stub, const wire::ClientCredentials& creds,
                       absl::Duration deadline, const char* state, int limit,
                       std::vector<std::string>& names) {
  v1::ListRunsRequest request;
  request.set_filter(absl::StrCat("state=", state));
  request.set_page_size(200);
  while (static_cast<int>(names.size()) < limit) {
    grpc::ClientContext context;
    Prepare(context, creds, deadline);
    v1::ListRunsResponse response;
    const grpc::Status status = stub.ListRuns(&context, request, &response);
    if (!status.ok()) return wire::FromGrpcStatus(status);
    for (const v1::Run& run : response.runs()) {
      if (static_cast<int>(names.size()) < limit) names.push_back(run.name());
    }
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<QueueCount> CountQueue(v1::TapSim::StubInterface& stub,
                                      const wire::ClientCredentials& creds,
                                      absl::Duration deadline, int max_runs) {
  std::vector<std::string> names;
  for (const char* state : {"RUNNING", "QUEUED"}) {
    if (absl::Status s = ListNames(stub, creds, deadline, state, max_runs, names); !s.ok()) {
      return s;
    }
  }
  QueueCount count;
  for (const std::string& name : names) {
    grpc::ClientContext context;
    Prepare(context, creds, deadline);
    v1::WatchRunRequest request;
    request.set_name(name);
    std::unique_ptr<grpc::ClientReaderInterface<v1::WatchRunEvent>> stream =
        stub.WatchRun(&context, request);
    v1::WatchRunEvent event;
    const bool got = stream->Read(&event);
    context.TryCancel();  // the snapshot is all we want
    const grpc::Status status = stream->Finish();
    if (!got) {
      // A run that finished between the two calls is simply not counted.
      if (status.error_code() == grpc::StatusCode::NOT_FOUND) continue;
      if (!status.ok()) return wire::FromGrpcStatus(status);
      continue;
    }
    if (!event.has_snapshot()) continue;
    ++count.runs;
    for (const v1::TaskProgress& task : event.snapshot().tasks()) {
      if (task.state() == v1::Task::QUEUED) ++count.queued_tasks;
      if (task.state() == v1::Task::LEASED) ++count.leased_tasks;
    }
  }
  return count;
}

}  // namespace tapsim::autoscale
