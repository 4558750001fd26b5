#pragma once
// Bitwise comparison of two realization files: every dataset under /series, /fields and
// /particles/final that both hold; and the stored bytes of every dataset of a file (the golden
// fingerprints).
#include <gtest/gtest.h>
#include <hdf5.h>

#include "tests/common/Datasets.hpp"

#include <map>
#include <string>
#include <vector>

#include "core/io/H5.hpp"

namespace riser::test {

inline const std::vector<std::string>& doubleSeries() {
  static const std::vector<std::string> v = {"time", "temperature_translational", "temperature_rotational",
                                             "kinetic_energy", "simple_residual"};
  return v;
}
inline const std::vector<std::string>& intSeries() {
  static const std::vector<std::string> v = {"step", "particles_in_domain", "injected", "left_top", "left_bottom",
                                             "collisions", "wall_collisions", "subcycled_cells", "nanbu_violations",
                                             "floored_cells", "simple_iterations", "unconverged_steps"};
  return v;
}

//! Expect every dataset of a and b to be bitwise equal; returns the number compared.
inline int expectSameDatasets(const std::string& a, const std::string& b) {
  h5::File fa = h5::File::openRead(a), fb = h5::File::openRead(b);
  int n = 0;
  for (auto& k : doubleSeries()) {
    EXPECT_EQ(fa.readDoubles("/series/" + k), fb.readDoubles("/series/" + k)) << k;
    ++n;
  }
  for (auto& k : intSeries()) {
    EXPECT_EQ(fa.readInts("/series/" + k), fb.readInts("/series/" + k)) << k;
    ++n;
  }
  for (const char* k : {"y", "z", "vx", "vy", "vz", "wx", "wy", "wz"}) {
    EXPECT_EQ(fa.readDoubles(std::string("/particles/final/") + k), fb.readDoubles(std::string("/particles/final/") + k))
        << k;
    ++n;
  }
  if (fa.exists("/fields/time")) {
    EXPECT_EQ(fa.readDoubles("/fields/time"), fb.readDoubles("/fields/time"));
    for (const char* k : {"solid_fraction", "gas_velocity_y", "gas_velocity_z", "pressure", "particle_velocity_z",
                          "particle_count", "particle_velocity_y"}) {
      std::string name = std::string("/fields/") + k;
      EXPECT_EQ(fa.shape(name), fb.shape(name)) << name;
      for (hsize_t t = 0; t < fa.shape(name)[0]; ++t) EXPECT_EQ(fa.readFrame(name, t), fb.readFrame(name, t)) << name << " frame " << t;
      ++n;
    }
  }
  return n;
}

using riser_testdata::datasetBytes;

}  // namespace riser::test
