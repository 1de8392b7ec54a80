// A bed as extended XYZ text (the format OVITO, ASE and `tapsim arches`
// read), with each particle's arch and support ids when the model records
// supports. Pure: it returns the text; the caller decides where it goes.
//
//   std::string xyz = FormatExtendedXyz(model.bed(), model.supports(),
//                                       "point=3 epsilon=0.5 model=B taps=120");
//
// The text, for N particles (lengths in particle diameters d):
//
//   N
//   Lattice="W 0 0 0 D 0 0 0 H" Properties=species:S:1:pos:R:3:radius:R:1[:arch:I:1:
//     support1:I:1:support2:I:1[:support3:I:1]] pbc="X Y F" [support_codes="..."] COMMENT
//   X x y z r [arch s1 s2 [s3]]        (one line per particle, in bed order)
//
// - Lattice: the container as a box from the origin: W its width, D its depth
//   (3D) or 1 (2D, where every y is 0: a slab one diameter thick), H the top
//   of the highest particle (at least 1). There is no lid: H only frames the
//   bed.
// - pbc: "T F F" for a 2D periodic container, "F F F" for 2D walls (hard or
//   soft), "T T F" in 3D (periodic in x and y); z (the floor) never is.
// - Per particle: species "X" (a dummy element: kXyzSpecies), the centre
//   (x, y, z) with z the height above
//   the floor, the radius. With supports, then the particle's arch (its index
//   in FindArches(*supports).arch_of, numbered by smallest member; -1 when in
//   no arch) and its supports exactly as Supports stores them: 2 columns in
//   2D, 3 in 3D, each a particle index (0-based, the line order) or one of
//     -1 none (an empty slot), -2 the floor, -3 the left wall (x = 0),
//     -4 the right wall (x = W)   (sim/analysis/supports.h: kNone .. kRightWall)
//   The same codes are written on the comment line as
//   support_codes="-1:none -2:floor -3:left_wall -4:right_wall".
// - Doubles in shortest round-trip form (util/format.h): the text reads back
//   to the same doubles, bit for bit, and the same bed gives the same bytes.
// - COMMENT is appended verbatim after one space (empty: nothing); give it as
//   key=value pairs separated by spaces, values with spaces in double quotes.
#ifndef TAPSIM_SIM_ANALYSIS_PACKING_XYZ_H_
#define TAPSIM_SIM_ANALYSIS_PACKING_XYZ_H_

#include <string>

#include "absl/strings/string_view.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"

namespace tapsim::sim {

// The species name every particle gets (monodisperse or not: radius tells):
// "X", the dummy element that ASE (ase.io.read) and other extended-XYZ
// readers take as "no element" (files of tapsim before 0.2 say "P", read as
// phosphorus by them; tapsim reads both, the species is not used).
inline constexpr char kXyzSpecies[] = "X";

// REQUIRES: bed.pos and bed.radius of one size; supports null or of
// bed.size() particles and dim bed.dim(). A supports record of another size
// (a model that broke the contract) is left out rather than misaligned.
std::string FormatExtendedXyz(const Bed& bed, const Supports* supports,
                              absl::string_view comment);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_ANALYSIS_PACKING_XYZ_H_
