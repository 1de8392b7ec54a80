#include "client/commands/packing.h"

#include <filesystem>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/commands/status.h"
#include "client/output/run_format.h"
#include "report/text_file.h"
#include "wire/status_mapping.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

constexpr char kCommand[] = "packing";

// The particle count on the text's first line, for messages.
std::string Particles(const std::string& data) {
  return data.substr(0, data.find('\n'));
}

}  // namespace

absl::StatusOr<v1::Packing> FetchPacking(v1::TapSim::StubInterface& stub, const std::string& name,
                                         int point, const CallOptions& call) {
  v1::GetPackingRequest request;
  request.set_name(name);
  request.set_point(point);
  v1::Packing packing;
  auto context = NewCallContext(call);
  const grpc::Status st = stub.GetPacking(context.get(), request, &packing);
  if (!st.ok()) return wire::FromGrpcStatus(st);
  return packing;
}

std::string PackingPath(const std::string& dir, int point) {
  return (std::filesystem::path(dir) / absl::StrCat("point-", point, ".xyz")).string();
}

absl::StatusOr<WrittenPackings> WritePackings(v1::TapSim::StubInterface& stub,
                                              const std::string& name, const std::string& dir,
                                              const std::vector<int>& points,
                                              const CallOptions& call) {
  WrittenPackings out;
  auto run = GetRun(stub, name, call);
  if (!run.ok()) return run.status();
  out.run = *std::move(run);
  std::vector<int> wanted = points;
  if (wanted.empty()) {
    for (int p = 0; p < out.run.spec().intensities_size(); ++p) wanted.push_back(p);
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return absl::PermissionDeniedError(absl::StrCat("cannot make ", dir, ": ", ec.message()));
  for (int point : wanted) {
    auto packing = FetchPacking(stub, name, point, call);
    if (packing.status().code() == absl::StatusCode::kNotFound) {
      out.missing.push_back(point);
      continue;
    }
    if (!packing.ok()) return packing.status();
    const std::string path = PackingPath(dir, point);
    if (absl::Status st = report::WriteTextFile(path, packing->data()); !st.ok()) return st;
    out.paths.push_back(path);
  }
  return out;
}

int PackingCommand(const PackingOptions& o, v1::TapSim::StubInterface& stub, std::FILE* out) {
  if (absl::Status st = CheckCallOptions(o.call); !st.ok()) {
    return ReportBadInput(kCommand, st.message());
  }
  if (!o.point.has_value() && o.dir.empty()) {
    return ReportBadInput(kCommand,
                          "give --point K (one point, to -o FILE or stdout) or --dir DIR "
                          "(every point, as DIR/point-K.xyz)");
  }
  if (!o.dir.empty() && !o.out.empty()) {
    return ReportBadInput(kCommand, "-o writes one point; with --dir the files are "
                                    "DIR/point-K.xyz: give one of them");
  }
  if (o.point.has_value() && *o.point < 0) {
    return ReportBadInput(kCommand, "--point: an intensity point is 0-based: give 0 or more");
  }
  auto name = RunName(o.run);
  if (!name.ok()) return ReportBadInput(kCommand, name.status().message());

  if (o.dir.empty()) {
    auto packing = FetchPacking(stub, *name, *o.point, o.call);
    if (!packing.ok()) return ReportError(kCommand, packing.status(), o.call);
    if (o.out.empty()) {
      std::fputs(packing->data().c_str(), out);
      std::fflush(out);
      return 0;
    }
    if (absl::Status st = report::WriteTextFile(o.out, packing->data()); !st.ok()) {
      absl::FPrintF(stderr, "tapsim %s: -o: %s\n", kCommand, st.message());
      return 1;
    }
    if (!o.quiet) {
      absl::FPrintF(stderr, "tapsim %s: wrote %s (point %d, %s particles)\n", kCommand, o.out,
                    *o.point, Particles(packing->data()));
    }
    return 0;
  }

  std::vector<int> points;
  if (o.point.has_value()) points.push_back(*o.point);
  auto written = WritePackings(stub, *name, o.dir, points, o.call);
  if (!written.ok()) {
    if (written.status().code() == absl::StatusCode::kPermissionDenied ||
        written.status().code() == absl::StatusCode::kDataLoss) {
      absl::FPrintF(stderr, "tapsim %s: --dir: %s\n", kCommand, written.status().message());
      return 1;
    }
    return ReportError(kCommand, written.status(), o.call);
  }
  for (const std::string& path : written->paths) absl::FPrintF(out, "%s\n", path);
  std::fflush(out);
  if (!written->missing.empty()) {
    absl::FPrintF(stderr, "tapsim %s: %s (%s) has no packing yet for point%s %s\n", kCommand,
                  *name, StateName(written->run.state()), written->missing.size() == 1 ? "" : "s",
                  absl::StrJoin(written->missing, ", "));
    return 1;
  }
  if (!o.quiet) {
    absl::FPrintF(stderr, "tapsim %s: wrote %d packing%s of %s into %s\n", kCommand,
                  written->paths.size(), written->paths.size() == 1 ? "" : "s", *name, o.dir);
  }
  return 0;
}

int PackingCommand(const PackingOptions& o, std::FILE* out) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return PackingCommand(o, *stub, out);
}

}  // namespace tapsim::client
