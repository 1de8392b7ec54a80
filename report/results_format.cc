#include "report/results_format.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/util/json_util.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/json.h"
#include "sim/geometry/container.h"
#include "sim/sweep/statistics.h"
#include "util/format.h"

namespace tapsim::report {
namespace {

std::string Num(double v) { return std::isnan(v) ? "" : ShortestDouble(v); }

std::vector<std::string> SummaryFields(const sim::PointSummary& p) {
  return {absl::StrCat(p.point),
          Num(p.epsilon.mean),
          Num(p.epsilon.err),
          Num(p.expansion),
          Num(p.gamma),
          Num(p.phi.mean),
          Num(p.phi.err),
          Num(p.phi_half.mean),
          Num(p.phi_half.err),
          Num(p.arches.mean),
          Num(p.arches.err),
          Num(p.mean_arch_size.mean),
          Num(p.mean_arch_size.err),
          Num(p.in_arches.mean),
          absl::StrCat(p.samples),
          absl::StrCat(p.capped_taps),
          p.phi.blocks > 0 ? absl::StrCat(p.phi.blocks) : "",
          p.phi.blocks > 0 ? (p.phi.converged ? "1" : "0") : ""};
}

std::vector<std::string> SampleFields(const sim::Sample& s) {
  return {absl::StrCat(s.point), absl::StrCat(s.tap), Num(s.epsilon),
          Num(s.expansion),      Num(s.phi),          Num(s.phi_half),
          Num(s.bed_height),     Num(s.cm_height),    Num(s.arches),
          Num(s.mean_arch_size), Num(s.in_arches),    absl::StrCat(s.deposition_sweeps),
          s.capped ? "1" : "0"};
}

std::vector<std::string> Split(const char* header) { return absl::StrSplit(header, ','); }

// Every CSV field is a number or empty, so it is its own JSON value (or null).
std::string JsonObject(const std::vector<std::string>& keys,
                       const std::vector<std::string>& csv_fields) {
  std::vector<std::string> parts;
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string& v = csv_fields[i];
    const bool null = v.empty() || v == "inf" || v == "-inf";  // JSON has no infinities
    parts.push_back(absl::StrCat(JsonQuote(keys[i]), ":", null ? "null" : v));
  }
  return absl::StrCat("{", absl::StrJoin(parts, ","), "}");
}

std::string PlusMinus(const sim::Estimate& e, int digits) {
  if (std::isnan(e.mean)) return "-";
  if (std::isnan(e.err)) return absl::StrFormat("%.*f +- n/a", digits, e.mean);
  return absl::StrFormat("%.*f +- %.*f", digits, e.mean, digits, e.err);
}

// The blocks of phi's error, "?" after them where it has not converged.
std::string Blocks(const sim::Estimate& e) {
  if (e.blocks <= 0 || std::isnan(e.err)) return "-";
  return absl::StrCat(e.blocks, e.converged ? "" : "?");
}

}  // namespace

const char kSummaryCsvHeader[] =
    "point,epsilon,epsilon_err,expansion,gamma,phi,phi_err,phi_half,phi_half_err,arches,arches_err,"
    "mean_arch_size,mean_arch_size_err,in_arches,samples,capped_taps,phi_blocks,phi_converged";
const char kSamplesCsvHeader[] =
    "point,tap,epsilon,expansion,phi,phi_half,bed_height,cm_height,arches,mean_arch_size,in_arches,"
    "deposition_sweeps,capped";

std::string SummaryCsv(const std::vector<sim::PointSummary>& points) {
  std::string out = absl::StrCat(kSummaryCsvHeader, "\n");
  for (const auto& p : points) absl::StrAppend(&out, absl::StrJoin(SummaryFields(p), ","), "\n");
  return out;
}

std::string SamplesCsv(const std::vector<sim::Sample>& samples) {
  std::string out = absl::StrCat(kSamplesCsvHeader, "\n");
  for (const auto& s : samples) absl::StrAppend(&out, absl::StrJoin(SampleFields(s), ","), "\n");
  return out;
}

