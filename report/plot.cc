// Figures drawn with cairo (see plot.h).
//
// Image size, in pixels (and in SVG "px" user units):
//   width  = figure.width_px
//   height = figure.panels.size() * figure.panel_height_px
// The title band (top) and the shared x-axis band (bottom) are carved out of
// that height, so every panel's frame has the same height. Both sizes must be
// positive and at most 32767, cairo's limit for image surfaces.
//
// Drawing rules:
// - Each axis range is the data range (error bars included), padded by 5% on
//   both sides; an axis without spread (one point, all values equal) is
//   centred on the value with a half-width of 10% of it (1 if it is zero); an
//   axis without data is [0, 1]. The x range is shared by all panels.
// - A panel whose series have labels gets a legend in its upper right corner;
//   the top of its y range is raised when needed so that no point lies under
//   the legend.
// - A point is skipped when x or y is not finite or beyond +-1e300; a line
//   through the points (`connect`) is broken at a skipped point. An error bar
//   that is not finite or beyond 1e300 is left out (the point stays).
// - Errors beyond plot.h's list: INVALID_ARGUMENT also for a negative error
//   bar and for a size outside the limits above.
// - Series colours come from the Okabe-Ito palette, by position in the panel.
#include "report/plot.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "report/cairo_file.h"
#include "util/status_macros.h"

namespace tapsim::report {
namespace {

// ---- Style (pixels) -------------------------------------------------------

constexpr int kMaxSurfacePx = 32767;
constexpr double kMaxAbsValue = 1e300;  // keeps every span finite
constexpr double kPadFraction = 0.05;
constexpr double kDegenerateHalfWidth = 0.1;  // relative to the value
constexpr size_t kMinTicks = 3;
constexpr size_t kMaxTicks = 50;

constexpr double kTickFontPx = 12;
constexpr double kLabelFontPx = 14;
constexpr double kTitleFontPx = 16;
constexpr double kLegendFontPx = 12;

constexpr double kOuterPadPx = 10;
constexpr double kTitleBandPx = 38;
constexpr double kPanelGapPx = 18;
constexpr double kRightMarginPx = 28;
constexpr double kTickLenPx = 5;
constexpr double kTickLabelGapPx = 4;
constexpr double kAxisLabelGapPx = 8;
constexpr double kXTickSpacingPx = 90;  // wanted distance between ticks
constexpr double kYTickSpacingPx = 55;

constexpr double kMarkerRadiusPx = 3.5;
constexpr double kCapHalfWidthPx = 3;
constexpr double kSeriesLineWidthPx = 1.5;
constexpr double kErrorLineWidthPx = 1.1;

constexpr double kLegendMarginPx = 8;  // from the frame
constexpr double kLegendPadPx = 6;
constexpr double kLegendRowPx = 18;
constexpr double kLegendSamplePx = 24;
constexpr double kLegendClearancePx = 12;  // between legend and data

struct Rgb {
  double r, g, b;
};

constexpr Rgb Hex(std::uint32_t rgb) {
  return {((rgb >> 16) & 0xff) / 255.0, ((rgb >> 8) & 0xff) / 255.0, (rgb & 0xff) / 255.0};
}

// Okabe & Ito, "Color Universal Design" (2008), colourblind-safe; their
// yellow is left out (too pale on white).
constexpr std::array<Rgb, 7> kPalette = {Hex(0x0072B2), Hex(0xD55E00), Hex(0x009E73), Hex(0xCC79A7),
                                         Hex(0xE69F00), Hex(0x56B4E9), Hex(0x000000)};
constexpr Rgb kInk = Hex(0x222222);
constexpr Rgb kGrid = Hex(0xE8E8E8);
constexpr Rgb kLegendEdge = Hex(0xA0A0A0);

// ---- Validation -----------------------------------------------------------


absl::Status ValidateSeries(const PlotSeries& s, size_t panel, size_t index) {
  const std::string where = absl::StrCat("panel ", panel, " series ", index);
  if (s.x.size() != s.y.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": x has ", s.x.size(), " values but y has ", s.y.size()));
  }
  if (!s.y_err.empty() && s.y_err.size() != s.y.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": y_err has ", s.y_err.size(), " values, want ", s.y.size()));
  }
  for (double e : s.y_err) {
    if (e < 0) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": negative error bar ", e));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateFigure(const Figure& f) {
  if (f.panels.empty()) return absl::InvalidArgumentError("figure has no panels");
  const std::int64_t height = static_cast<std::int64_t>(f.panels.size()) * f.panel_height_px;
  if (f.width_px <= 0 || f.width_px > kMaxSurfacePx || f.panel_height_px <= 0 ||
      height > kMaxSurfacePx) {
    return absl::InvalidArgumentError(absl::StrCat("figure size ", f.width_px, " x ", height,
                                                   " px is outside 1..", kMaxSurfacePx));
  }
  for (size_t p = 0; p < f.panels.size(); ++p) {
    for (size_t s = 0; s < f.panels[p].series.size(); ++s) {
      TAPSIM_RETURN_IF_ERROR(ValidateSeries(f.panels[p].series[s], p, s));
    }
  }
  return absl::OkStatus();
}

