// Drawing into a picture file with cairo: PNG or SVG, chosen by the file's
// extension (case-insensitive). The one place that opens, finishes and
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

// Whether `path` ends in .png or .svg (any case).
bool IsPictureFileName(const std::string& path);

// Makes a width_px x height_px surface for `path`, calls `draw` on a context
// for it, and writes the file. INVALID_ARGUMENT for another extension or a
// size cairo cannot make; UNKNOWN (with cairo's reason) if drawing or writing
// fails.
absl::Status DrawToFile(const std::string& path, int width_px, int height_px,
                        const std::function<void(cairo_t*)>& draw);
// The same, into memory: the bytes of a `format` ("png" or "svg", any case)
// file.
absl::StatusOr<std::string> DrawToBytes(absl::string_view format, int width_px, int height_px,
                                        const std::function<void(cairo_t*)>& draw);

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_CAIRO_FILE_H_