std::string SummaryTable(const sim::SweepSpec& spec, const std::vector<sim::PointSummary>& points) {
  bool arches = false;
  for (const auto& p : points) arches |= !std::isnan(p.arches.mean);
  // Model D is tapped by Gamma and measures epsilon (with an error); A-C set both.
  const bool measured = spec.model == sim::ModelKind::kD;
  std::string out =
      measured ? absl::StrFormat("%5s  %8s  %-19s  %-19s  %-19s  %7s  %6s", "point", "Gamma",
                                 "epsilon (measured)", "phi", "phi_half", "samples", "blocks")
               : absl::StrFormat("%5s  %8s  %8s  %-19s  %-19s  %7s  %6s", "point", "epsilon", "A",
                                 "phi", "phi_half", "samples", "blocks");
  if (arches) absl::StrAppendFormat(&out, "  %-15s  %-15s", "arches", "mean_arch_size");
  out += "\n";
  for (const auto& p : points) {
    if (measured) {
      absl::StrAppendFormat(&out, "%5d  %8.4f  %-19s  %-19s  %-19s  %7d  %6s", p.point, p.gamma,
                            PlusMinus(p.epsilon, 4), PlusMinus(p.phi, 5), PlusMinus(p.phi_half, 5),
                            p.samples, Blocks(p.phi));
    } else {
      absl::StrAppendFormat(&out, "%5d  %8.4f  %8.4f  %-19s  %-19s  %7d  %6s", p.point,
                            p.epsilon.mean, p.expansion, PlusMinus(p.phi, 5),
                            PlusMinus(p.phi_half, 5), p.samples, Blocks(p.phi));
    }
    if (arches) {
      absl::StrAppendFormat(&out, "  %-15s  %-15s", PlusMinus(p.arches, 2),
                            PlusMinus(p.mean_arch_size, 3));
    }
    if (p.capped_taps > 0) absl::StrAppendFormat(&out, "  (%d capped)", p.capped_taps);
    out += "\n";
  }
  bool unconverged = false;
  for (const auto& p : points) unconverged |= Blocks(p.phi).back() == '?';
  if (unconverged) {
    out += "blocks: of phi's blocking error; '?': not converged (no plateau), the error may be "
           "too small\n";
  }
  return out;
}

std::vector<std::string> PrecisionWarnings(const std::vector<sim::PointSummary>& points) {
  std::vector<std::string> na, unconverged;
  int fewest = 0;
  for (const auto& p : points) {
    if (std::isnan(p.phi.mean)) continue;
    if (std::isnan(p.phi.err)) {
      fewest = na.empty() ? p.phi.n : std::min(fewest, p.phi.n);
      na.push_back(absl::StrCat(p.point));
    } else if (p.phi.blocks > 0 && !p.phi.converged) {
      unconverged.push_back(absl::StrCat(p.point));
    }
  }
  std::vector<std::string> out;
  const auto points_word = [](const std::vector<std::string>& v) {
    return absl::StrCat(v.size() == 1 ? "point " : "points ", absl::StrJoin(v, ","));
  };
  if (!na.empty()) {
    out.push_back(absl::StrFormat(
        "%s: phi rests on as few as %d measured tap%s, fewer than the %d an error bar needs: "
        "its error is n/a (more --average taps, or a smaller --every)",
        points_word(na), fewest, fewest == 1 ? "" : "s", sim::kMinSamplesForError));
  }
  if (!unconverged.empty()) {
    out.push_back(absl::StrFormat(
        "%s: the blocking error of phi has not converged (no plateau): it may be too small "
        "(more --average taps)",
        points_word(unconverged)));
  }
  return out;
}

std::string SpecJson(const tapsim::v1::SweepSpec& spec) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string json;
  // Cannot fail for a message without Any fields.
  (void)google::protobuf::util::MessageToJsonString(spec, &json, options);
  return json;
}

std::string SpecJson(const sim::SweepSpec& spec) { return SpecJson(wire::ToProto(spec)); }

