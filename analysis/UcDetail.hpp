#pragma once
//! What the critical-velocity estimators (UcLevel.cpp, UcLogistic.cpp, UcOnset.cpp) and
//! CriticalVelocity.cpp share: the number formatting of their decision texts and the design note
//! of their validity lines, kept in one place so every estimator words them the same way. Not part
//! of the analysis API.
#include <cstdio>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riser::analysis::uc_detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
inline nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

//! What the coverage of a method's range rests on, for this design's seeds per velocity;
//! `validated` the fewest seeds per velocity of the calibrated designs.
std::string designNote(const std::vector<int>& stratum, const char* method, double validated);

}  // namespace riser::analysis::uc_detail