// ---- Data -----------------------------------------------------------------

bool Plottable(double v) { return std::isfinite(v) && std::abs(v) <= kMaxAbsValue; }

// A point of a series; false if it is to be skipped. `err` is 0 without a bar.
bool PointAt(const PlotSeries& s, size_t i, double* x, double* y, double* err) {
  if (!Plottable(s.x[i]) || !Plottable(s.y[i])) return false;
  *x = s.x[i];
  *y = s.y[i];
  *err = i < s.y_err.size() && Plottable(s.y_err[i]) ? s.y_err[i] : 0;
  return true;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(lo <= hi); }
  void Include(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

Range XDataRange(const Figure& f) {
  Range r;
  double x, y, err;
  for (const PlotPanel& panel : f.panels) {
    for (const PlotSeries& s : panel.series) {
      for (size_t i = 0; i < s.x.size(); ++i) {
        if (PointAt(s, i, &x, &y, &err)) r.Include(x);
      }
    }
  }
  return r;
}

Range YDataRange(const PlotPanel& panel) {
  Range r;
  double x, y, err;
  for (const PlotSeries& s : panel.series) {
    for (size_t i = 0; i < s.y.size(); ++i) {
      if (!PointAt(s, i, &x, &y, &err)) continue;
      r.Include(y - err);
      r.Include(y + err);
    }
  }
  return r;
}

// The axis range for data spanning `r` (see the file comment).
Range PadRange(Range r) {
  if (r.empty()) return {0, 1};
  const double magnitude = std::max(std::abs(r.lo), std::abs(r.hi));
  if (r.hi - r.lo <= 1e-12 * magnitude) {
    const double mid = 0.5 * (r.lo + r.hi);
    const double half = mid == 0 ? 1 : kDegenerateHalfWidth * std::abs(mid);
    return {mid - half, mid + half};
  }
  const double pad = kPadFraction * (r.hi - r.lo);
  return {r.lo - pad, r.hi + pad};
}

// ---- Ticks ----------------------------------------------------------------

// A tick step: mantissa * 10^exponent, mantissa one of 1, 2, 5.
struct Step {
  double mantissa = 1;
  int exponent = 0;
  double value() const { return mantissa * std::pow(10.0, exponent); }
};

// The smallest step of at least `raw` (> 0).
Step StepAtLeast(double raw) {
  Step s;
  s.exponent = static_cast<int>(std::floor(std::log10(raw)));
  const double fraction = raw / std::pow(10.0, s.exponent);
  s.mantissa = fraction <= 1 ? 1 : fraction <= 2 ? 2 : fraction <= 5 ? 5 : 10;
  if (s.mantissa == 10) {
    s.mantissa = 1;
    ++s.exponent;
  }
  return s;
}

// The next smaller step: 5 -> 2 -> 1 -> 0.5.
Step StepBelow(Step s) {
  if (s.mantissa == 1) return {5, s.exponent - 1};
  return {s.mantissa == 5 ? 2.0 : 1.0, s.exponent};
}

// Multiples of `step` inside `r`.
std::vector<double> TickValues(const Range& r, double step) {
  std::vector<double> values;
  const double first = std::ceil(r.lo / step - 1e-9);
  const double last = std::floor(r.hi / step + 1e-9);
  for (double i = first; i <= last && values.size() < kMaxTicks; ++i) {
    values.push_back(i * step + 0.0);  // + 0.0 turns -0 into 0
  }
  return values;
}

std::string StripZeros(std::string s) {
  if (s.find('.') == std::string::npos) return s;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

// Shortest text for a tick of an axis whose largest tick is `max_abs`:
// "0.75", "3", "2e-5", "1.5e6", with a true minus sign.
std::string TickLabel(double v, int exponent, double max_abs) {
  if (v == 0) return "0";
  std::string text;
  if (max_abs >= 1e-4 && max_abs < 1e5) {
    text = StripZeros(absl::StrFormat("%.*f", std::max(0, -exponent), v));
  } else {
    const int lead = static_cast<int>(std::floor(std::log10(max_abs)));
    const std::string s = absl::StrFormat("%.*e", std::max(0, lead - exponent), v);
    const size_t e = s.find('e');
    int power = 0;
    if (!absl::SimpleAtoi(s.substr(e + 1), &power)) return s;  // cannot happen
    text = absl::StrCat(StripZeros(s.substr(0, e)), "e", power);
  }
  return absl::StrReplaceAll(text, {{"-", "\u2212"}});
}

// Tick values are multiples of a step inside a range, at least kMinTicks of
// them when the range allows; none if it is too extreme for a step.
struct Ticks {
  std::vector<double> values;
  std::vector<std::string> labels;
};

// At most about `target` + 1 ticks over `r`, but no fewer than kMinTicks.
Ticks MakeTicks(const Range& r, int target) {
  Ticks t;
  Step step = StepAtLeast((r.hi - r.lo) / target);
  if (!std::isnormal(step.value())) return t;
  t.values = TickValues(r, step.value());
  for (int i = 0; i < 3 && t.values.size() < kMinTicks; ++i) {
    const Step finer = StepBelow(step);
    if (!std::isnormal(finer.value())) break;
    step = finer;
    t.values = TickValues(r, step.value());
  }
  double max_abs = 0;
  for (double v : t.values) max_abs = std::max(max_abs, std::abs(v));
  for (double v : t.values) t.labels.push_back(TickLabel(v, step.exponent, max_abs));
  return t;
}

int TickTarget(double length_px, double spacing_px, int most) {
  return std::clamp(static_cast<int>(length_px / spacing_px), 2, most);
}

// ---- Text -----------------------------------------------------------------

void SetFont(cairo_t* cr, double size_px, bool bold = false) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
}

double TextWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  return ext.x_advance;
}

