#include "report/paper_values.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "report/paper_values_data.h"
#include "util/status_macros.h"

namespace tapsim::report {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

const Value* Field(const Struct& s, const std::string& name) {
  auto it = s.fields().find(name);
  return it == s.fields().end() ? nullptr : &it->second;
}

absl::StatusOr<std::string> Text(const Struct& s, const std::string& name,
                                 const std::string& where) {
  const Value* v = Field(s, name);
  if (v == nullptr || v->kind_case() != Value::kStringValue) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": \"", name, "\" is not a string"));
  }
  return v->string_value();
}

// A number field, or NaN when absent.
absl::StatusOr<double> OptionalNumber(const Struct& s, const std::string& name,
                                      const std::string& where) {
  const Value* v = Field(s, name);
  if (v == nullptr) return QuotedNumber::kNaN;
  if (v->kind_case() != Value::kNumberValue) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": \"", name, "\" is not a number"));
  }
  return v->number_value();
}

absl::StatusOr<PaperFigure> ParseFigure(const Struct& f, size_t index) {
  const std::string where = absl::StrCat("figures[", index, "]");
  PaperFigure fig;
  TAPSIM_ASSIGN_OR_RETURN(fig.id, Text(f, "id", where));
  TAPSIM_ASSIGN_OR_RETURN(double number, OptionalNumber(f, "number", where));
  fig.number = std::isnan(number) ? 0 : static_cast<int>(number);
  TAPSIM_ASSIGN_OR_RETURN(fig.caption, Text(f, "caption", where));
  TAPSIM_ASSIGN_OR_RETURN(fig.x, Text(f, "x", where));
  TAPSIM_ASSIGN_OR_RETURN(fig.y, Text(f, "y", where));
  const Value* series = Field(f, "series");
  if (series == nullptr || series->kind_case() != Value::kListValue ||
      series->list_value().values().empty()) {
    return absl::InvalidArgumentError(absl::StrCat(where, " (", fig.id, "): no series"));
  }
  for (const Value& v : series->list_value().values()) {
    if (v.kind_case() != Value::kStructValue) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": a series is not an object"));
    }
    PaperSeries s;
    TAPSIM_ASSIGN_OR_RETURN(s.model, Text(v.struct_value(), "model", where));
    TAPSIM_ASSIGN_OR_RETURN(s.preset, Text(v.struct_value(), "preset", where));
    TAPSIM_ASSIGN_OR_RETURN(s.marker, Text(v.struct_value(), "marker", where));
    fig.series.push_back(std::move(s));
  }
  if (const Value* says = Field(f, "paper_says"); says != nullptr) {
    for (const Value& v : says->list_value().values()) fig.paper_says.push_back(v.string_value());
  }
  return fig;
}

absl::StatusOr<QuotedNumber> ParseQuoted(const Struct& q, size_t index) {
  const std::string where = absl::StrCat("quoted[", index, "]");
  QuotedNumber n;
  TAPSIM_ASSIGN_OR_RETURN(n.id, Text(q, "id", where));
  TAPSIM_ASSIGN_OR_RETURN(n.figure, Text(q, "figure", where));
  TAPSIM_ASSIGN_OR_RETURN(n.what, Text(q, "what", where));
  // Numbers with a tolerance name it "tolerance_kind"; the rest "kind".
  const std::string kind_field = Field(q, "tolerance_kind") != nullptr ? "tolerance_kind" : "kind";
  TAPSIM_ASSIGN_OR_RETURN(n.kind, Text(q, kind_field, absl::StrCat(where, " (", n.id, ")")));
  if (std::find(std::begin(kQuotedKinds), std::end(kQuotedKinds), n.kind) ==
      std::end(kQuotedKinds)) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, " (", n.id, "): unknown kind \"", n.kind, "\""));
  }
  TAPSIM_ASSIGN_OR_RETURN(n.paper, OptionalNumber(q, "paper", where));
  TAPSIM_ASSIGN_OR_RETURN(n.tolerance, OptionalNumber(q, "tolerance", where));
  TAPSIM_ASSIGN_OR_RETURN(n.low, OptionalNumber(q, "paper_low", where));
  TAPSIM_ASSIGN_OR_RETURN(n.high, OptionalNumber(q, "paper_high", where));
  TAPSIM_ASSIGN_OR_RETURN(double points, OptionalNumber(q, "tolerance_points", where));
  n.tolerance_points = std::isnan(points) ? 0 : static_cast<int>(points);
  if (Field(q, "paper_text") != nullptr) {
    TAPSIM_ASSIGN_OR_RETURN(n.paper_text, Text(q, "paper_text", where));
  }
  const bool needs_tolerance = n.kind == "absolute";
  if (needs_tolerance && (std::isnan(n.paper) || std::isnan(n.tolerance))) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, " (", n.id, "): absolute needs paper and tolerance"));
  }
  if (n.kind == "range" && (std::isnan(n.low) || std::isnan(n.high))) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, " (", n.id, "): range needs paper_low and paper_high"));
  }
  return n;
}

}  // namespace

absl::StatusOr<PaperValues> ParsePaperValues(std::string_view json) {
  Struct root;
  const auto st = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &root);
  if (!st.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("paper values: not JSON: ", std::string(st.message())));
  }
  PaperValues out;
  if (const Value* v = Field(root, "source"); v != nullptr) out.source = v->string_value();
  const Value* figures = Field(root, "figures");
  const Value* quoted = Field(root, "quoted");
  if (figures == nullptr || quoted == nullptr) {
    return absl::InvalidArgumentError("paper values: want \"figures\" and \"quoted\" lists");
  }
  size_t i = 0;
  for (const Value& v : figures->list_value().values()) {
    TAPSIM_ASSIGN_OR_RETURN(PaperFigure f, ParseFigure(v.struct_value(), i++));
    out.figures.push_back(std::move(f));
  }
  i = 0;
  for (const Value& v : quoted->list_value().values()) {
    TAPSIM_ASSIGN_OR_RETURN(QuotedNumber q, ParseQuoted(v.struct_value(), i++));
    if (FindFigure(out, q.figure) == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("quoted ", q.id, ": no figure \"", q.figure, "\""));
    }
    out.quoted.push_back(std::move(q));
  }
  return out;
}

std::string_view EmbeddedPaperValuesJson() {
  const embedded::EmbeddedFile* f = embedded::FindFile("paper_values.json");
  return f == nullptr ? std::string_view() : f->data;
}

absl::StatusOr<PaperValues> EmbeddedPaperValues() {
  static const auto* const kParsed =
      new absl::StatusOr<PaperValues>(ParsePaperValues(EmbeddedPaperValuesJson()));
  return *kParsed;
}

const PaperFigure* FindFigure(const PaperValues& paper, std::string_view id) {
  for (const PaperFigure& f : paper.figures) {
    if (f.id == id) return &f;
  }
  return nullptr;
}

}  // namespace tapsim::report
