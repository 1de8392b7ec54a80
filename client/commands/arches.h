// `tapsim arches PACKING`: the supports and arches of a packing (MODELS.md,
// "Supports and arches"). Supports come from the deposition history when the
// file records them (the support columns tapsim writes for models A, B, D);
// otherwise, or on request, from the geometric rule (contacts detected with a
// tolerance, the fallback of rule 5), reported as such. Arches out. Runs
// locally; needs no server.
//
//   $ tapsim arches bed.csv --width 12.39 --picture bed.png   # geometric
//   $ tapsim arches point-3.xyz --supports both               # recorded vs geometric
//   $ tapsim arches frame.xyz --format json
//
// The packing file is read by client/packing_file.h (CSV or extended XYZ).
#ifndef TAPSIM_CLIENT_COMMANDS_ARCHES_H_
#define TAPSIM_CLIENT_COMMANDS_ARCHES_H_

#include <cstdio>
#include <string>
#include <vector>

#include "client/packing_file.h"
#include "sim/analysis/supports.h"

namespace tapsim::client {

// Soft-particle packings (DEM, experiments' detected centres) overlap by a
// few per cent of a diameter at most; hard-particle ones by rounding only.
inline constexpr double kDefaultMaxOverlap = 0.05;

struct ArchesOptions {
  std::string packing;        // the file
  ContainerChoice container;  // --dim, --width, --depth, --boundary
  double tolerance = sim::kContactTolerance;  // relative to the mean diameter
  // The deepest overlap between two particles the packing may hold, as a
  // fraction of the smaller diameter of the pair; a deeper one is refused
  // (naming both lines) before any analysis, since a bed of particles piled
  // on each other has no meaningful supports and costs quadratic time.
  double max_overlap = kDefaultMaxOverlap;
  std::string picture;        // "" or FILE.png|svg
  std::string format = "table";
  // "recorded" (the file's support columns), "geometric" (the rule, with
  // `tolerance`), "both" (each, recorded first), or "": recorded when the
  // file has support columns usable for the bed's dim, else geometric.
  std::string supports;
  // The wedge diagnostic (sim::WithoutHighMutualLinks): for each H, every
  // analysis again with the mutual links whose contact lies more than H d
  // above the lower particle's centre left out, as source "<source>-hH"
  // (recorded-h0.3), after the full count. Each H finite, >= 0; at most
  // kMaxLinkCuts of them.
  std::vector<double> link_cuts;
};

inline constexpr int kMaxLinkCuts = 16;

// Prints the summary on `out`, per analysis: which supports (recorded or
// geometric), particles, stable particles, arches, mean arch size, particles
// in arches (count and fraction) and n(s).
// table: a "supports" line, then aligned lines, then "size count" rows (with
// both: one column per analysis); csv: the header
// particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches,supports
// and one row per analysis; json: an object with those fields and
// "size_counts": {"2": n, ...} (mean_arch_size null when there is no arch),
// with both (or --link-cut) an array of the objects. With link_cuts, each
// analysis is followed by its cut ones; "stable" stays the full count.
// The picture draws the chosen supports (with both: the recorded ones).
// Exit 2 for bad flags, a malformed or missing packing file, or recorded
// supports asked of a file without them (or of a 3D record projected by
// --dim 2); 1 when the recorded supports break the conventions of
// sim::ValidateSupports or the picture cannot be written; else 0.
int ArchesCommand(const ArchesOptions& options, std::FILE* out = stdout);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_ARCHES_H_
