#include "report/plot_layout.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"

namespace tapsim::report::internal {
namespace {

constexpr double kMaxAbsValue = 1e300;  // keeps every span finite
constexpr double kPadFraction = 0.05;
constexpr double kDegenerateHalfWidth = 0.1;  // relative to the value
constexpr size_t kMinTicks = 3;
constexpr size_t kMaxTicks = 50;

constexpr double kLegendFontPx = 12;

constexpr double kTitleBandPx = 38;
constexpr double kPanelGapPx = 18;
constexpr double kRightMarginPx = 28;
constexpr double kXTickSpacingPx = 90;  // wanted distance between ticks
constexpr double kYTickSpacingPx = 55;

constexpr double kLegendClearancePx = 12;  // between legend and data

// ---- Data -------------------------------------------------------------------

bool Plottable(double v) { return std::isfinite(v) && std::abs(v) <= kMaxAbsValue; }

Range XDataRange(const Figure& f) {
  Range r;
  double x, y, err;
  for (const PlotPanel& panel : f.panels) {
    for (const PlotSeries& s : panel.series) {
      for (size_t i = 0; i < s.x.size(); ++i) {
        if (!PointAt(s, i, &x, &y, &err)) continue;
        r.Include(x - XErrAt(s, i));
        r.Include(x + XErrAt(s, i));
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

// The axis range for data spanning `r` (see the header comment).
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

// ---- Ticks ------------------------------------------------------------------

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

// ---- Rows, margins, legend room ---------------------------------------------

double XAxisBandPx(const Figure& f) {
  const double ticks = kTickLenPx + kTickLabelGapPx + kTickFontPx;
  const double caption = f.caption.empty() ? 0 : kCaptionGapPx + 1.3 * kCaptionFontPx;
  if (f.x_label.empty()) return ticks + caption + kOuterPadPx;
  return ticks + kAxisLabelGapPx + 1.3 * kLabelFontPx + caption + kOuterPadPx;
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

}  // namespace

bool PointAt(const PlotSeries& s, size_t i, double* x, double* y, double* err) {
  if (!Plottable(s.x[i]) || !Plottable(s.y[i])) return false;
  *x = s.x[i];
  *y = s.y[i];
  *err = i < s.y_err.size() && Plottable(s.y_err[i]) ? s.y_err[i] : 0;
  return true;
}

double XErrAt(const PlotSeries& s, size_t i) {
  return i < s.x_err.size() && Plottable(s.x_err[i]) ? s.x_err[i] : 0;
}

void SetFont(cairo_t* cr, double size_px, bool bold) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
}

double TextWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  return ext.x_advance;
}

double MapX(const Plan& plan, double x) {
  return plan.left + (x - plan.x.lo) / (plan.x.hi - plan.x.lo) * (plan.right - plan.left);
}

double MapY(const PanelGeom& g, double y) {
  return g.bottom - (y - g.y.lo) / (g.y.hi - g.y.lo) * (g.bottom - g.top);
}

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

}  // namespace tapsim::report::internal
