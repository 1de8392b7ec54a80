// Drawing into a picture file with cairo: PNG, SVG or PDF, chosen by the
// file's extension (case-insensitive). The one place that opens, finishes and
// checks cairo surfaces; plots and packing pictures only draw.
#ifndef TAPSIM_REPORT_CAIRO_FILE_H_
#define TAPSIM_REPORT_CAIRO_FILE_H_

#include <cairo.h>

#include <functional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace tapsim::report {

// Whether `path` ends in .png, .svg or .pdf (any case).
bool IsPictureFileName(const std::string& path);

// Makes a surface for `path` of width_px x height_px drawing units (CSS
// pixels, 1/96 inch), calls `draw` on a context for it in those units, and
// writes the file. A PNG has `dpi` / 96 image pixels per unit (96: one); an
// SVG is width_px x height_px "px", a PDF page the same size in points
// (72 to the inch: width_px * 0.75 pt). INVALID_ARGUMENT for another
// extension or a size cairo cannot make; UNKNOWN (with cairo's reason) if
// drawing or writing fails.
absl::Status DrawToFile(const std::string& path, int width_px, int height_px,
                        const std::function<void(cairo_t*)>& draw, double dpi = 96);
// The same, into memory: the bytes of a `format` ("png", "svg" or "pdf", any
// case) file.
absl::StatusOr<std::string> DrawToBytes(absl::string_view format, int width_px, int height_px,
                                        const std::function<void(cairo_t*)>& draw,
                                        double dpi = 96);

// The resolution a PNG may have: 24 to 1200 dpi.
inline constexpr double kMinDpi = 24, kMaxDpi = 1200;

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_CAIRO_FILE_H_
