#pragma once
// Bitwise comparison of two realization files: every dataset under /series, /fields and
// /particles/final that both hold; and the stored bytes of every dataset of a file (the golden
// fingerprints).
#include <gtest/gtest.h>
#include <hdf5.h>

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

namespace detail {
inline herr_t collectNames(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
}  // namespace detail

//! The stored bytes of every dataset of an HDF5 file, by path (variable-length strings as their
//! text); empty if the file cannot be opened.
inline std::map<std::string, std::string> datasetBytes(const std::string& path) {
  std::map<std::string, std::string> out;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  std::vector<std::string> names;
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, detail::collectNames, &names);
  for (auto& n : names) {
    hid_t o = H5Oopen(f, n.c_str(), H5P_DEFAULT);
    if (o < 0) continue;
    if (H5Iget_type(o) == H5I_DATASET) {
      hid_t t = H5Dget_type(o), sp = H5Dget_space(o);
      hssize_t count = H5Sget_simple_extent_npoints(sp);
      std::string bytes;
      if (H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0) {
        std::vector<char*> v(static_cast<std::size_t>(count));
        hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, H5T_VARIABLE);
        if (count > 0 && H5Dread(o, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0) {
          for (auto* c : v) bytes += std::string(c ? c : "") + '\0';
          H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, v.data());
        }
        H5Tclose(mt);
      } else {
        bytes.resize(static_cast<std::size_t>(count) * H5Tget_size(t));
        if (count > 0) H5Dread(o, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
      }
      out["/" + n] = bytes;
      H5Tclose(t);
      H5Sclose(sp);
    }
    H5Oclose(o);
  }
  H5Fclose(f);
  return out;
}

}  // namespace riser::test
