#include "report/reproduce_writer.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "report/text_file.h"
#include "util/status_macros.h"

namespace tapsim::report {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

constexpr char kRules[] =
    "Verdicts, by the tolerance kind of each entry (report/paper_values.json, fixed before any "
    "run was looked at): absolute: agree when |ours - paper| <= tolerance + 2 sigma (sigma: "
    "ours' standard error; for a minimum's position, half the grid step); range: agree when "
    "every value lies in [low, high] within 2 sigma; ordering: agree when the named model lies "
    "above the other(s) at every compared epsilon (model D's measured epsilon interpolated "
    "linearly); positive: agree when ours exceeds 0 by 2 sigma; same-point: agree when the two "
    "grid points are at most the tolerance apart; different-point: agree when they differ. "
    "n/a: the model was not run, or the value could not be computed.";

Value Str(const std::string& s) {
  Value v;
  v.set_string_value(s);
  return v;
}

Value NumberOrNull(double d) {
  Value v;
  if (std::isfinite(d)) {
    v.set_number_value(d);
  } else {
    v.set_null_value(google::protobuf::NULL_VALUE);
  }
  return v;
}

std::string Seconds(double s) {
  if (!std::isfinite(s)) return "unfinished";
  return absl::StrFormat("%.1f s", s);
}

std::string HtmlEscape(const std::string& s) {
  return absl::StrReplaceAll(s, {{"&", "&amp;"}, {"<", "&lt;"}, {">", "&gt;"}, {"\"", "&quot;"}});
}

std::string MdCell(const std::string& s) { return absl::StrReplaceAll(s, {{"|", "\\|"}}); }

std::string ProvenanceLine(const ModelResult& m) {
  return absl::StrCat(m.run.run, " (model ", m.model, ", preset ", m.preset, ", spec hash ",
                      m.run.spec_hash.substr(0, 16), ", seed ", m.run.seed, ", ",
                      m.run.code_version, ", ", Seconds(m.run.wall_seconds), ")");
}

std::vector<const ModelResult*> ModelsOf(const ReproduceReport& r, const std::string& fig) {
  std::vector<const ModelResult*> out;
  for (const ModelResult& m : r.input.models) {
    for (const std::string& f : m.figures) {
      if (f == fig) out.push_back(&m);
    }
  }
  return out;
}

// Whether each model's phi(epsilon) falls to a minimum and rises again
// (CheckMinimumThenRise), one line each.
std::string ShapeLines(const ReproduceReport& r) {
  std::string out = absl::StrCat(
      "phi(epsilon) falls to a minimum inside the range and rises again when both ends stand "
      "above the minimum by more than ",
      kShapeSigmas, " combined standard errors (as reproduce/check-shape.awk):\n\n");
  for (const ModelResult& m : r.input.models) {
    std::vector<double> phi, err;
    for (const ReproducePoint& p : m.points) {
      phi.push_back(p.phi);
      err.push_back(p.phi_err);
    }
    const ShapeCheck c = CheckMinimumThenRise(phi, err);
    if (c.minimum < 0) continue;
    absl::StrAppendFormat(&out, "- model %s: minimum phi %.4f at epsilon %.3g; %s, %s, %s: %s\n",
                          m.model, phi[c.minimum], m.points[c.minimum].epsilon,
                          c.interior ? "inside the range" : "at an end of the range",
                          c.falls ? "falls to it" : "no significant fall",
                          c.rises ? "rises after it" : "no significant rise",
                          c.ok() ? "the paper's shape" : "not the paper's shape at this size");
  }
  return out;
}

}  // namespace

ReproduceReport BuildReproduceReport(const PaperValues& paper, ReproduceInput input) {
  ReproduceReport r;
  r.rows = QuotedRows(paper, input);
  r.figures = ReportFigures(paper, input);
  r.input = std::move(input);
  return r;
}

