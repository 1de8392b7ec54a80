#include "report/packing_picture.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "report/cairo_file.h"

namespace tapsim::report {
namespace {

struct Rgb {
  double r, g, b;
};
constexpr Rgb Hex(unsigned v) {
  return {((v >> 16) & 0xFF) / 255.0, ((v >> 8) & 0xFF) / 255.0, (v & 0xFF) / 255.0};
}
// Okabe-Ito, as client/output/plot.cc, without black.
constexpr std::array<Rgb, 7> kPalette = {Hex(0x0072B2), Hex(0xD55E00), Hex(0x009E73),
                                         Hex(0xCC79A7), Hex(0xE69F00), Hex(0x56B4E9),
                                         Hex(0xF0E442)};
constexpr Rgb kFree = Hex(0xDDDDDD);
constexpr Rgb kInk = Hex(0x222222);
constexpr Rgb kSupport = Hex(0x444444);

constexpr double kMarginPx = 30;
constexpr double kTitlePx = 36;
constexpr double kMaxSidePx = 1000;
constexpr double kMinScale = 4, kMaxScale = 80;  // pixels per d

void SetColor(cairo_t* cr, const Rgb& c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

struct View {
  double scale, x0, z_top;  // pixel = (margin + (x - x0) * scale, top + (z_top - z) * scale)
  double Px(double x) const { return kMarginPx + (x - x0) * scale; }
  double Pz(double z) const { return kTitlePx + (z_top - z) * scale; }
};

void Draw(cairo_t* cr, const sim::Bed& bed, const sim::Supports& s, const sim::ArchStats& a,
          const std::string& title, const View& v, double w_px, double h_px) {
  const sim::Container& c = bed.container;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  // Disks.
  cairo_set_line_width(cr, 1);
  for (int i = 0; i < bed.size(); ++i) {
    const int arch = i < static_cast<int>(a.arch_of.size()) ? a.arch_of[i] : -1;
    cairo_new_sub_path(cr);
    cairo_arc(cr, v.Px(bed.pos[i].x()), v.Pz(bed.pos[i].z()), bed.radius[i] * v.scale, 0,
              2 * std::numbers::pi);
    SetColor(cr, arch >= 0 ? kPalette[arch % kPalette.size()] : kFree);
    cairo_fill_preserve(cr);
    SetColor(cr, kInk);
    cairo_stroke(cr);
  }
  // Supports: centre to contact point.
  cairo_set_line_width(cr, std::max(1.0, v.scale / 25));
  SetColor(cr, kSupport);
  for (int i = 0; i < bed.size() && i < s.size(); ++i) {
    const sim::Vec3& p = bed.pos[i];
    for (int k = 0; k < s.slots(); ++k) {
      const int j = s.of[i][k];
      sim::Vec3 q;
      if (sim::IsParticleId(j) && j < bed.size()) {
        q = p + c.Separation(p, bed.pos[j]) * (bed.radius[i] / (bed.radius[i] + bed.radius[j]));
      } else if (j == sim::kFloor) {
        q = sim::Vec3(p.x(), p.y(), 0);
      } else if (j == sim::kLeftWall) {
        q = sim::Vec3(0, p.y(), p.z());
      } else if (j == sim::kRightWall) {
        q = sim::Vec3(c.width, p.y(), p.z());
      } else {
        continue;
      }
      cairo_move_to(cr, v.Px(p.x()), v.Pz(p.z()));
      cairo_line_to(cr, v.Px(q.x()), v.Pz(q.z()));
      cairo_stroke(cr);
      if (j == sim::kFloor) break;  // every slot holds the floor
    }
  }
  // Floor and walls.
  SetColor(cr, kInk);
  cairo_set_line_width(cr, 2);
  cairo_move_to(cr, 0, v.Pz(0));
  cairo_line_to(cr, w_px, v.Pz(0));
  cairo_stroke(cr);
  if (c.periodic_x()) {
    const double dash[] = {6, 4};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, 1);
  }
  for (double x : {0.0, c.width}) {
    cairo_move_to(cr, v.Px(x), kTitlePx);
    cairo_line_to(cr, v.Px(x), v.Pz(0));
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  // Title.
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 14);
  cairo_move_to(cr, kMarginPx, 22);
  cairo_show_text(cr, title.c_str());
  (void)h_px;
}

}  // namespace

absl::Status WritePackingPicture(const sim::Bed& bed, const sim::Supports& supports,
                                 const sim::ArchStats& arches, const std::string& title,
                                 const std::string& path) {
  if (!IsPictureFileName(path)) {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "': want a .png or .svg file name"));
  }
  if (bed.radius.size() != bed.pos.size() || supports.size() != bed.size()) {
    return absl::InvalidArgumentError("picture: bed and supports sizes differ");
  }
  // The drawn region: x from min(0, x - r) to max(width, x + r), z from 0 to the top.
  double x_lo = 0, x_hi = bed.container.width, z_hi = 1;
  for (int i = 0; i < bed.size(); ++i) {
    x_lo = std::min(x_lo, bed.pos[i].x() - bed.radius[i]);
    x_hi = std::max(x_hi, bed.pos[i].x() + bed.radius[i]);
    z_hi = std::max(z_hi, bed.pos[i].z() + bed.radius[i]);
  }
  const double span = std::max(x_hi - x_lo, z_hi);
  const double scale = std::clamp(kMaxSidePx / span, kMinScale, kMaxScale);
  const View view{scale, x_lo, z_hi};
  const int w_px = static_cast<int>(std::ceil(2 * kMarginPx + (x_hi - x_lo) * scale));
  const int h_px = static_cast<int>(std::ceil(kTitlePx + kMarginPx + z_hi * scale));
  if (w_px > 32767 || h_px > 32767) {
    return absl::InvalidArgumentError("picture: the packing is too large to draw");
  }
  return DrawToFile(path, w_px, h_px, [&](cairo_t* cr) {
    Draw(cr, bed, supports, arches, title, view, w_px, h_px);
  });
}

}  // namespace tapsim::report
