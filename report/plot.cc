// Figures drawn with cairo (see plot.h). This file validates a figure and
// draws it; where things go (axis ranges, ticks, panel frames, and the rules
// for them) is plot_layout.h's.
//
// Image size, in pixels (and in SVG "px" user units):
//   width  = figure.width_px
//   height = figure.panels.size() * figure.panel_height_px
// Both sizes must be positive and at most 32767, cairo's limit for image
// surfaces.
//
// Drawing rules:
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
#include <numbers>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "report/cairo_file.h"
#include "report/plot_layout.h"
#include "util/status_macros.h"

namespace tapsim::report {
namespace internal {
namespace {

// ---- Style (pixels) -------------------------------------------------------

constexpr int kMaxSurfacePx = 32767;

constexpr double kTitleFontPx = 16;

constexpr double kMarkerRadiusPx = 3.5;
constexpr double kCapHalfWidthPx = 3;
constexpr double kSeriesLineWidthPx = 1.5;
constexpr double kErrorLineWidthPx = 1.1;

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
  if (!s.x_err.empty() && s.x_err.size() != s.x.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": x_err has ", s.x_err.size(), " values, want ", s.x.size()));
  }
  for (const std::vector<double>* errs : {&s.y_err, &s.x_err}) {
    for (double e : *errs) {
      if (e < 0) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": negative error bar ", e));
      }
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

// ---- Text -----------------------------------------------------------------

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

void SetDash(cairo_t* cr, bool dashed) {
  static constexpr double kDash[] = {6, 4};
  cairo_set_dash(cr, kDash, dashed ? 2 : 0, 0);
}

void DrawLine(cairo_t* cr, const PlotSeries& s, const Plan& plan, const PanelGeom& g) {
  cairo_set_line_width(cr, kSeriesLineWidthPx);
  SetDash(cr, s.dashed);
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
  SetDash(cr, false);
}

// A filled symbol of about the same area whatever its shape.
void DrawMarker(cairo_t* cr, double x, double y, Marker marker) {
  const double r = kMarkerRadiusPx;
  cairo_new_sub_path(cr);
  switch (marker) {
    case Marker::kNone:
      return;
    case Marker::kCircle:
      cairo_arc(cr, x, y, r, 0, 2 * std::numbers::pi);
      break;
    case Marker::kSquare:
      cairo_rectangle(cr, x - 0.9 * r, y - 0.9 * r, 1.8 * r, 1.8 * r);
      break;
    case Marker::kDiamond:
      cairo_move_to(cr, x, y - 1.3 * r);
      cairo_line_to(cr, x + 1.3 * r, y);
      cairo_line_to(cr, x, y + 1.3 * r);
      cairo_line_to(cr, x - 1.3 * r, y);
      cairo_close_path(cr);
      break;
  }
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
      if (PointAt(s, i, &x, &y, &err)) DrawMarker(cr, MapX(plan, x), MapY(g, y), s.marker);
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
      SetDash(cr, s.dashed);
      cairo_move_to(cr, sx, row);
      cairo_line_to(cr, sx + kLegendSamplePx, row);
      cairo_stroke(cr);
      SetDash(cr, false);
    }
    DrawMarker(cr, sx + kLegendSamplePx / 2, row, s.marker);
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
  double baseline = plan.panels.back().bottom + kTickLenPx + kTickLabelGapPx + kTickFontPx;
  if (!f.x_label.empty()) {
    SetFont(cr, kLabelFontPx);
    baseline += kAxisLabelGapPx + Ascent(cr);
    ShowText(cr, f.x_label, mid, baseline, Align::kCenter);
  }
  if (!f.caption.empty()) {
    // A caption wider than the figure is set smaller, down to 8 px.
    SetFont(cr, kCaptionFontPx);
    const double room = plan.width - 2 * kOuterPadPx, wide = TextWidth(cr, f.caption);
    if (wide > room) SetFont(cr, std::max(8.0, kCaptionFontPx * room / wide));
    baseline += kCaptionGapPx + Ascent(cr);
    SetColor(cr, Hex(0x444444));
    ShowText(cr, f.caption, mid, baseline, Align::kCenter);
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
}  // namespace internal

absl::Status ApplyFigureSize(absl::string_view text, absl::string_view option, Figure& figure) {
  const std::vector<absl::string_view> parts = absl::StrSplit(text, absl::ByAnyChar("xX"));
  int w = 0, h = 0;
  if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &w) || !absl::SimpleAtoi(parts[1], &h) ||
      w < 100 || h < 100 || w > 8000 || h > 8000) {
    return absl::InvalidArgumentError(absl::StrCat(
        option, ": '", text, "' is not WIDTHxHEIGHT in pixels, 100 to 8000 each (e.g. 1600x900)"));
  }
  figure.width_px = w;
  figure.panel_height_px = std::max<int>(1, h / std::max<size_t>(1, figure.panels.size()));
  return absl::OkStatus();
}

absl::Status WriteFigure(const Figure& figure, const std::string& path) {
  if (!IsPictureFileName(path)) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", path, "': want a .png, .svg or .pdf file name"));
  }
  TAPSIM_RETURN_IF_ERROR(internal::ValidateFigure(figure));
  const int height = static_cast<int>(figure.panels.size()) * figure.panel_height_px;
  return DrawToFile(
      path, figure.width_px, height,
      [&](cairo_t* cr) { internal::DrawFigure(cr, figure, internal::BuildPlan(cr, figure)); },
      figure.dpi);
}

absl::StatusOr<std::string> RenderFigure(const Figure& figure, absl::string_view format) {
  TAPSIM_RETURN_IF_ERROR(internal::ValidateFigure(figure));
  const int height = static_cast<int>(figure.panels.size()) * figure.panel_height_px;
  return DrawToBytes(
      format, figure.width_px, height,
      [&](cairo_t* cr) { internal::DrawFigure(cr, figure, internal::BuildPlan(cr, figure)); },
      figure.dpi);
}

}  // namespace tapsim::report