// Height of a digit in the current font: centres labels on a tick.
double DigitHeight(cairo_t* cr) {
  cairo_text_extents_t ext;
  cairo_text_extents(cr, "0", &ext);
  return ext.height;
}

double Ascent(cairo_t* cr) {
  cairo_font_extents_t ext;
  cairo_font_extents(cr, &ext);
  return ext.ascent;
}

enum class Align { kLeft, kCenter, kRight };

void ShowText(cairo_t* cr, const std::string& text, double x, double baseline, Align align) {
  const double w = TextWidth(cr, text);
  if (align == Align::kCenter) x -= w / 2;
  if (align == Align::kRight) x -= w;
  cairo_move_to(cr, x, baseline);
  cairo_show_text(cr, text.c_str());
}

void SetColor(cairo_t* cr, const Rgb& c, double alpha = 1) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

// Centre of the pixel at `v`: 1-px lines drawn there are sharp.
double Crisp(double v) { return std::floor(v) + 0.5; }

// ---- Layout ---------------------------------------------------------------

struct PanelGeom {
  double top = 0, bottom = 0;  // frame, in pixels
  Range y;
  Ticks y_ticks;
};

struct Plan {
  int width = 0, height = 0;
  double left = 0, right = 0;  // frame, in pixels, shared by all panels
  Range x;
  Ticks x_ticks;
  std::vector<PanelGeom> panels;
};

