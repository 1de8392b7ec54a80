// `tapsim arches PACKING`: the supports and arches of a packing that tapsim
// did not make (MODELS.md, "Supports and arches": contacts detected with a
// tolerance, supports by the geometric rule, arches out). Runs locally; needs
// no server.
//
//   $ tapsim arches bed.csv --width 12.39 --picture bed.png
//   $ tapsim arches frame.xyz --format json
//
// The packing file is read by client/packing_file.h (CSV or extended XYZ).
#ifndef TAPSIM_CLIENT_COMMANDS_ARCHES_H_
#define TAPSIM_CLIENT_COMMANDS_ARCHES_H_

#include <cstdio>
#include <string>

#include "client/packing_file.h"
#include "sim/analysis/supports.h"

namespace tapsim::client {

struct ArchesOptions {
  std::string packing;        // the file
  ContainerChoice container;  // --dim, --width, --depth, --boundary
  double tolerance = sim::kContactTolerance;  // relative to the mean diameter
  std::string picture;        // "" or FILE.png|svg
  std::string format = "table";
};

// Prints the summary on `out`: particles, stable particles, arches, mean
// arch size, particles in arches (count and fraction) and n(s).
// table: aligned lines, then "size count" rows; csv: the header
// particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches and one
// row; json: an object with those fields and "size_counts": {"2": n, ...}
// (mean_arch_size null when there is no arch).
// Exit 2 for bad flags or a malformed or missing packing file, 1 when the
// picture cannot be written, else 0.
int ArchesCommand(const ArchesOptions& options, std::FILE* out = stdout);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_ARCHES_H_
