#include "client/commands/cancel.h"

#include <cstdio>

#include "client/output/run_format.h"
#include "wire/status_mapping.h"

namespace tapsim::client {

namespace v1 = ::tapsim::v1;

absl::StatusOr<v1::Run> CancelRun(v1::TapSim::StubInterface& stub, const std::string& name,
                                  const CallOptions& call) {
  v1::CancelRunRequest request;
  request.set_name(name);
  v1::Run run;
  auto context = NewCallContext(call);
  const grpc::Status st = stub.CancelRun(context.get(), request, &run);
  if (!st.ok()) return wire::FromGrpcStatus(st);
  return run;
}

int CancelCommand(const CancelOptions& o, v1::TapSim::StubInterface& stub) {
  for (const absl::Status& st : {CheckFormat(o.format), CheckCallOptions(o.call)}) {
    if (!st.ok()) return ReportBadInput("cancel", st.message());
  }
  auto name = RunName(o.run);
  if (!name.ok()) return ReportBadInput("cancel", name.status().message());
  auto run = CancelRun(stub, *name, o.call);
  if (!run.ok()) return ReportError("cancel", run.status(), o.call);
  std::fputs(RunChange(*run, o.format).c_str(), stdout);
  return 0;
}

int CancelCommand(const CancelOptions& o) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return CancelCommand(o, *stub);
}

}  // namespace tapsim::client