double MapX(const Plan& plan, double x) {
  return plan.left + (x - plan.x.lo) / (plan.x.hi - plan.x.lo) * (plan.right - plan.left);
}

double MapY(const PanelGeom& g, double y) {
  return g.bottom - (y - g.y.lo) / (g.y.hi - g.y.lo) * (g.bottom - g.top);
}

double XAxisBandPx(const Figure& f) {
  const double ticks = kTickLenPx + kTickLabelGapPx + kTickFontPx;
  if (f.x_label.empty()) return ticks + kOuterPadPx;
  return ticks + kAxisLabelGapPx + 1.3 * kLabelFontPx + kOuterPadPx;
}

// Rows of equal height between the title band and the x-axis band.
void LayOutRows(const Figure& f, Plan* plan) {
  const int n = static_cast<int>(f.panels.size());
  const double top = f.title.empty() ? kOuterPadPx : kTitleBandPx;
  const double avail = plan->height - top - XAxisBandPx(f) - (n - 1) * kPanelGapPx;
  const double h = std::max(1.0, std::floor(avail / n));
  plan->panels.resize(n);
  for (int i = 0; i < n; ++i) {
    plan->panels[i].top = top + i * (h + kPanelGapPx);
    plan->panels[i].bottom = plan->panels[i].top + h;
  }
}

// Room for the y labels and the widest y tick label.
double LeftMarginPx(cairo_t* cr, const Figure& f, const Plan& plan) {
  SetFont(cr, kTickFontPx);
  double widest = 0;
  for (const PanelGeom& g : plan.panels) {
    for (const std::string& s : g.y_ticks.labels) widest = std::max(widest, TextWidth(cr, s));
  }
  bool any_label = false;
  for (const PlotPanel& p : f.panels) any_label = any_label || !p.y_label.empty();
  const double label = any_label ? 1.3 * kLabelFontPx + kAxisLabelGapPx : 0;
  return std::ceil(kOuterPadPx + label + widest + kTickLabelGapPx + kTickLenPx);
}

struct LegendSize {
  int rows = 0;
  double width = 0, height = 0;
};

LegendSize MeasureLegend(cairo_t* cr, const PlotPanel& panel) {
  SetFont(cr, kLegendFontPx);
  LegendSize size;
  double widest = 0;
  for (const PlotSeries& s : panel.series) {
    if (s.label.empty()) continue;
    ++size.rows;
    widest = std::max(widest, TextWidth(cr, s.label));
  }
  size.width = 3 * kLegendPadPx + kLegendSamplePx + widest;
  size.height = 2 * kLegendPadPx + size.rows * kLegendRowPx;
  return size;
}

// Raises g->y.hi so that the data under the legend clears it: the top of an
// error bar at a fraction >= `threshold` of the width must lie at least the
// fraction `band` of the height below the top, i.e. (hi - y) / (hi - lo) >= band.
void MakeRoomForLegend(cairo_t* cr, const PlotPanel& panel, const Plan& plan, PanelGeom* g) {
  const LegendSize legend = MeasureLegend(cr, panel);
  if (legend.rows == 0) return;
  const double band = (kLegendMarginPx + legend.height + kLegendClearancePx) / (g->bottom - g->top);
  if (band >= 0.5) return;  // a panel this short cannot make room
  const double threshold =
      1 - (kLegendMarginPx + legend.width + kLegendClearancePx) / (plan.right - plan.left);
  double top = -std::numeric_limits<double>::infinity();
  double x, y, err;
  for (const PlotSeries& s : panel.series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!PointAt(s, i, &x, &y, &err)) continue;
      if ((x - plan.x.lo) / (plan.x.hi - plan.x.lo) >= threshold) top = std::max(top, y + err);
    }
  }
  if (std::isfinite(top)) g->y.hi = std::max(g->y.hi, (top - band * g->y.lo) / (1 - band));
}

