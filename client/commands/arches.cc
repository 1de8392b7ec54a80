#include "client/commands/arches.h"

#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/commands/results.h"
#include "report/packing_picture.h"
#include "client/rpc.h"
#include "sim/analysis/arches.h"
#include "sim/analysis/overlaps.h"
#include "util/format.h"

namespace tapsim::client {
namespace {

constexpr char kCommand[] = "arches";
constexpr char kRecorded[] = "recorded";
constexpr char kGeometric[] = "geometric";

// One analysis of the bed: its supports, where they came from, its arches.
struct Analysis {
  std::string source;  // kRecorded or kGeometric
  sim::Supports supports;
  sim::ArchStats arches;
  int stable = 0;
};

Analysis Analyse(std::string source, sim::Supports supports) {
  Analysis a;
  a.source = std::move(source);
  a.supports = std::move(supports);
  a.arches = sim::FindArches(a.supports);
  for (int i = 0; i < a.supports.size(); ++i) a.stable += a.supports.IsStable(i) ? 1 : 0;
  return a;
}

std::string MeanText(const sim::ArchStats& a, absl::string_view none) {
  return std::isfinite(a.mean_arch_size) ? ShortestDouble(a.mean_arch_size) : std::string(none);
}

std::string Csv(const sim::Bed& bed, const std::vector<Analysis>& analyses) {
  std::string text =
      "particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches,supports\n";
  for (const Analysis& x : analyses) {
    const sim::ArchStats& a = x.arches;
    absl::StrAppend(&text, bed.size(), ",", x.stable, ",", a.arches, ",", MeanText(a, ""), ",",
                    a.particles_in_arches, ",", ShortestDouble(a.fraction_in_arches()), ",",
                    x.source, "\n");
  }
  return text;
}

std::string JsonObject(const sim::Bed& bed, const Analysis& x) {
  const sim::ArchStats& a = x.arches;
  std::vector<std::string> sizes;
  for (const auto& [size, count] : a.size_counts)
    sizes.push_back(absl::StrCat("\"", size, "\": ", count));
  return absl::StrCat(
      "{\"particles\": ", bed.size(), ", \"stable\": ", x.stable, ", \"arches\": ", a.arches,
      ", \"mean_arch_size\": ", MeanText(a, "null"), ", \"in_arches\": ", a.particles_in_arches,
      ", \"fraction_in_arches\": ", ShortestDouble(a.fraction_in_arches()), ", \"size_counts\": {",
      absl::StrJoin(sizes, ", "), "}, \"supports\": \"", x.source, "\"}");
}

std::string Json(const sim::Bed& bed, const std::vector<Analysis>& analyses) {
  if (analyses.size() == 1) return JsonObject(bed, analyses[0]) + "\n";
  std::vector<std::string> objects;
  for (const Analysis& x : analyses) objects.push_back(JsonObject(bed, x));
  return absl::StrCat("[", absl::StrJoin(objects, ",\n "), "]\n");
}

// One aligned table line: the label, then a column per analysis.
std::string TableLine(absl::string_view label, const std::vector<std::string>& values) {
  std::string line = absl::StrFormat("%-19s", label);
  for (size_t k = 0; k < values.size(); ++k) {
    absl::StrAppend(&line, k + 1 < values.size() ? absl::StrFormat("%-14s", values[k])
                                                 : values[k]);
  }
  return absl::StrCat(absl::StripTrailingAsciiWhitespace(line), "\n");
}

std::string Table(const sim::Bed& bed, const std::vector<Analysis>& analyses, double tolerance) {
  std::vector<std::string> source, particles, stable, arches, mean, in;
  for (const Analysis& x : analyses) {
    const sim::ArchStats& a = x.arches;
    source.push_back(x.source);
    particles.push_back(absl::StrCat(bed.size()));
    stable.push_back(absl::StrCat(x.stable));
    arches.push_back(absl::StrCat(a.arches));
    mean.push_back(std::isfinite(a.mean_arch_size) ? absl::StrFormat("%.4g", a.mean_arch_size)
                                                   : "- (no arch)");
    in.push_back(
        absl::StrFormat("%d (%.2f%%)", a.particles_in_arches, 100 * a.fraction_in_arches()));
  }
  if (analyses.size() == 1) {
    source[0] = source[0] == kRecorded
                    ? "recorded (the file's support columns)"
                    : absl::StrCat("geometric (contact tolerance ", ShortestDouble(tolerance), ")");
  }
  std::string text = absl::StrCat(TableLine("supports", source), TableLine("particles", particles),
                                  TableLine("stable particles", stable),
                                  TableLine("arches", arches), TableLine("mean arch size", mean),
                                  TableLine("in arches", in));
  std::set<int> sizes;
  for (const Analysis& x : analyses)
    for (const auto& [size, count] : x.arches.size_counts) sizes.insert(size);
  if (sizes.empty()) return text;
  if (analyses.size() == 1) {
    absl::StrAppend(&text, "\n  size  count\n");
    for (const auto& [size, count] : analyses[0].arches.size_counts)
      absl::StrAppendFormat(&text, "  %4d  %5d\n", size, count);
    return text;
  }
  absl::StrAppend(&text, "\n  size");
  for (const Analysis& x : analyses) absl::StrAppend(&text, "  ", x.source);
  absl::StrAppend(&text, "\n");
  for (int size : sizes) {
    absl::StrAppendFormat(&text, "  %4d", size);
    for (const Analysis& x : analyses) {
      auto it = x.arches.size_counts.find(size);
      absl::StrAppendFormat(&text, "  %*d", static_cast<int>(x.source.size()),
                            it == x.arches.size_counts.end() ? 0 : it->second);
    }
    absl::StrAppend(&text, "\n");
  }
  return text;
}

std::string Summary(const sim::Bed& bed, const std::vector<Analysis>& analyses,
                    const ArchesOptions& o) {
  if (o.format == "csv") return Csv(bed, analyses);
  if (o.format == "json") return Json(bed, analyses);
  return Table(bed, analyses, o.tolerance);
}

absl::Status CheckSupportsFlag(absl::string_view supports) {
  if (supports.empty() || supports == kRecorded || supports == kGeometric || supports == "both")
    return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "--supports: '", supports, "' is not one of recorded, geometric, both"));
}

