#pragma once
//! One frame of the per-cell fields written under /fields (docs/OUTPUT.md), [z][y] row-major,
//! ny x nz; made by Simulation::fieldFrame (core/run/Diagnostics.cpp), written by FieldWriter.
#include <vector>

namespace riser {

struct FieldFrame {
  std::vector<double> solid_fraction, gas_velocity_y, gas_velocity_z, pressure, particle_velocity_z, particle_count,
      particle_velocity_y;
};

}  // namespace riser
