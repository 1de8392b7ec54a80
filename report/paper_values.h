// What the paper (Pugnaloni et al., PRE 78, 051305, 2008) shows and quotes:
// report/paper_values.json, embedded in the binary and parsed here. The one
// source of the figures' axes, series and captions and of the quoted numbers
// with their tolerances, for `tapsim reproduce`'s report (and, read as JSON,
// the dashboard's paper panel).
//
//   absl::StatusOr<PaperValues> paper = EmbeddedPaperValues();
//   for (const QuotedNumber& q : paper->quoted) ...
#ifndef TAPSIM_REPORT_PAPER_VALUES_H_
#define TAPSIM_REPORT_PAPER_VALUES_H_

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace tapsim::report {

// One series of a figure: a model of the paper ("A", "B", "C2", "C3", "D"),
// the Table I preset it is run with, and the paper's marker for it
// ("circles", "squares", "diamonds").
struct PaperSeries {
  std::string model, preset, marker;
};

struct PaperFigure {
  std::string id;  // "fig1" .. "fig7"
  int number = 0;
  std::string caption, x, y;  // the paper's caption and axis names
  std::vector<PaperSeries> series;
  std::vector<std::string> paper_says;  // what its text says of the figure
};

// A number (or a statement) the paper quotes, with the rule that decides
// whether ours agrees. `kind` is one of: absolute (|ours - paper| within
// `tolerance`), ordering (`paper_text` names the model that must lie above),
// range ([low, high]), positive, same-point (within `tolerance_points` grid
// points), different-point.
struct QuotedNumber {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::string id, figure, what, kind;
  double paper = kNaN, tolerance = kNaN, low = kNaN, high = kNaN;
  int tolerance_points = 0;
  std::string paper_text;  // ordering, positive, different-point
};

struct PaperValues {
  std::string source;
  std::vector<PaperFigure> figures;
  std::vector<QuotedNumber> quoted;
};

// The tolerance kinds ParsePaperValues accepts.
inline constexpr std::string_view kQuotedKinds[] = {"absolute", "ordering",   "range",
                                                    "positive", "same-point", "different-point"};

// Parses paper_values.json. INVALID_ARGUMENT naming the entry when the JSON
// is malformed, a field is missing or a kind is unknown.
absl::StatusOr<PaperValues> ParsePaperValues(std::string_view json);
// The embedded file's text and its parse (parsed once; the file is checked
// by a unit test, so an error here is a build defect).
std::string_view EmbeddedPaperValuesJson();
absl::StatusOr<PaperValues> EmbeddedPaperValues();

// The figure with this id, or nullptr.
const PaperFigure* FindFigure(const PaperValues& paper, std::string_view id);

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_PAPER_VALUES_H_
