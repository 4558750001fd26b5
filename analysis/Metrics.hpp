#pragma once
//! Per-realization metrics from one HDF5 file (docs/OUTPUT.md layout), and their cache
//! runs/<id>.metrics.json keyed by the file's size and mtime and the settings hash.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Clusters.hpp"
#include "analysis/ClusterDynamics.hpp"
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
  double central_share = 0.0;      // [-] share of the clusters' solids whose centroid is in the central band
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

//! The numbers the developed-state check judges (docs/ANALYSIS.md, "Developed-state check"); the
//! thresholds are applied by the study analysis, so the cache does not depend on them.
struct DevelopedNumbers {
  double particles_per_cell = 0.0;  // mean simulated particles per developed cell and snapshot
  // Two halves of the developed window: hold-up (mean c of the developed cells per snapshot) ...
  double holdup_first = 0.0, holdup_second = 0.0, holdup_z = 0.0;
  // ... and the relative excess RMS of each half, with the z of the halves' excess variances.
  double order_first = 0.0, order_second = 0.0, order_z = 0.0;
  // /series over the developed window [t_discard, end]: particles injected, the domain's gain and
  // the particles that left through the top and the bottom. window_samples < 2: no window.
  long long window_samples = 0, window_injected = 0, window_gain = 0, window_left_top = 0, window_left_bottom = 0;
  double window_mean_in_domain = 0.0;  // mean simulated particles in the domain over the window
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
  // Corrected for the finite number of simulated particles: c = kappa N per cell, N Poisson for a
  // homogeneous suspension, so var(c) has the floor kappa * mean_c (docs/ANALYSIS.md).
  double kappa = 0.0;                   // solid fraction per simulated particle: sum c / sum N
  double dispersion_index = 0.0;        // var(c) / (kappa mean_c): 1 homogeneous, > 1 structure
  double dispersion_index_se = 0.0;
  double rms_excess = 0.0;              // sqrt(max(var(c) - kappa mean_c, 0))
  double rms_excess_se = 0.0;
  double rms_excess_rel = 0.0;          // rms_excess / mean_c: the default order parameter
  double rms_excess_rel_se = 0.0;
  double rms_profile_rel = 0.0;         // RMS of the time-mean field about mean_c, / mean_c (steady profile)
  double rms_fluct_excess_rel = 0.0;    // excess RMS of c about its time mean per cell, / mean_c
  DevelopedNumbers developed;
  MassBalance mass;
  ClusterSummary clusters;
  ClusterDynamics dynamics;  // tracking between snapshots, velocities in and behind clusters
  //! The filter spectrum (docs/ANALYSIS.md, "Filter"): the relative excess RMS and the dispersion
  //! index on boxes of k x k solver cells, k = 1, 2, 4, 8 where k divides both ny and nz.
  std::vector<int> spectrum_cells;
  std::vector<double> spectrum_excess_rel, spectrum_dispersion;

  //! The metrics' JSON form (report.json's realizations[].metrics and the cache): every field at
  //! the JSON pointer visitMetricFields gives it; fromJson throws when one is missing.
  nlohmann::json toJson() const;
  static RealizationMetrics fromJson(const nlohmann::json& j);
};

