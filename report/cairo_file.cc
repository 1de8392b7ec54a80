#include "report/cairo_file.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "util/status_macros.h"

namespace tapsim::report {
namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, ContextDeleter>;

absl::Status CairoStatus(cairo_status_t status, const std::string& what) {
  if (status == CAIRO_STATUS_SUCCESS) return absl::OkStatus();
  return absl::UnknownError(absl::StrCat(what, ": ", cairo_status_to_string(status)));
}

}  // namespace

bool IsPictureFileName(const std::string& path) {
  return absl::EndsWithIgnoreCase(path, ".png") || absl::EndsWithIgnoreCase(path, ".svg") ||
         absl::EndsWithIgnoreCase(path, ".pdf");
}

namespace {

enum class Kind { kPng, kSvg, kPdf };

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// Image pixels of a PNG `units` drawing units long at `dpi`.
int PngPixels(int units, double dpi) { return static_cast<int>(std::ceil(units * dpi / 96.0)); }

absl::Status CheckSize(int width_px, int height_px, double dpi) {
  if (!(dpi >= kMinDpi && dpi <= kMaxDpi)) {
    return absl::InvalidArgumentError(
        absl::StrCat("dpi: ", dpi, " is not between ", kMinDpi, " and ", kMaxDpi));
  }
  const int w = PngPixels(width_px, dpi), h = PngPixels(height_px, dpi);
  if (width_px < 1 || height_px < 1 || w > 32767 || h > 32767) {
    return absl::InvalidArgumentError(
        absl::StrCat("picture: ", width_px, " x ", height_px, " pixels at ", dpi,
                     " dpi is not a size to draw (at most 32767 image pixels a side)"));
  }
  return absl::OkStatus();
}

// Draws on `surface` (a PNG image surface, or an SVG or PDF surface already
// bound to its output) and finishes it; `png_out` writes a PNG surface out.
// `scale`: device units per drawing unit.
absl::Status DrawOn(SurfacePtr surface, Kind kind, double scale, const std::string& what,
                    const std::function<void(cairo_t*)>& draw,
                    const std::function<cairo_status_t(cairo_surface_t*)>& png_out) {
  TAPSIM_RETURN_IF_ERROR(
      CairoStatus(cairo_surface_status(surface.get()), absl::StrCat("opening ", what)));
  if (kind == Kind::kSvg) cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
  {
    ContextPtr cr(cairo_create(surface.get()));
    TAPSIM_RETURN_IF_ERROR(CairoStatus(cairo_status(cr.get()), "cairo context"));
    if (scale != 1) cairo_scale(cr.get(), scale, scale);
    draw(cr.get());
    TAPSIM_RETURN_IF_ERROR(CairoStatus(cairo_status(cr.get()), "cairo drawing"));
  }
  if (kind == Kind::kPng) {
    return CairoStatus(png_out(surface.get()), absl::StrCat("writing ", what));
  }
  cairo_surface_finish(surface.get());  // writes and closes the output
  return CairoStatus(cairo_surface_status(surface.get()), absl::StrCat("writing ", what));
}

double Scale(Kind kind, double dpi) {
  switch (kind) {
    case Kind::kPng:
      return dpi / 96.0;
    case Kind::kPdf:
      return 72.0 / 96.0;
    default:
      return 1;
  }
}

// The surface of `kind`, to `path` or (path empty) to `out`.
SurfacePtr MakeSurface(Kind kind, int width_px, int height_px, double dpi,
                       const std::string& path, std::string* out) {
  switch (kind) {
    case Kind::kPng:
      return SurfacePtr(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, PngPixels(width_px, dpi),
                                                   PngPixels(height_px, dpi)));
    case Kind::kSvg:
      return SurfacePtr(path.empty() ? cairo_svg_surface_create_for_stream(
                                           &AppendToString, out, width_px, height_px)
                                     : cairo_svg_surface_create(path.c_str(), width_px, height_px));
    case Kind::kPdf: {
      const double w = width_px * 0.75, h = height_px * 0.75;
      return SurfacePtr(path.empty()
                            ? cairo_pdf_surface_create_for_stream(&AppendToString, out, w, h)
                            : cairo_pdf_surface_create(path.c_str(), w, h));
    }
  }
  return nullptr;
}

}  // namespace

absl::Status DrawToFile(const std::string& path, int width_px, int height_px,
                        const std::function<void(cairo_t*)>& draw, double dpi) {
  if (!IsPictureFileName(path)) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", path, "': want a .png, .svg or .pdf file name"));
  }
  TAPSIM_RETURN_IF_ERROR(CheckSize(width_px, height_px, dpi));
  const Kind kind = absl::EndsWithIgnoreCase(path, ".png")   ? Kind::kPng
                    : absl::EndsWithIgnoreCase(path, ".svg") ? Kind::kSvg
                                                             : Kind::kPdf;
  return DrawOn(MakeSurface(kind, width_px, height_px, dpi, path, nullptr), kind,
                Scale(kind, dpi), path, draw,
                [&](cairo_surface_t* s) { return cairo_surface_write_to_png(s, path.c_str()); });
}

absl::StatusOr<std::string> DrawToBytes(absl::string_view format, int width_px, int height_px,
                                        const std::function<void(cairo_t*)>& draw, double dpi) {
  Kind kind;
  if (absl::EqualsIgnoreCase(format, "png")) {
    kind = Kind::kPng;
  } else if (absl::EqualsIgnoreCase(format, "svg")) {
    kind = Kind::kSvg;
  } else if (absl::EqualsIgnoreCase(format, "pdf")) {
    kind = Kind::kPdf;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("format: '", format, "' is not png, svg or pdf"));
  }
  TAPSIM_RETURN_IF_ERROR(CheckSize(width_px, height_px, dpi));
  std::string out;
  TAPSIM_RETURN_IF_ERROR(
      DrawOn(MakeSurface(kind, width_px, height_px, dpi, "", &out), kind, Scale(kind, dpi),
             absl::StrCat("a ", format, " picture"), draw, [&](cairo_surface_t* s) {
               return cairo_surface_write_to_png_stream(s, &AppendToString, &out);
             }));
  return out;
}

}  // namespace tapsim::report
