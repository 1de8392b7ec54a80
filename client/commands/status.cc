#include "client/commands/status.h"

#include <cstdio>
#include <memory>

#include "absl/time/clock.h"
#include "client/output/run_format.h"
#include "wire/status_mapping.h"

namespace tapsim::client {

namespace v1 = ::tapsim::v1;

absl::StatusOr<v1::Run> GetRun(v1::TapSim::StubInterface& stub, const std::string& name,
                               const CallOptions& call) {
  v1::GetRunRequest request;
  request.set_name(name);
  v1::Run run;
  auto context = NewCallContext(call);
  const grpc::Status st = stub.GetRun(context.get(), request, &run);
  if (!st.ok()) return wire::FromGrpcStatus(st);
  return run;
}

absl::StatusOr<v1::RunSnapshot> GetSnapshot(v1::TapSim::StubInterface& stub,
                                            const std::string& name, const CallOptions& call) {
  v1::WatchRunRequest request;
  request.set_name(name);
  auto context = NewCallContext(call);
  std::unique_ptr<grpc::ClientReaderInterface<v1::WatchRunEvent>> reader =
      stub.WatchRun(context.get(), request);
  v1::WatchRunEvent event;
  const bool got = reader->Read(&event);
  if (got) context->TryCancel();  // one event is all we want
  const grpc::Status st = reader->Finish();
  if (!got) {
    if (!st.ok()) return wire::FromGrpcStatus(st);
    return absl::UnknownError("the watch stream ended without a snapshot");
  }
  if (!event.has_snapshot()) {
    return absl::UnknownError("the watch stream did not start with a snapshot");
  }
  return std::move(*event.mutable_snapshot());
}

int StatusCommand(const StatusOptions& o, v1::TapSim::StubInterface& stub) {
  for (const absl::Status& st : {CheckFormat(o.format), CheckCallOptions(o.call)}) {
    if (!st.ok()) return ReportBadInput("status", st.message());
  }
  auto name = RunName(o.run);
  if (!name.ok()) return ReportBadInput("status", name.status().message());
  auto run = GetRun(stub, *name, o.call);
  if (!run.ok()) return ReportError("status", run.status(), o.call);
  // Tasks are a bonus: without a snapshot the run alone is still the answer.
  auto snapshot = GetSnapshot(stub, *name, o.call);
  const bool fresher = snapshot.ok() && snapshot->run().name() == *name;
  if (o.format == "json") {
    std::fputs(StatusJson(*run, snapshot.ok() ? &*snapshot : nullptr).c_str(), stdout);
    return 0;
  }
  if (o.format == "csv") {
    std::fputs(StatusCsv(*run, snapshot.ok() ? &*snapshot : nullptr).c_str(), stdout);
    return 0;
  }
  std::fputs(RunDetails(fresher ? snapshot->run() : *run, snapshot.ok() ? &*snapshot : nullptr,
                        absl::Now())
                 .c_str(),
             stdout);
  return 0;
}

int StatusCommand(const StatusOptions& o) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return StatusCommand(o, *stub);
}

}  // namespace tapsim::client
