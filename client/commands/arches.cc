#include "client/commands/arches.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/commands/results.h"
#include "client/output/packing_picture.h"
#include "client/rpc.h"
#include "sim/analysis/arches.h"
#include "util/format.h"

namespace tapsim::client {
namespace {

constexpr char kCommand[] = "arches";

std::string Summary(const sim::Bed& bed, const sim::Supports& s, const sim::ArchStats& a,
                    const std::string& format) {
  int stable = 0;
  for (int i = 0; i < s.size(); ++i) stable += s.IsStable(i) ? 1 : 0;
  const double frac = a.fraction_in_arches();
  const bool has_mean = std::isfinite(a.mean_arch_size);
  std::string text;
  if (format == "csv") {
    absl::StrAppend(&text, "particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches\n",
                    bed.size(), ",", stable, ",", a.arches, ",",
                    has_mean ? ShortestDouble(a.mean_arch_size) : "", ",", a.in_arches, ",",
                    ShortestDouble(frac), "\n");
  } else if (format == "json") {
    std::vector<std::string> sizes;
    for (const auto& [size, count] : a.size_counts)
      sizes.push_back(absl::StrCat("\"", size, "\": ", count));
    absl::StrAppend(&text, "{\"particles\": ", bed.size(), ", \"stable\": ", stable,
                    ", \"arches\": ", a.arches,
                    ", \"mean_arch_size\": ", has_mean ? ShortestDouble(a.mean_arch_size) : "null",
                    ", \"in_arches\": ", a.in_arches,
                    ", \"fraction_in_arches\": ", ShortestDouble(frac), ", \"size_counts\": {",
                    absl::StrJoin(sizes, ", "), "}}\n");
  } else {
    absl::StrAppendFormat(&text, "particles          %d\n", bed.size());
    absl::StrAppendFormat(&text, "stable particles   %d\n", stable);
    absl::StrAppendFormat(&text, "arches             %d\n", a.arches);
    absl::StrAppendFormat(&text, "mean arch size     %s\n",
                          has_mean ? absl::StrFormat("%.4g", a.mean_arch_size) : "- (no arch)");
    absl::StrAppendFormat(&text, "in arches          %d (%.2f%%)\n", a.in_arches, 100 * frac);
    if (!a.size_counts.empty()) {
      absl::StrAppend(&text, "\n  size  count\n");
      for (const auto& [size, count] : a.size_counts)
        absl::StrAppendFormat(&text, "  %4d  %5d\n", size, count);
    }
  }
  return text;
}

}  // namespace

int ArchesCommand(const ArchesOptions& o, std::FILE* out) {
  if (absl::Status st = CheckFormat(o.format); !st.ok()) return ReportBadInput(kCommand, st.message());
  if (!(o.tolerance >= 0) || !std::isfinite(o.tolerance)) {
    return ReportBadInput(kCommand, absl::StrCat("--tolerance: want a finite number >= 0, got ",
                                                 ShortestDouble(o.tolerance)));
  }
  if (!o.picture.empty()) {
    if (absl::Status st = CheckFigurePath(o.picture, "--picture"); !st.ok())
      return ReportBadInput(kCommand, st.message());
  }
  if (o.packing.empty()) return ReportBadInput(kCommand, "give the packing file (CSV or XYZ)");
  absl::StatusOr<Packing> packing = ReadPacking(o.packing);
  if (!packing.ok()) return ReportBadInput(kCommand, packing.status().message());
  absl::StatusOr<sim::Bed> bed = MakeBed(*packing, o.container);
  if (!bed.ok()) return ReportBadInput(kCommand, bed.status().message());
  absl::StatusOr<sim::Supports> supports =
      sim::GeometricSupports(*bed, sim::GeometricOptions{.contact_tolerance = o.tolerance});
  if (!supports.ok()) {
    return ReportBadInput(kCommand, absl::StrCat(o.packing, ": ", supports.status().message()));
  }
  const sim::ArchStats arches = sim::FindArches(*supports);
  absl::FPrintF(out, "%s", Summary(*bed, *supports, arches, o.format));
  std::fflush(out);
  if (!o.picture.empty()) {
    std::string title = absl::StrCat(o.packing, ": ", bed->size(), " particles, ", arches.arches,
                                     arches.arches == 1 ? " arch" : " arches");
    if (bed->dim() == 3) absl::StrAppend(&title, " (3D, projected on x-z)");
    if (absl::Status st = WritePackingPicture(*bed, *supports, arches, title, o.picture);
        !st.ok()) {
      absl::FPrintF(stderr, "tapsim arches: %s\n", st.message());
      return 1;
    }
  }
  return 0;
}

}  // namespace tapsim::client