std::string ReportJson(const ReproduceReport& report) {
  const ReproduceInput& in = report.input;
  Struct root;
  auto& f = *root.mutable_fields();
  f["name"] = Str(in.name);
  f["scale"] = Str(in.scale);
  f["created"] = Str(in.created);
  f["code_version"] = Str(in.code_version);
  f["server"] = Str(in.server);
  Value runs;
  for (const ModelResult& m : in.models) {
    Value run;
    auto& rf = *run.mutable_struct_value()->mutable_fields();
    rf["run"] = Str(m.run.run);
    rf["spec_hash"] = Str(m.run.spec_hash);
    rf["seed"] = NumberOrNull(static_cast<double>(m.run.seed));
    rf["code_version"] = Str(m.run.code_version);
    rf["wall_seconds"] = NumberOrNull(m.run.wall_seconds);
    rf["model"] = Str(m.model);
    rf["preset"] = Str(m.preset);
    rf["state"] = Str(m.run.state);
    Value figs;
    for (const std::string& fig : m.figures) *figs.mutable_list_value()->add_values() = Str(fig);
    figs.mutable_list_value();
    rf["figures"] = figs;
    // Beyond the contract's fields: the points behind the figures.
    Value points;
    for (const ReproducePoint& p : m.points) {
      Value point;
      auto& pf = *point.mutable_struct_value()->mutable_fields();
      pf["epsilon"] = NumberOrNull(p.epsilon);
      pf["epsilon_err"] = NumberOrNull(p.epsilon_err);
      pf["gamma"] = NumberOrNull(p.gamma);
      pf["expansion"] = NumberOrNull(p.expansion);
      pf["expansion_sd"] = NumberOrNull(p.expansion_sd);
      pf["phi"] = NumberOrNull(p.phi);
      pf["phi_err"] = NumberOrNull(p.phi_err);
      pf["phi_half"] = NumberOrNull(p.phi_half);
      pf["phi_half_err"] = NumberOrNull(p.phi_half_err);
      pf["arches"] = NumberOrNull(p.arches);
      pf["arches_err"] = NumberOrNull(p.arches_err);
      pf["mean_arch_size"] = NumberOrNull(p.mean_arch_size);
      pf["mean_arch_size_err"] = NumberOrNull(p.mean_arch_size_err);
      *points.mutable_list_value()->add_values() = point;
    }
    points.mutable_list_value();
    rf["points"] = points;
    *runs.mutable_list_value()->add_values() = run;
  }
  runs.mutable_list_value();
  f["runs"] = runs;
  Value rows;
  for (const QuotedRow& q : report.rows) {
    Value row;
    auto& rf = *row.mutable_struct_value()->mutable_fields();
    rf["id"] = Str(q.id);
    rf["figure"] = Str(q.figure);
    rf["what"] = Str(q.what);
    rf["paper"] = Str(q.paper);
    rf["ours"] = Str(q.ours);
    rf["error"] = Str(q.error);
    rf["verdict"] = Str(q.verdict);
    rf["why"] = Str(q.why);
    *rows.mutable_list_value()->add_values() = row;
  }
  rows.mutable_list_value();
  f["rows"] = rows;
  std::string out;
  google::protobuf::util::JsonPrintOptions opt;
  opt.add_whitespace = true;
  opt.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(root, &out, opt);
  return out;
}

std::string ReportMarkdown(const PaperValues& paper, const ReproduceReport& report) {
  const ReproduceInput& in = report.input;
  std::string md =
      absl::StrCat("# The paper reproduced: ", in.name, "\n\n", paper.source,
                   ", reproduced by `tapsim reproduce --scale ", in.scale, "` (", in.code_version,
                   ", server: ", in.server, ", created ", in.created, ").\n\n");
  absl::StrAppend(&md, "## Quoted numbers\n\n", kRules, "\n\n",
                  "| id | figure | what | paper | ours | error | verdict | why |\n",
                  "|---|---|---|---|---|---|---|---|\n");
  for (const QuotedRow& q : report.rows) {
    absl::StrAppend(&md, "| ", MdCell(q.id), " | ", q.figure, " | ", MdCell(q.what), " | ",
                    MdCell(q.paper), " | ", MdCell(q.ours), " | ", MdCell(q.error), " | ",
                    q.verdict, " | ", MdCell(q.why), " |\n");
  }
  absl::StrAppend(&md, "\n## Shapes\n\n", ShapeLines(report), "\n## Figures\n\n");
  for (const ReportFigure& f : report.figures) {
    absl::StrAppend(&md, "### ", f.id, "\n\n![", f.id, "](", f.id, ".png)\n\n", f.caption,
                    " Files: ", f.id, ".png, ", f.id, ".svg, ", f.id, ".pdf.\n\n");
    if (const PaperFigure* pf = FindFigure(paper, f.id); pf != nullptr) {
      for (const std::string& s : pf->paper_says) absl::StrAppend(&md, "- The paper: ", s, "\n");
    }
    for (const ModelResult* m : ModelsOf(report, f.id)) {
      absl::StrAppend(&md, "- Run: ", ProvenanceLine(*m), "\n");
    }
    absl::StrAppend(&md, "\n");
  }
  absl::StrAppend(&md,
                  "## Runs\n\n| run | model | preset | spec hash | seed | code version | "
                  "wall time | figures |\n|---|---|---|---|---|---|---|---|\n");
  for (const ModelResult& m : in.models) {
    absl::StrAppend(&md, "| ", m.run.run, " | ", m.model, " | ", m.preset, " | ", m.run.spec_hash,
                    " | ", m.run.seed, " | ", m.run.code_version, " | ",
                    Seconds(m.run.wall_seconds), " | ", absl::StrJoin(m.figures, ", "), " |\n");
  }
  return md;
}

