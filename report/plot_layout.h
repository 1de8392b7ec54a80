// The layout of a figure (plot.h), apart from drawing it: the axis ranges,
// the tick values and their labels, and where each panel's frame sits, in
// pixels; plot.cc draws what a Plan says. Text is measured with cairo's toy
// font API on the context given (the one drawn on later).
//
// Layout rules:
// - Each axis range is the data range (error bars included), padded by 5% on
//   both sides; an axis without spread (one point, all values equal) is
//   centred on the value with a half-width of 10% of it (1 if it is zero); an
//   axis without data is [0, 1]. The x range is shared by all panels.
// - A panel whose series have labels gets a legend in its upper right corner;
//   the top of its y range is raised when needed so that no point lies under
//   the legend.
// - The title band (top) and the shared x-axis band (bottom) are carved out of
//   the figure's height, so every panel's frame has the same height.
#ifndef TAPSIM_REPORT_PLOT_LAYOUT_H_
#define TAPSIM_REPORT_PLOT_LAYOUT_H_

#include <cairo.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "report/plot.h"

namespace tapsim::report::internal {

// ---- Style (pixels) shared by the layout and the drawing --------------------

inline constexpr double kTickFontPx = 12;
inline constexpr double kLabelFontPx = 14;
inline constexpr double kCaptionFontPx = 12;
inline constexpr double kCaptionGapPx = 6;

inline constexpr double kOuterPadPx = 10;
inline constexpr double kTickLenPx = 5;
inline constexpr double kTickLabelGapPx = 4;
inline constexpr double kAxisLabelGapPx = 8;

inline constexpr double kLegendMarginPx = 8;  // from the frame
inline constexpr double kLegendPadPx = 6;
inline constexpr double kLegendRowPx = 18;
inline constexpr double kLegendSamplePx = 24;

// ---- Data -------------------------------------------------------------------

// A point of a series; false if it is to be skipped. `err` is 0 without a bar.
bool PointAt(const PlotSeries& s, size_t i, double* x, double* y, double* err);
// The horizontal error bar of point i (0 without one).
double XErrAt(const PlotSeries& s, size_t i);

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(lo <= hi); }
  void Include(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// ---- Ticks ------------------------------------------------------------------

// Tick values are multiples of a step inside a range, at least kMinTicks of
// them when the range allows; none if it is too extreme for a step.
struct Ticks {
  std::vector<double> values;
  std::vector<std::string> labels;
};

// ---- Text -------------------------------------------------------------------

void SetFont(cairo_t* cr, double size_px, bool bold = false);
// The advance of `text` in the current font.
double TextWidth(cairo_t* cr, const std::string& text);

// ---- Layout -----------------------------------------------------------------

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

// Pixel coordinates of a data point.
double MapX(const Plan& plan, double x);
double MapY(const PanelGeom& g, double y);

struct LegendSize {
  int rows = 0;
  double width = 0, height = 0;
};

// The legend of `panel` (rows 0: none); sets the legend font.
LegendSize MeasureLegend(cairo_t* cr, const PlotPanel& panel);

// The layout of `f`. REQUIRES: `f` is valid (plot.cc's ValidateFigure).
Plan BuildPlan(cairo_t* cr, const Figure& f);

}  // namespace tapsim::report::internal

#endif  // TAPSIM_REPORT_PLOT_LAYOUT_H_
