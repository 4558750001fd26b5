#pragma once
//! Per-realization metrics from one HDF5 file (docs/OUTPUT.md layout), and their cache
//! runs/<id>.metrics.json keyed by the file's size and mtime and the settings hash.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Clusters.hpp"
#include "analysis/Settings.hpp"
#include "analysis/Stats.hpp"
#include "core/util/Errors.hpp"

namespace riser::analysis {

//! A realization file that is readable but must not enter the statistics (status, no
//! developed snapshots, mass balance violated ...). The message is the reason for the report.
struct RealizationRejected : Error {
  using Error::Error;
};

//! Cluster-size bins in cells: bin k holds [2^k, 2^(k+1)), the last bin is open.
inline constexpr int kSizeBins = 12;
//! Centroid position bins across the channel: 10 equal bins of y/W.
inline constexpr int kPositionBins = 10;

struct ClusterSummary {
  double threshold = 0.0;  // [-] absolute solid-fraction threshold used
  long long snapshots = 0;
  long long total = 0;
  double per_snapshot = 0.0;       // mean count per snapshot
  double mean_cells = 0.0;         // mean cluster size [cells]
  double mean_area = 0.0;          // [m^2]
  double mean_solids = 0.0;        // [m^2] solids per metre depth per cluster
  double solids_in_clusters = 0.0; // [-] share of the developed region's solids held in clusters
  double wall_share = 0.0;         // [-] solids-weighted near-wall share over all clusters
  double mean_y_over_w = 0.0;      // [-] mean centroid position
  double mean_aspect = 0.0;        // [-] mean extent_z / extent_y
  double mean_v_index = 0.0;       // [-] over clusters with >= 3 columns (0 if none)
  double largest_area = 0.0;       // [m^2]
  long long wall_strands = 0, v_shaped = 0, other = 0;
  std::vector<long long> size_hist = std::vector<long long>(kSizeBins, 0);
  std::vector<long long> position_hist = std::vector<long long>(kPositionBins, 0);
};

struct MassBalance {
  bool ok = true;
  long long samples = 0;
  long long max_discrepancy = 0;  // max |injected - in_domain - left_top - left_bottom|
  long long injected = 0, in_domain = 0, left_top = 0, left_bottom = 0;  // final sample
};

struct RealizationMetrics {
  std::string scene_hash;
  long long seed = 0;
  int ny = 0, nz = 0;
  double width = 0.0, height = 0.0;  // [m]
  long long frames_total = 0, frames_used = 0;
  int row_begin = 0, row_end = 0;  // developed rows [begin, end)
  double t_first = 0.0, t_last = 0.0;
  double mean_c = 0.0;          // mean solid fraction over the developed region (= hold-up there)
  double holdup_channel = 0.0;  // mean solid fraction over the whole channel, developed times
  double rms_abs = 0.0;         // sqrt(mean((c - mean_c)^2)) over developed cells and times
  double rms_rel = 0.0;         // rms_abs / mean_c
  Correlation variance_series;  // of the per-snapshot mean square deviation s_t
  double rms_se = 0.0;          // standard error of rms_abs from n_eff (delta method)
  double rms_rel_se = 0.0;
  double rms_se_batch = 0.0;    // the same from batch means (cross-check)
  MassBalance mass;
  ClusterSummary clusters;

  nlohmann::json toJson() const;
  static RealizationMetrics fromJson(const nlohmann::json& j);
};

//! Reads and checks the file (status complete, /fields/solid_fraction [t,z,y], /fields/time,
//! /series/*) and computes every metric. Throws IoError for unreadable files, RealizationRejected
//! for readable ones that must be excluded.
RealizationMetrics computeMetrics(const std::string& path, const AnalysisSettings& settings);

//! Cached computeMetrics: uses cachePath if its key (size, mtime, settings hash) matches the
//! file, otherwise computes and rewrites it. `fromCache` tells which happened.
RealizationMetrics cachedMetrics(const std::string& path, const std::string& cachePath,
                                 const AnalysisSettings& settings, bool* fromCache = nullptr);

//! Developed rows [begin, end) of a grid: cell centres with z_min <= z <= z_max.
std::pair<int, int> developedRows(int nz, double height, const DevelopedRegion& d);

}  // namespace riser::analysis
