#include "report/cairo_file.h"

#include <cairo-svg.h>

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
  return absl::EndsWithIgnoreCase(path, ".png") || absl::EndsWithIgnoreCase(path, ".svg");
}

namespace {

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

absl::Status CheckSize(int width_px, int height_px) {
  if (width_px < 1 || height_px < 1 || width_px > 32767 || height_px > 32767) {
    return absl::InvalidArgumentError(
        absl::StrCat("picture: ", width_px, " x ", height_px, " pixels is not a size to draw"));
  }
  return absl::OkStatus();
}

// Draws on `surface` (a PNG image surface or an SVG surface already bound to
// its output) and finishes it; `png_out` writes a PNG surface out.
absl::Status DrawOn(SurfacePtr surface, bool png, const std::string& what,
                    const std::function<void(cairo_t*)>& draw,
                    const std::function<cairo_status_t(cairo_surface_t*)>& png_out) {
  TAPSIM_RETURN_IF_ERROR(
      CairoStatus(cairo_surface_status(surface.get()), absl::StrCat("opening ", what)));
  if (!png) cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
  {
    ContextPtr cr(cairo_create(surface.get()));
    TAPSIM_RETURN_IF_ERROR(CairoStatus(cairo_status(cr.get()), "cairo context"));
    draw(cr.get());
    TAPSIM_RETURN_IF_ERROR(CairoStatus(cairo_status(cr.get()), "cairo drawing"));
  }
  if (png) return CairoStatus(png_out(surface.get()), absl::StrCat("writing ", what));
  cairo_surface_finish(surface.get());  // writes and closes the output
  return CairoStatus(cairo_surface_status(surface.get()), absl::StrCat("writing ", what));
}

}  // namespace

absl::Status DrawToFile(const std::string& path, int width_px, int height_px,
                        const std::function<void(cairo_t*)>& draw) {
  if (!IsPictureFileName(path)) {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "': want a .png or .svg file name"));
  }
  TAPSIM_RETURN_IF_ERROR(CheckSize(width_px, height_px));
  const bool png = absl::EndsWithIgnoreCase(path, ".png");
  SurfacePtr surface(png ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px)
                         : cairo_svg_surface_create(path.c_str(), width_px, height_px));
  return DrawOn(std::move(surface), png, path, draw, [&](cairo_surface_t* s) {
    return cairo_surface_write_to_png(s, path.c_str());
  });
}

absl::StatusOr<std::string> DrawToBytes(absl::string_view format, int width_px, int height_px,
                                        const std::function<void(cairo_t*)>& draw) {
  const bool png = absl::EqualsIgnoreCase(format, "png");
  if (!png && !absl::EqualsIgnoreCase(format, "svg")) {
    return absl::InvalidArgumentError(absl::StrCat("format: '", format, "' is not png or svg"));
  }
  TAPSIM_RETURN_IF_ERROR(CheckSize(width_px, height_px));
  std::string out;
  SurfacePtr surface(png ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px)
                         : cairo_svg_surface_create_for_stream(&AppendToString, &out, width_px,
                                                               height_px));
  TAPSIM_RETURN_IF_ERROR(DrawOn(std::move(surface), png, absl::StrCat("a ", format, " picture"),
                                draw, [&](cairo_surface_t* s) {
                                  return cairo_surface_write_to_png_stream(s, &AppendToString,
                                                                           &out);
                                }));
  return out;
}

}  // namespace tapsim::report
