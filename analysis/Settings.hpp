#pragma once
//! Analysis settings: the study's developed region and its `analysis` block, parsed once and
//! validated (unknown keys and wrong types name the JSON path). Defaults are documented in
//! docs/ANALYSIS.md; `toJson()` is the effective, fully resolved settings (written to the report
//! and hashed for the metrics cache).
#include <cstdint>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

namespace riser::analysis {

//! Bumped whenever a per-realization metric changes meaning, so stale caches are recomputed.
inline constexpr int kMetricsVersion = 1;

struct DevelopedRegion {
  double t_discard = 0.0;                                  // [s] snapshots with t >= t_discard
  double z_min = 0.0;                                      // [m] cell centres z_min <= z <= z_max
  double z_max = std::numeric_limits<double>::infinity();  // [m]
  bool given = false;  //!< false: not in the index nor the spec (the report says so)
};

struct ClusterSettings {
  double threshold_factor = 2.0;  // [-] cluster cells: c > factor * developed mean of c
  double threshold = -1.0;        // [-] absolute solid-fraction threshold; < 0: use the factor
  int connectivity = 8;           // 8 (edges and corners) or 4 (edges only)
  int min_cells = 1;              // smaller regions are not clusters
  double wall_band = 0.1;         // [-] near-wall cells: centre within wall_band * W of a wall
  double wall_share_min = 0.5;    // [-] wall strand: near-wall share of solids at least this
  double central_band = 0.25;     // [-] V candidate: |y_c/W - 1/2| <= central_band
  double v_index_min = 0.3;       // [-] V-shaped: v_index at least this
};

struct UnstableRule {
  std::string metric = "rms_relative";  // "rms_relative" or "rms_absolute"
  double threshold = 0.5;               // a realization is unstable when metric > threshold
};

struct AnalysisSettings {
  DevelopedRegion developed;
  ClusterSettings cluster;
  UnstableRule unstable;
  std::string velocity_key = "gas.superficial_velocity";
  double confidence = 0.95;     // [-] level of every interval
  double significance = 0.05;   // [-] level of the transition tests
  int bootstrap_resamples = 2000;   // per-point bootstrap of means
  int uc_resamples = 1000;          // bootstrap over seeds for U_c
  std::uint64_t bootstrap_seed = 1996;
  int sequence_frames = 8;      // frames in the Fig. 3 style time sequence
  bool exclude_mass_imbalance = true;

  nlohmann::json toJson() const;
  //! hex16 of the canonical dump of toJson() and kMetricsVersion: the metrics cache key.
  std::string hash() const;
};

//! Parse `analysis` (object or null) and `developed` (object or null). `origin` prefixes errors
//! (e.g. "results/demo/index.json"). Throws riser::SceneError naming the JSON path.
AnalysisSettings parseSettings(const nlohmann::json& analysis, const nlohmann::json& developed,
                               const std::string& origin);

}  // namespace riser::analysis