std::string ResultsJson(const tapsim::v1::SweepSpec& spec,
                        const std::vector<sim::PointSummary>& points,
                        const std::vector<sim::Sample>* samples) {
  const std::vector<std::string> pkeys = Split(kSummaryCsvHeader);
  std::vector<std::string> rows;
  for (const auto& p : points) rows.push_back(JsonObject(pkeys, SummaryFields(p)));
  std::string out =
      absl::StrCat("{\"spec\":", SpecJson(spec), ",\"points\":[", absl::StrJoin(rows, ","), "]");
  if (samples != nullptr) {
    const std::vector<std::string> skeys = Split(kSamplesCsvHeader);
    std::vector<std::string> srows;
    for (const auto& s : *samples) srows.push_back(JsonObject(skeys, SampleFields(s)));
    absl::StrAppend(&out, ",\"samples\":[", absl::StrJoin(srows, ","), "]");
  }
  return out + "}\n";
}

std::string ResultsJson(const sim::SweepSpec& spec, const std::vector<sim::PointSummary>& points,
                        const std::vector<sim::Sample>* samples) {
  return ResultsJson(wire::ToProto(spec), points, samples);
}

std::string FigureTitle(const sim::SweepSpec& spec, const FigureSource& source) {
  const sim::Container& c = spec.container;
  std::string title;
  if (!source.run.empty()) {
    title = source.run;
    if (!source.label.empty()) absl::StrAppend(&title, " \"", source.label, "\"");
    title += ": ";
  }
  absl::StrAppend(
      &title, "model ", sim::ModelName(spec.model), ", ", spec.particles,
      c.dim == 2 ? " disks, W = " : " spheres, W \u00d7 D = ",
      c.dim == 2 ? ShortestDouble(c.width)
                 : absl::StrCat(ShortestDouble(c.width), " \u00d7 ", ShortestDouble(c.depth)),
      " d, ", sim::BoundaryName(c.boundary),
      spec.protocol == sim::Protocol::kAnnealing ? ", annealing" : "",
      spec.preset.empty() ? "" : absl::StrCat(" (from ", spec.preset, ")"));
  return title;
}

Figure ResultsFigure(const sim::SweepSpec& spec, const std::vector<sim::PointSummary>& points,
                     const FigureSource& source) {
  Figure fig;
  fig.title = FigureTitle(spec, source);
  // Greek letters in UTF-8 (cairo draws them from the system's sans font).
  fig.x_label = spec.model == sim::ModelKind::kD
                    ? "tap intensity \u03b5 (measured), from \u0393 = z\u2080\u03c9\u00b2/g"
                    : "tap intensity \u03b5 = \u221a(A \u2212 1)";
  fig.caption = absl::StrCat("error bars: \u00b11 standard error of the mean (blocking) over ",
                             sim::SamplesPerPoint(spec),
                             " measured taps a point; none where fewer than ",
                             sim::kMinSamplesForError, " taps");
  PlotSeries main, half, arches, size;
  main.label = "main window";
  half.label = "half-width window";
  for (const auto& p : points) {
    main.x.push_back(p.epsilon.mean);
    main.y.push_back(p.phi.mean);
    main.y_err.push_back(p.phi.err);
    half.x.push_back(p.epsilon.mean);
    half.y.push_back(p.phi_half.mean);
    half.y_err.push_back(p.phi_half.err);
    arches.x.push_back(p.epsilon.mean);
    arches.y.push_back(p.arches.mean);
    arches.y_err.push_back(std::isnan(p.arches.err) ? 0 : p.arches.err);
    size.x.push_back(p.epsilon.mean);
    size.y.push_back(p.mean_arch_size.mean);
    size.y_err.push_back(std::isnan(p.mean_arch_size.err) ? 0 : p.mean_arch_size.err);
  }
  fig.panels.push_back(PlotPanel{"packing fraction \u03c6", {main, half}});
  bool has_arches = false;
  for (double v : arches.y) has_arches |= !std::isnan(v);
  if (has_arches) {
    fig.panels.push_back(PlotPanel{"arches per tap", {arches}});
    fig.panels.push_back(PlotPanel{"mean arch size", {size}});
  }
  return fig;
}

}  // namespace tapsim::report