// Sets the y ranges and ticks of all panels for a frame from plan->left.
void FitYAxes(cairo_t* cr, const Figure& f, bool legend_room, Plan* plan) {
  for (size_t i = 0; i < f.panels.size(); ++i) {
    PanelGeom& g = plan->panels[i];
    g.y = PadRange(YDataRange(f.panels[i]));
    if (legend_room) MakeRoomForLegend(cr, f.panels[i], *plan, &g);
    g.y_ticks = MakeTicks(g.y, TickTarget(g.bottom - g.top, kYTickSpacingPx, 8));
  }
}

// The left margin depends on the y tick labels, which depend on the legend
// room, which depends on the left margin: iterate until the margin settles.
Plan BuildPlan(cairo_t* cr, const Figure& f) {
  Plan plan;
  plan.width = f.width_px;
  plan.height = static_cast<int>(f.panels.size()) * f.panel_height_px;
  LayOutRows(f, &plan);
  plan.x = PadRange(XDataRange(f));
  for (int pass = 0; pass < 3; ++pass) {
    FitYAxes(cr, f, /*legend_room=*/pass > 0, &plan);
    const double needed = LeftMarginPx(cr, f, plan);
    if (pass > 0 && needed <= plan.left) break;
    plan.left = needed;
    plan.right = std::max(plan.left + 1, plan.width - kRightMarginPx);
  }
  plan.x_ticks = MakeTicks(plan.x, TickTarget(plan.right - plan.left, kXTickSpacingPx, 10));
  return plan;
}

// ---- Drawing --------------------------------------------------------------

void DrawGrid(cairo_t* cr, const Plan& plan, const PanelGeom& g) {
  SetColor(cr, kGrid);
  cairo_set_line_width(cr, 1);
  for (double v : plan.x_ticks.values) {
    const double x = Crisp(MapX(plan, v));
    cairo_move_to(cr, x, g.top);
    cairo_line_to(cr, x, g.bottom);
  }
  for (double v : g.y_ticks.values) {
    const double y = Crisp(MapY(g, v));
    cairo_move_to(cr, plan.left, y);
    cairo_line_to(cr, plan.right, y);
  }
  cairo_stroke(cr);
}

void DrawErrorBars(cairo_t* cr, const PlotSeries& s, const Plan& plan, const PanelGeom& g) {
  cairo_set_line_width(cr, kErrorLineWidthPx);
  double x, y, err;
  for (size_t i = 0; i < s.x.size(); ++i) {
    if (!PointAt(s, i, &x, &y, &err) || err == 0) continue;
    const double px = MapX(plan, x), lo = MapY(g, y - err), hi = MapY(g, y + err);
    cairo_move_to(cr, px, lo);
    cairo_line_to(cr, px, hi);
    cairo_move_to(cr, px - kCapHalfWidthPx, lo);
    cairo_line_to(cr, px + kCapHalfWidthPx, lo);
    cairo_move_to(cr, px - kCapHalfWidthPx, hi);
    cairo_line_to(cr, px + kCapHalfWidthPx, hi);
  }
  cairo_stroke(cr);
}

void DrawLine(cairo_t* cr, const PlotSeries& s, const Plan& plan, const PanelGeom& g) {
  cairo_set_line_width(cr, kSeriesLineWidthPx);
  bool pen_down = false;
  double x, y, err;
  for (size_t i = 0; i < s.x.size(); ++i) {
    if (!PointAt(s, i, &x, &y, &err)) {
      pen_down = false;  // a gap in the data is a gap in the line
      continue;
    }
    if (pen_down) {
      cairo_line_to(cr, MapX(plan, x), MapY(g, y));
    } else {
      cairo_move_to(cr, MapX(plan, x), MapY(g, y));
    }
    pen_down = true;
  }
  cairo_stroke(cr);
}

