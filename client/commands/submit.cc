#include "client/commands/submit.h"

#include <cstdio>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/output/run_format.h"
#include "wire/status_mapping.h"

namespace tapsim::client {

namespace v1 = ::tapsim::v1;

absl::StatusOr<v1::SubmitSweepResponse> SubmitSpec(v1::TapSim::StubInterface& stub,
                                                   const v1::SweepSpec& spec,
                                                   const CallOptions& call, bool force,
                                                   std::string request_id) {
  v1::SubmitSweepRequest request;
  *request.mutable_spec() = spec;
  request.set_force(force);
  request.set_request_id(std::move(request_id));
  v1::SubmitSweepResponse response;
  auto context = NewCallContext(call);
  const grpc::Status st = stub.SubmitSweep(context.get(), request, &response);
  if (!st.ok()) return wire::FromGrpcStatus(st);
  return response;
}

std::string DescribeSubmitted(const v1::SubmitSweepResponse& response) {
  const v1::Run& run = response.run();
  if (response.existing()) {
    return absl::StrFormat(
        "existing run %s (%s, created %s by %s): the same spec was submitted before; nothing new "
        "was queued (--force makes a new run)",
        run.name(), StateName(run.state()), FormatTimestamp(run.create_time()), run.owner());
  }
  return absl::StrFormat("new run %s: %s; %d taps in all, %s", run.name(), SpecSummary(run.spec()),
                         run.taps_total(), StateName(run.state()));
}

int SubmitCommand(const SubmitOptions& o, v1::TapSim::StubInterface& stub) {
  for (const absl::Status& st : {CheckFormat(o.format), CheckCallOptions(o.call)}) {
    if (!st.ok()) return ReportBadInput("submit", st.message());
  }
  if (o.request_id.size() > 128) {
    return ReportBadInput("submit", "--request-id: at most 128 characters");
  }
  auto spec = BuildSpecProto(o.spec);
  if (!spec.ok()) return ReportBadInput("submit", spec.status().message());
  auto response = SubmitSpec(stub, *spec, o.call, o.force, o.request_id);
  if (!response.ok()) return ReportError("submit", response.status(), o.call);
  const v1::Run& run = response->run();
  if (o.format != "table") {
    // Data on stdout only; whether it is an existing run goes to stderr.
    if (response->existing()) {
      absl::FPrintF(stderr, "tapsim submit: %s\n", DescribeSubmitted(*response));
    }
    std::fputs((o.format == "json" ? ProtoJson(run) : RunsCsv({run})).c_str(), stdout);
  } else {
    absl::PrintF("%s\n%s\n", DescribeSubmitted(*response), run.name());
  }
  return 0;
}

int SubmitCommand(const SubmitOptions& o) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return SubmitCommand(o, *stub);
}

}  // namespace tapsim::client
