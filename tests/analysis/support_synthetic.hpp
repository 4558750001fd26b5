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
  std::string scene_hash = "00000000deadbeef";
  long long seed = 1;
  std::string status = "complete";
  bool mass_ok = true;
  bool with_fields = true;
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
