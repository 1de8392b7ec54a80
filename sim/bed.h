// Particle state of a granular bed: a value type, copied freely.
//
// Positions are (x, y, z) with z the height above the floor; in 2D y is 0.
// Radii are per particle (monodisperse beds use 0.5 everywhere).
#ifndef TAPSIM_SIM_BED_H_
#define TAPSIM_SIM_BED_H_

#include <vector>

#include "Eigen/Core"
#include "sim/geometry/container.h"

namespace tapsim::sim {

using Vec3 = Eigen::Vector3d;

struct Bed {
  Container container;
  std::vector<Vec3> pos;       // centres, in d
  std::vector<double> radius;  // in d

  int size() const { return static_cast<int>(pos.size()); }
  int dim() const { return container.dim; }
  // Area (2D) or volume (3D) of particle i.
  double ParticleMeasure(int i) const;
  // Height of the centre of mass, in d.
  double CenterOfMassHeight() const;
  // Top of the highest particle (max z + r), 0 for an empty bed.
  double HighestTop() const;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_BED_H_