void DrawMarker(cairo_t* cr, double x, double y) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, x, y, kMarkerRadiusPx, 0, 2 * std::numbers::pi);
  cairo_fill(cr);
}

void DrawSeries(cairo_t* cr, const PlotPanel& panel, const Plan& plan, const PanelGeom& g) {
  cairo_save(cr);
  cairo_rectangle(cr, plan.left, g.top, plan.right - plan.left, g.bottom - g.top);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (size_t j = 0; j < panel.series.size(); ++j) {
    const PlotSeries& s = panel.series[j];
    SetColor(cr, kPalette[j % kPalette.size()]);
    DrawErrorBars(cr, s, plan, g);
    if (s.connect) DrawLine(cr, s, plan, g);
    double x, y, err;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (PointAt(s, i, &x, &y, &err)) DrawMarker(cr, MapX(plan, x), MapY(g, y));
    }
  }
  cairo_restore(cr);
}

void DrawFrame(cairo_t* cr, const Plan& plan, const PanelGeom& g) {
  SetColor(cr, kInk);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, Crisp(plan.left), Crisp(g.top), plan.right - plan.left, g.bottom - g.top);
  cairo_stroke(cr);
}

// Tick marks on the left and bottom edges; x labels only if `x_labels`.
void DrawTicks(cairo_t* cr, const Plan& plan, const PanelGeom& g, bool x_labels) {
  SetColor(cr, kInk);
  cairo_set_line_width(cr, 1);
  for (double v : g.y_ticks.values) {
    cairo_move_to(cr, Crisp(plan.left), Crisp(MapY(g, v)));
    cairo_rel_line_to(cr, -kTickLenPx, 0);
  }
  for (double v : plan.x_ticks.values) {
    cairo_move_to(cr, Crisp(MapX(plan, v)), Crisp(g.bottom));
    cairo_rel_line_to(cr, 0, kTickLenPx);
  }
  cairo_stroke(cr);
  SetFont(cr, kTickFontPx);
  const double digit = DigitHeight(cr);
  for (size_t i = 0; i < g.y_ticks.values.size(); ++i) {
    ShowText(cr, g.y_ticks.labels[i], plan.left - kTickLenPx - kTickLabelGapPx,
             Crisp(MapY(g, g.y_ticks.values[i])) + digit / 2, Align::kRight);
  }
  for (size_t i = 0; x_labels && i < plan.x_ticks.values.size(); ++i) {
    ShowText(cr, plan.x_ticks.labels[i], Crisp(MapX(plan, plan.x_ticks.values[i])),
             g.bottom + kTickLenPx + kTickLabelGapPx + digit, Align::kCenter);
  }
}

void DrawYLabel(cairo_t* cr, const std::string& label, const PanelGeom& g) {
  if (label.empty()) return;
  SetColor(cr, kInk);
  SetFont(cr, kLabelFontPx);
  cairo_save(cr);
  cairo_translate(cr, kOuterPadPx + Ascent(cr), 0.5 * (g.top + g.bottom));
  cairo_rotate(cr, -std::numbers::pi / 2);
  ShowText(cr, label, 0, 0, Align::kCenter);
  cairo_restore(cr);
}