// Why the file's recorded supports cannot serve the bed; "" when they can.
std::string RecordedUnusable(const Packing& p, const sim::Bed& bed, const std::string& path) {
  if (!p.supports) {
    return absl::StrCat(path, " records no supports (no support1, support2 columns in its "
                              "Properties); --supports geometric finds them from the geometry");
  }
  if (p.dim != bed.dim()) {
    return absl::StrCat(path, " records 3D supports, but --dim 2 projects the packing on x-z; "
                              "drop --dim or use --supports geometric");
  }
  return "";
}

// The pictured analysis' title.
std::string PictureTitle(const std::string& path, const sim::Bed& bed, const Analysis& x) {
  const int n = x.arches.arches;
  std::string title = absl::StrCat(path, ": ", bed.size(), " particles, ", n,
                                   n == 1 ? " arch" : " arches", " (", x.source, " supports)");
  if (bed.dim() == 3) absl::StrAppend(&title, " (3D, projected on x-z)");
  return title;
}

// The analyses --supports asks for, recorded first, into `analyses`; the
// exit code: 0, 2 for bad input (no usable record, a bed the geometric rule
// refuses), 1 for a record that breaks the conventions.
int RunAnalyses(const ArchesOptions& o, const Packing& packing, const sim::Bed& bed,
                std::vector<Analysis>& analyses) {
  const std::string unusable = RecordedUnusable(packing, bed, o.packing);
  const std::string mode =
      !o.supports.empty() ? o.supports : unusable.empty() ? kRecorded : kGeometric;
  if (mode == kRecorded || mode == "both") {
    if (!unusable.empty()) {
      return ReportBadInput(kCommand, absl::StrCat("--supports ", mode, ": ", unusable));
    }
    sim::Supports recorded{.dim = bed.dim(), .of = *packing.supports};
    if (absl::Status st = sim::ValidateSupports(recorded); !st.ok()) {
      absl::FPrintF(stderr,
                    "tapsim arches: %s: the recorded supports are invalid: %s (particles are "
                    "numbered from 0 in line order)\n",
                    o.packing, st.message());
      return 1;
    }
    analyses.push_back(Analyse(kRecorded, std::move(recorded)));
  }
  if (mode == kGeometric || mode == "both") {
    absl::StatusOr<sim::Supports> geometric =
        sim::GeometricSupports(bed, sim::GeometricOptions{.contact_tolerance = o.tolerance});
    if (!geometric.ok()) {
      return ReportBadInput(kCommand, absl::StrCat(o.packing, ": ", geometric.status().message()));
    }
    analyses.push_back(Analyse(kGeometric, *std::move(geometric)));
  }
  if (!o.link_cuts.empty()) {
    std::vector<Analysis> with_cuts;
    for (Analysis& full : analyses) {
      std::vector<Analysis> cuts;
      for (double h : o.link_cuts) {
        Analysis cut = Analyse(absl::StrCat(full.source, "-h", ShortestDouble(h)),
                               sim::WithoutHighMutualLinks(bed, full.supports, h));
        cut.stable = full.stable;  // the cut leaves arches out, not supports
        cuts.push_back(std::move(cut));
      }
      with_cuts.push_back(std::move(full));
      for (Analysis& cut : cuts) with_cuts.push_back(std::move(cut));
    }
    analyses = std::move(with_cuts);
  }
  return 0;
}

