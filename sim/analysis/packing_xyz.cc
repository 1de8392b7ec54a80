#include "sim/analysis/packing_xyz.h"

#include <algorithm>
#include <vector>

#include "absl/strings/str_cat.h"
#include "sim/analysis/arches.h"
#include "util/format.h"

namespace tapsim::sim {
namespace {

std::string CommentLine(const Bed& bed, bool with_supports, int slots,
                        absl::string_view comment) {
  const Container& c = bed.container;
  const double depth = c.dim == 3 ? c.depth : 1.0;
  const double height = std::max(1.0, bed.HighestTop());
  std::string line = absl::StrCat("Lattice=\"", ShortestDouble(c.width), " 0 0 0 ",
                                  ShortestDouble(depth), " 0 0 0 ", ShortestDouble(height),
                                  "\" Properties=species:S:1:pos:R:3:radius:R:1");
  if (with_supports) {
    absl::StrAppend(&line, ":arch:I:1");
    for (int k = 1; k <= slots; ++k) absl::StrAppend(&line, ":support", k, ":I:1");
  }
  absl::StrAppend(&line, " pbc=\"", c.periodic_x() ? "T" : "F", " ", c.periodic_y() ? "T" : "F",
                  " F\"");
  if (with_supports) {
    absl::StrAppend(&line, " support_codes=\"", kNone, ":none ", kFloor, ":floor ", kLeftWall,
                    ":left_wall ", kRightWall, ":right_wall\"");
  }
  if (!comment.empty()) absl::StrAppend(&line, " ", comment);
  return line;
}

}  // namespace

std::string FormatExtendedXyz(const Bed& bed, const Supports* supports,
                              absl::string_view comment) {
  const int n = bed.size();
  if (supports != nullptr && (supports->size() != n || supports->dim != bed.dim())) {
    supports = nullptr;
  }
  const int slots = supports != nullptr ? supports->slots() : 0;
  std::vector<int> arch_of;
  if (supports != nullptr) arch_of = FindArches(*supports).arch_of;

  std::string text = absl::StrCat(n, "\n", CommentLine(bed, supports != nullptr, slots, comment),
                                  "\n");
  text.reserve(text.size() + static_cast<size_t>(n) * 80);
  for (int i = 0; i < n; ++i) {
    const Vec3& p = bed.pos[i];
    absl::StrAppend(&text, kXyzSpecies, " ", ShortestDouble(p.x()), " ", ShortestDouble(p.y()),
                    " ", ShortestDouble(p.z()), " ", ShortestDouble(bed.radius[i]));
    if (supports != nullptr) {
      absl::StrAppend(&text, " ", arch_of[i]);
      for (int k = 0; k < slots; ++k) absl::StrAppend(&text, " ", supports->of[i][k]);
    }
    text.push_back('\n');
  }
  return text;
}

}  // namespace tapsim::sim