void DrawLegend(cairo_t* cr, const PlotPanel& panel, const Plan& plan, const PanelGeom& g) {
  const LegendSize size = MeasureLegend(cr, panel);
  if (size.rows == 0) return;
  const double x0 = std::floor(plan.right - kLegendMarginPx - size.width);
  const double y0 = std::floor(g.top + kLegendMarginPx);
  cairo_save(cr);
  cairo_rectangle(cr, plan.left, g.top, plan.right - plan.left, g.bottom - g.top);
  cairo_clip(cr);  // a legend taller than its panel is cut, not spilled
  cairo_rectangle(cr, x0 + 0.5, y0 + 0.5, std::ceil(size.width), size.height);
  SetColor(cr, Hex(0xFFFFFF), 0.9);
  cairo_fill_preserve(cr);
  SetColor(cr, kLegendEdge);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  const double digit = DigitHeight(cr);
  double row = y0 + kLegendPadPx + kLegendRowPx / 2;
  for (size_t j = 0; j < panel.series.size(); ++j) {
    const PlotSeries& s = panel.series[j];
    if (s.label.empty()) continue;
    const double sx = x0 + kLegendPadPx;
    SetColor(cr, kPalette[j % kPalette.size()]);
    if (s.connect) {
      cairo_set_line_width(cr, kSeriesLineWidthPx);
      cairo_move_to(cr, sx, row);
      cairo_line_to(cr, sx + kLegendSamplePx, row);
      cairo_stroke(cr);
    }
    DrawMarker(cr, sx + kLegendSamplePx / 2, row);
    SetColor(cr, kInk);
    ShowText(cr, s.label, sx + kLegendSamplePx + kLegendPadPx, row + digit / 2, Align::kLeft);
    row += kLegendRowPx;
  }
  cairo_restore(cr);
}

// Title centred over the frames; x label centred under the bottom panel.
void DrawTitleAndXLabel(cairo_t* cr, const Figure& f, const Plan& plan) {
  SetColor(cr, kInk);
  const double mid = 0.5 * (plan.left + plan.right);
  if (!f.title.empty()) {
    SetFont(cr, kTitleFontPx, /*bold=*/true);
    ShowText(cr, f.title, mid, kOuterPadPx + Ascent(cr), Align::kCenter);
  }
  if (!f.x_label.empty()) {
    SetFont(cr, kLabelFontPx);
    const double baseline = plan.panels.back().bottom + kTickLenPx + kTickLabelGapPx + kTickFontPx +
                            kAxisLabelGapPx + Ascent(cr);
    ShowText(cr, f.x_label, mid, baseline, Align::kCenter);
  }
}

void DrawFigure(cairo_t* cr, const Figure& f, const Plan& plan) {
  SetColor(cr, Hex(0xFFFFFF));
  cairo_paint(cr);
  for (size_t i = 0; i < f.panels.size(); ++i) {
    const PanelGeom& g = plan.panels[i];
    DrawGrid(cr, plan, g);
    DrawSeries(cr, f.panels[i], plan, g);
    DrawFrame(cr, plan, g);
    DrawTicks(cr, plan, g, /*x_labels=*/i + 1 == f.panels.size());
    DrawYLabel(cr, f.panels[i].y_label, g);
    DrawLegend(cr, f.panels[i], plan, g);
  }
  DrawTitleAndXLabel(cr, f, plan);
}

}  // namespace

absl::Status WriteFigure(const Figure& figure, const std::string& path) {
  if (!IsPictureFileName(path)) {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "': want a .png or .svg file name"));
  }
  TAPSIM_RETURN_IF_ERROR(ValidateFigure(figure));
  const int height = static_cast<int>(figure.panels.size()) * figure.panel_height_px;
  return DrawToFile(path, figure.width_px, height,
                    [&](cairo_t* cr) { DrawFigure(cr, figure, BuildPlan(cr, figure)); });
}

absl::StatusOr<std::string> RenderFigure(const Figure& figure, absl::string_view format) {
  TAPSIM_RETURN_IF_ERROR(ValidateFigure(figure));
  const int height = static_cast<int>(figure.panels.size()) * figure.panel_height_px;
  return DrawToBytes(format, figure.width_px, height,
                     [&](cairo_t* cr) { DrawFigure(cr, figure, BuildPlan(cr, figure)); });
}

}  // namespace tapsim::report
