#pragma once
// Synthetic realization files (docs/OUTPUT.md layout) and study directories
// (docs/STUDY_LAYOUT.md) for the analysis tests, written with riser::h5::File.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace synth {

struct Run {
  int ny = 10, nz = 40;
  double width = 0.08, height = 2.0;
  std::vector<double> times;                       // snapshot times
  std::function<double(int, int, int)> field;     // (t, iz, iy) -> solid fraction
  //! (t, iz, iy) -> simulated particles in the cell; unset: round(field / kappa).
  std::function<double(int, int, int)> count;
  double kappa = 1e-4;  // solid fraction per simulated particle when `count` is unset
  //! (t, iz, iy) -> pressure [Pa], gas and particle axial velocity [m/s]: written (as
  //! /fields/pressure, gas_velocity_z, particle_velocity_z) only when set.
  std::function<double(int, int, int)> pressure, gas_vz, particle_vz;
  std::string scene = "{\"synthetic\":true}";  // the root `scene` attribute (a resolved scene for profiles)
  std::string scene_hash = "00000000deadbeef";
  long long seed = 1;
  std::string status = "complete";
  bool mass_ok = true;
  bool with_fields = true;
  bool with_counts = true;  // false: no /fields/particle_count (an old or foreign file)
  //! /series: cumulative counts per sample; unset: t = 0.1 k, k = 0..10, 100 k injected, 50 in the
  //! domain from k = 1 on, 10 k left at the bottom and the rest at the top (a developed riser).
  std::vector<double> series_time;
  std::vector<long long> injected, in_domain, left_top, left_bottom;
};

void writeRealization(const std::string& path, const Run& run);

//! A fresh temporary directory, removed by the destructor.
struct TempDir {
  std::filesystem::path path;
  TempDir();
  ~TempDir();
};

//! Reads the whole solid-fraction field back: [t][iz * ny + iy].
std::vector<std::vector<double>> readField(const std::string& path);

}  // namespace synth
