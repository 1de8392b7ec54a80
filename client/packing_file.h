// Reading a packing that tapsim did not make (an experiment's, another code's)
// for `tapsim arches`: particle centres and radii, in particle diameters d.
//
// Two formats, told apart by content (a first line that is a whole number is
// extended XYZ, anything else CSV):
//
// - CSV: a header row naming the columns, then one row per particle. Required:
//   x, z and r (radius) or d (diameter) in 2D; x, y, z and r or d in 3D. Other
//   columns are ignored; names are case-insensitive. Blank lines and lines
//   starting with '#' are skipped. No y column means a 2D packing.
//
//     x,z,r
//     2.0,0.5,0.5
//
// - Extended XYZ: line 1 the number of particles N; line 2 a comment that may
//   hold Properties=species:S:1:pos:R:3:radius:R:1 (name:type:count triples;
//   a radius or diameter property is required, pos is required) and
//   Lattice="ax ay az bx by bz cx cy cz" (its ax and by are the container's
//   width and depth) and pbc="T F F" (periodic axes: T/F or 1/0; a 2D
//   packing periodic in x gets a periodic container unless --boundary says
//   otherwise); then N lines of whitespace-separated fields. The packing is
//   2D when every y is 0, else 3D. `tapsim packing` writes this form
//   (sim/analysis/packing_xyz.h). Its support columns, when Properties names
//   them (support1:I:1:support2:I:1 in 2D, and support3:I:1 in 3D), are read
//   as the recorded supports; its arch column and other extra columns and
//   keys are ignored.
//
// Errors name FILE:LINE.
#ifndef TAPSIM_CLIENT_PACKING_FILE_H_
#define TAPSIM_CLIENT_PACKING_FILE_H_

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"

namespace tapsim::client {

struct Packing {
  int dim = 2;                      // as read: 2 (no y, or all y = 0) or 3
  std::vector<sim::Vec3> pos;       // (x, y, z), y = 0 in 2D
  std::vector<double> radius;       // > 0
  std::vector<int> line;            // the 1-based line each particle came from
  std::optional<double> lattice_width;  // XYZ Lattice: a_x
  std::optional<double> lattice_depth;  // XYZ Lattice: b_y
  std::optional<bool> periodic_x;       // XYZ pbc: its first flag
  // XYZ support1..support<dim> columns, when present: per particle, its
  // supports as sim::Supports::of stores them (dim slots, the rest kNone).
  // Each id is a particle index (0-based line order) other than the
  // particle's own, or kNone, kFloor, kLeftWall, kRightWall; the other
  // conventions (sim::ValidateSupports) are the caller's to check.
  std::optional<std::vector<std::array<int, sim::kMaxSupports>>> supports;
};

// Parses `text`; `name` (the file name) prefixes every error: "NAME:LINE: ...".
// INVALID_ARGUMENT for malformed input: a missing column, a row with the wrong
// number of fields, a value that is not a finite number, a radius <= 0, a
// wrong particle count, no particle at all; support columns other than
// support1..support<dim> (support1 alone, a count other than 1, support3 in a
// 2D packing or its absence in a 3D one), a support id that is not an
// integer, out of range (< kRightWall or >= N) or the particle itself.
absl::StatusOr<Packing> ParsePacking(absl::string_view text, absl::string_view name);
// Reads and parses a file; NOT_FOUND when it cannot be opened.
absl::StatusOr<Packing> ReadPacking(const std::string& path);

// How the container is chosen around a packing.
struct ContainerChoice {
  int dim = 0;           // 0: the packing's; 2 projects a 3D packing (drops y)
  double width = 0;      // <= 0: unset
  double depth = 0;      // <= 0: unset
  std::string boundary;  // "", "walls" or "periodic"
};

// The bed to analyse. 2D: walls by default (periodic when the XYZ pbc says
// x is), at x = 0 and x = width, width defaulting to Lattice's a_x, then
// max(x + r); periodic needs a width (flag or Lattice). 3D: periodic in x and y, width and depth from the flags or the
// Lattice (required). Periodic coordinates are wrapped into [0, period).
// INVALID_ARGUMENT naming the flag for a bad choice.
absl::StatusOr<sim::Bed> MakeBed(const Packing& packing, const ContainerChoice& choice);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_PACKING_FILE_H_