std::string Percent(double fraction) { return absl::StrFormat("%.3g%%", 100 * fraction); }

// Refuses a bed with a coordinate out of range or two particles overlapping
// deeper than --max-overlap, naming the file's lines.
absl::Status CheckGeometry(const ArchesOptions& o, const Packing& packing, const sim::Bed& bed) {
  auto line = [&](int i) { return i < static_cast<int>(packing.line.size()) ? packing.line[i] : 0; };
  if (int i = sim::FirstBadCoordinate(bed); i >= 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s:%d: a coordinate is beyond +-%s d (or the radius is): not a packing this can read",
        o.packing, line(i), ShortestDouble(sim::kMaxCoordinate)));
  }
  absl::StatusOr<std::optional<sim::Overlap>> deep = sim::FindDeepOverlap(bed, o.max_overlap);
  if (!deep.ok()) return absl::InvalidArgumentError(absl::StrCat(o.packing, ": ", deep.status().message()));
  if (!deep->has_value()) return absl::OkStatus();
  const sim::Overlap& x = **deep;
  return absl::InvalidArgumentError(absl::StrFormat(
      "%s:%d: the particle overlaps the one on line %d by %s d (%s of the smaller diameter; "
      "--max-overlap is %s): not a packing of %s particles",
      o.packing, line(x.i), line(x.j), absl::StrFormat("%.3g", x.depth), Percent(x.relative),
      Percent(o.max_overlap), bed.dim() == 2 ? "disk" : "sphere"));
}

}  // namespace

int ArchesCommand(const ArchesOptions& o, std::FILE* out) {
  if (absl::Status st = CheckFormat(o.format); !st.ok()) return ReportBadInput(kCommand, st.message());
  if (absl::Status st = CheckSupportsFlag(o.supports); !st.ok())
    return ReportBadInput(kCommand, st.message());
  if (!(o.tolerance >= 0) || !std::isfinite(o.tolerance)) {
    return ReportBadInput(kCommand, absl::StrCat("--tolerance: want a finite number >= 0, got ",
                                                 ShortestDouble(o.tolerance)));
  }
  if (!(o.max_overlap >= 0) || !std::isfinite(o.max_overlap)) {
    return ReportBadInput(kCommand, absl::StrCat("--max-overlap: want a finite number >= 0, got ",
                                                 ShortestDouble(o.max_overlap)));
  }
  if (static_cast<int>(o.link_cuts.size()) > kMaxLinkCuts) {
    return ReportBadInput(kCommand, absl::StrCat("--link-cut: at most ", kMaxLinkCuts,
                                                 " heights, got ", o.link_cuts.size()));
  }
  for (double h : o.link_cuts) {
    if (!(h >= 0) || !std::isfinite(h)) {
      return ReportBadInput(
          kCommand,
          absl::StrCat("--link-cut: want finite heights >= 0 (in d), got ", ShortestDouble(h)));
    }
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
  if (absl::Status st = CheckGeometry(o, *packing, *bed); !st.ok())
    return ReportBadInput(kCommand, st.message());

  std::vector<Analysis> analyses;
  if (int code = RunAnalyses(o, *packing, *bed, analyses); code != 0) return code;
  absl::FPrintF(out, "%s", Summary(*bed, analyses, o));
  std::fflush(out);
  if (!o.picture.empty()) {
    const Analysis& shown = analyses.front();  // with both: the recorded supports
    if (absl::Status st = report::WritePackingPicture(*bed, shown.supports, shown.arches,
                                              PictureTitle(o.packing, *bed, shown), o.picture);
        !st.ok()) {
      absl::FPrintF(stderr, "tapsim arches: %s\n", st.message());
      return 1;
    }
  }
  return 0;
}

}  // namespace tapsim::client
