// A picture of a packing and its arches, drawn with cairo: PNG or SVG, chosen
// by the file extension (as client/output/plot.h).
//
// Disks are circles (3D: spheres projected on x-z, said in the title); the
// disks of each arch are filled in the arch's colour from a fixed palette
// (cycling), the others light grey. Each particle's supports are segments from
// its centre to the contact point; the floor is a line at z = 0, hard side
// walls solid lines, periodic boundaries dashed lines.
#ifndef TAPSIM_REPORT_PACKING_PICTURE_H_
#define TAPSIM_REPORT_PACKING_PICTURE_H_

#include <string>

#include "absl/status/status.h"
#include "sim/analysis/arches.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"

namespace tapsim::report {

// INVALID_ARGUMENT for an extension other than .png/.svg or sizes that do not
// match the bed; UNKNOWN if cairo cannot write the file.
absl::Status WritePackingPicture(const sim::Bed& bed, const sim::Supports& supports,
                                 const sim::ArchStats& arches, const std::string& title,
                                 const std::string& path);

}  // namespace tapsim::report

#endif  // TAPSIM_REPORT_PACKING_PICTURE_H_
