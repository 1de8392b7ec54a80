// Plots of sweep results, drawn with cairo: PNG, SVG or PDF, chosen by the
// file extension. A figure is a column of panels sharing one x axis (e.g. phi,
// number of arches and mean arch size against epsilon); each panel holds
// one or more series of points with optional symmetric error bars.
#ifndef TAPSIM_REPORT_PLOT_H_
#define TAPSIM_REPORT_PLOT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim::report {

// The symbol drawn at each point (the paper's figures tell series apart so).
enum class Marker { kCircle, kSquare, kDiamond, kNone };

struct PlotSeries {
  std::string label;  // legend text; empty = no legend entry
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> y_err;  // empty, or one non-negative half-width per point
  bool connect = true;        // draw a line through the points (in x order given)
  std::vector<double> x_err;  // as y_err, horizontal (a measured x); empty: none
  Marker marker = Marker::kCircle;
  bool dashed = false;  // the line dashed (a fit or a reference curve)
};

struct PlotPanel {
  std::string y_label;
  std::vector<PlotSeries> series;
};

struct Figure {
  std::string title;
  std::string x_label;
  // A line under the x label, in smaller type: what the error bars are.
  std::string caption;
  std::vector<PlotPanel> panels;  // drawn top to bottom
  // Size of the whole figure, in CSS pixels (1/96 inch): a PNG has that many
  // image pixels at 96 dpi, an SVG that many "px", a PDF page 0.75 pt each.
  int width_px = 800;
  int panel_height_px = 420;
  double dpi = 96;  // PNG resolution (cairo_file.h: kMinDpi to kMaxDpi)
};

// "1600x900" (width x height of the whole figure, CSS pixels, 100 to 8000
// each) into `figure` (the height shared by its panels). INVALID_ARGUMENT
// naming `option` otherwise.
absl::Status ApplyFigureSize(absl::string_view text, absl::string_view option, Figure& figure);

// Writes `figure` to `path`: ".png", ".svg" or ".pdf" (case-insensitive). Points whose
// x or y is not finite are skipped. Axis ranges are chosen from the data
// (including error bars) with tidy tick values.
// Errors: INVALID_ARGUMENT for another extension, an empty figure or
// mismatched series lengths; UNKNOWN if cairo cannot write the file.
absl::Status WriteFigure(const Figure& figure, const std::string& path);
// The same figure as the bytes of a PNG, SVG or PDF file (`format` "png",
// "svg" or "pdf").
absl::StatusOr<std::string> RenderFigure(const Figure& figure, absl::string_view format);

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_PLOT_H_
