// Packing fraction of a bed, exactly as MODELS.md ("Packing fraction") says.
//
// The bed height h is either the top of the highest particle (models whose
// particles all rest on supports: A, B, D) or a robust top (model C, which
// leaves particles "in the air"): the mean top height (z + r) of the n highest
// particles, n = floor(W/d) in 2D and floor(W*D/d^2) in 3D (at least 1).
//
// The main window is the band h/4 <= z <= 3h/4 over the whole cross-section;
// the half-width window is the same band restricted to the central half of
// the width, W/4 <= x <= 3W/4 (and D/4 <= y <= 3D/4 in 3D). phi is the
// particle area (volume) inside the window divided by the window's area
// (volume), computed from the exact overlap of each particle with the window:
// circular segments and disk-rectangle intersections in 2D, spherical slabs
// in 3D. Periodic images are taken into account. Centres are never counted.
#ifndef TAPSIM_SIM_ANALYSIS_PACKING_FRACTION_H_
#define TAPSIM_SIM_ANALYSIS_PACKING_FRACTION_H_

#include "sim/bed.h"

namespace tapsim::sim {

enum class HeightRule { kHighestTop, kRobustTop };

struct PackingMeasure {
  double height = 0;    // h, in d
  double phi = 0;       // main window [h/4, 3h/4], whole cross-section
  double phi_half = 0;  // same band, central half of the width
};

// REQUIRES: bed non-empty. Returns h in d.
double BedHeight(const Bed& bed, HeightRule rule);

// Fraction of the band z0 <= z <= z1 (whole cross-section) covered by particles.
// REQUIRES: z1 > z0.
double PhiInBand(const Bed& bed, double z0, double z1);

// Fraction of the box x0 <= x <= x1 (y0 <= y <= y1 in 3D), z0 <= z <= z1 covered
// by particles. Periodic axes wrap. REQUIRES: x1 > x0, z1 > z0 (and y1 > y0).
double PhiInBox(const Bed& bed, double x0, double x1, double y0, double y1, double z0, double z1);

// Both windows for the bed height given by `rule`.
PackingMeasure MeasurePacking(const Bed& bed, HeightRule rule);

// Exact area of a disk (centre cx, cz, radius r) inside the rectangle
// [x0, x1] x [z0, z1]. Exposed for tests and for other analyses.
double DiskRectangleArea(double cx, double cz, double r, double x0, double x1, double z0,
                         double z1);

// Exact area of a disk of radius r, centre at height cz, inside z0 <= z <= z1.
double DiskBandArea(double cz, double r, double z0, double z1);

// Exact volume of a sphere of radius r, centre at height cz, inside z0 <= z <= z1.
double SphereSlabVolume(double cz, double r, double z0, double z1);

// Volume of a sphere inside an axis-aligned box, to a relative accuracy of
// about 1e-13 (the exact disk-rectangle area integrated over z by adaptive
// Gauss-Legendre quadrature split at every kink of the integrand).
double SphereBoxVolume(const Vec3& c, double r, const Vec3& lo, const Vec3& hi);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_ANALYSIS_PACKING_FRACTION_H_