std::string ReportHtml(const PaperValues& paper, const ReproduceReport& report,
                       const std::vector<std::string>& pngs) {
  const ReproduceInput& in = report.input;
  std::string h = absl::StrCat(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>",
      HtmlEscape(in.name),
      ": the paper reproduced</title>\n<style>\n"
      "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\n"
      "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;padding:3px 6px;"
      "vertical-align:top}\n.agree{background:#e3f5e1}.disagree{background:#fbe3e0}"
      ".na{color:#777}\nfigure{margin:2em 0}img{max-width:100%}figcaption{font-size:90%}\n"
      "</style></head><body>\n<h1>The paper reproduced: ",
      HtmlEscape(in.name), "</h1>\n<p>", HtmlEscape(paper.source),
      "; <code>tapsim reproduce --scale ", HtmlEscape(in.scale), "</code>, ",
      HtmlEscape(in.code_version), ", server ", HtmlEscape(in.server), ", created ",
      HtmlEscape(in.created), ".</p>\n<h2>Quoted numbers</h2>\n<p>", HtmlEscape(kRules),
      "</p>\n<table><tr><th>id</th><th>figure</th><th>what</th><th>paper</th><th>ours</th>"
      "<th>error</th><th>verdict</th><th>why</th></tr>\n");
  for (const QuotedRow& q : report.rows) {
    const std::string cls = q.verdict == "n/a" ? "na" : q.verdict;
    absl::StrAppend(&h, "<tr class=\"", cls, "\"><td>", HtmlEscape(q.id), "</td><td>",
                    HtmlEscape(q.figure), "</td><td>", HtmlEscape(q.what), "</td><td>",
                    HtmlEscape(q.paper), "</td><td>", HtmlEscape(q.ours), "</td><td>",
                    HtmlEscape(q.error), "</td><td>", HtmlEscape(q.verdict), "</td><td>",
                    HtmlEscape(q.why), "</td></tr>\n");
  }
  absl::StrAppend(&h, "</table>\n<h2>Figures</h2>\n");
  for (size_t i = 0; i < report.figures.size(); ++i) {
    const ReportFigure& f = report.figures[i];
    absl::StrAppend(&h, "<figure id=\"", f.id, "\">\n");
    if (i < pngs.size()) {
      absl::StrAppend(&h, "<img alt=\"", f.id, "\" src=\"data:image/png;base64,",
                      absl::Base64Escape(pngs[i]), "\">\n");
    }
    absl::StrAppend(&h, "<figcaption>", HtmlEscape(f.caption), " (<a href=\"", f.id,
                    ".png\">PNG</a>, <a href=\"", f.id, ".svg\">SVG</a>, <a href=\"", f.id,
                    ".pdf\">PDF</a>)<ul>\n");
    if (const PaperFigure* pf = FindFigure(paper, f.id); pf != nullptr) {
      for (const std::string& s : pf->paper_says) {
        absl::StrAppend(&h, "<li>The paper: ", HtmlEscape(s), "</li>\n");
      }
    }
    for (const ModelResult* m : ModelsOf(report, f.id)) {
      absl::StrAppend(&h, "<li>Run: ", HtmlEscape(ProvenanceLine(*m)), "</li>\n");
    }
    absl::StrAppend(&h, "</ul></figcaption></figure>\n");
  }
  absl::StrAppend(&h,
                  "<h2>Runs</h2>\n<table><tr><th>run</th><th>model</th><th>preset</th>"
                  "<th>spec hash</th><th>seed</th><th>code version</th><th>wall time</th>"
                  "<th>figures</th></tr>\n");
  for (const ModelResult& m : in.models) {
    absl::StrAppend(&h, "<tr><td>", HtmlEscape(m.run.run), "</td><td>", HtmlEscape(m.model),
                    "</td><td>", HtmlEscape(m.preset), "</td><td><code>",
                    HtmlEscape(m.run.spec_hash), "</code></td><td>", m.run.seed, "</td><td>",
                    HtmlEscape(m.run.code_version), "</td><td>", Seconds(m.run.wall_seconds),
                    "</td><td>", HtmlEscape(absl::StrJoin(m.figures, ", ")), "</td></tr>\n");
  }
  absl::StrAppend(&h, "</table>\n</body></html>\n");
  return h;
}

absl::Status WriteReproduceReport(const std::string& dir, const PaperValues& paper,
                                  const ReproduceReport& report) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return absl::PermissionDeniedError(
        absl::StrCat("cannot create the folder '", dir, "': ", ec.message()));
  }
  std::vector<std::string> pngs;
  for (const ReportFigure& f : report.figures) {
    for (const char* ext : {"png", "svg", "pdf"}) {
      TAPSIM_ASSIGN_OR_RETURN(std::string bytes, RenderFigure(f.figure, ext));
      TAPSIM_RETURN_IF_ERROR(WriteTextFile(absl::StrCat(dir, "/", f.id, ".", ext), bytes));
      if (std::string(ext) == "png") pngs.push_back(std::move(bytes));
    }
  }
  TAPSIM_RETURN_IF_ERROR(WriteTextFile(dir + "/report.json", ReportJson(report)));
  TAPSIM_RETURN_IF_ERROR(WriteTextFile(dir + "/report.md", ReportMarkdown(paper, report)));
  return WriteTextFile(dir + "/index.html", ReportHtml(paper, report, pngs));
}

}  // namespace tapsim::report