//! Every stored field of RealizationMetrics once, with its JSON pointer: the one list the JSON
//! writer and reader (analysis/MetricsCache.cpp) both walk, so a field added here is cached and in
//! report.json without a second edit. M is RealizationMetrics or const RealizationMetrics; V has
//! field(pointer, member) for every member type used here, and dynamics(pointer, member).
template <class M, class V>
void visitMetricFields(M& m, V& v) {
  v.field("/scene_hash", m.scene_hash);
  v.field("/seed", m.seed);
  v.field("/grid/ny", m.ny);
  v.field("/grid/nz", m.nz);
  v.field("/grid/width", m.width);
  v.field("/grid/height", m.height);
  v.field("/frames_total", m.frames_total);
  v.field("/frames_used", m.frames_used);
  v.field("/rows/0", m.row_begin);
  v.field("/rows/1", m.row_end);
  v.field("/t_first", m.t_first);
  v.field("/t_last", m.t_last);
  v.field("/mean_c", m.mean_c);
  v.field("/holdup_channel", m.holdup_channel);
  v.field("/rms_abs", m.rms_abs);
  v.field("/rms_rel", m.rms_rel);
  auto& vs = m.variance_series;
  v.field("/variance_series/n", vs.n);
  v.field("/variance_series/tau", vs.tau);
  v.field("/variance_series/n_eff", vs.n_eff);
  v.field("/variance_series/se_mean", vs.se_mean);
  v.field("/variance_series/se_batch", vs.se_batch);
  v.field("/variance_series/batches", vs.batches);
  v.field("/rms_se", m.rms_se);
  v.field("/rms_rel_se", m.rms_rel_se);
  v.field("/rms_se_batch", m.rms_se_batch);
  v.field("/kappa", m.kappa);
  v.field("/dispersion_index", m.dispersion_index);
  v.field("/dispersion_index_se", m.dispersion_index_se);
  v.field("/rms_excess", m.rms_excess);
  v.field("/rms_excess_se", m.rms_excess_se);
  v.field("/rms_excess_relative", m.rms_excess_rel);
  v.field("/rms_excess_relative_se", m.rms_excess_rel_se);
  v.field("/rms_profile_relative", m.rms_profile_rel);
  v.field("/rms_fluctuation_excess_relative", m.rms_fluct_excess_rel);
  auto& d = m.developed;
  v.field("/developed_numbers/particles_per_cell", d.particles_per_cell);
  v.field("/developed_numbers/holdup_first", d.holdup_first);
  v.field("/developed_numbers/holdup_second", d.holdup_second);
  v.field("/developed_numbers/holdup_z", d.holdup_z);
  v.field("/developed_numbers/order_first", d.order_first);
  v.field("/developed_numbers/order_second", d.order_second);
  v.field("/developed_numbers/order_z", d.order_z);
  v.field("/developed_numbers/window_samples", d.window_samples);
  v.field("/developed_numbers/window_injected", d.window_injected);
  v.field("/developed_numbers/window_gain", d.window_gain);
  v.field("/developed_numbers/window_left_top", d.window_left_top);
  v.field("/developed_numbers/window_left_bottom", d.window_left_bottom);
  v.field("/developed_numbers/window_mean_in_domain", d.window_mean_in_domain);
  auto& mb = m.mass;
  v.field("/mass_balance/ok", mb.ok);
  v.field("/mass_balance/samples", mb.samples);
  v.field("/mass_balance/max_discrepancy", mb.max_discrepancy);
  v.field("/mass_balance/injected", mb.injected);
  v.field("/mass_balance/particles_in_domain", mb.in_domain);
  v.field("/mass_balance/left_top", mb.left_top);
  v.field("/mass_balance/left_bottom", mb.left_bottom);
  auto& c = m.clusters;
  v.field("/clusters/threshold", c.threshold);
  v.field("/clusters/snapshots", c.snapshots);
  v.field("/clusters/total", c.total);
  v.field("/clusters/per_snapshot", c.per_snapshot);
  v.field("/clusters/mean_cells", c.mean_cells);
  v.field("/clusters/mean_area", c.mean_area);
  v.field("/clusters/mean_solids", c.mean_solids);
  v.field("/clusters/solids_in_clusters", c.solids_in_clusters);
  v.field("/clusters/wall_share", c.wall_share);
  v.field("/clusters/central_share", c.central_share);
  v.field("/clusters/mean_y_over_w", c.mean_y_over_w);
  v.field("/clusters/mean_aspect", c.mean_aspect);
  v.field("/clusters/mean_v_index", c.mean_v_index);
  v.field("/clusters/largest_area", c.largest_area);
  v.field("/clusters/wall_strands", c.wall_strands);
  v.field("/clusters/v_shaped", c.v_shaped);
  v.field("/clusters/other", c.other);
  v.field("/clusters/size_hist", c.size_hist);
  v.field("/clusters/position_hist", c.position_hist);
  v.dynamics("/dynamics", m.dynamics);
  v.field("/filter_spectrum/cells", m.spectrum_cells);
  v.field("/filter_spectrum/rms_excess_relative", m.spectrum_excess_rel);
  v.field("/filter_spectrum/dispersion_index", m.spectrum_dispersion);
}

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
