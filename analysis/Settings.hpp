#pragma once
//! Analysis settings: the study's developed region and its `analysis` block, parsed once and
//! validated (unknown keys and wrong types name the JSON path). Defaults are documented in
//! docs/ANALYSIS.md; `toJson()` is the effective, fully resolved settings (written to the report
//! and hashed for the metrics cache).
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riser::analysis {

//! Bumped whenever a per-realization metric changes meaning, so stale caches are recomputed.
inline constexpr int kMetricsVersion = 6;  // 5: cluster dynamics and velocities; 6: the filter box and its spectrum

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

//! The order parameter that classes a realization and that the onset fit models. The default is
//! the relative excess RMS: the fluctuation above the sampling floor of the simulated particles,
//! which does not move with N_IN (docs/ANALYSIS.md, "Order parameter").
struct UnstableRule {
  std::string metric = "rms_excess_relative";  // an order parameter of MetricRegistry.hpp, by its settings spelling
  double threshold = 0.6;                      // a realization is unstable when metric > threshold
  //! U_L's headline set: a velocity is tested in the sign-test sequences from this many counted
  //! realizations, and the magnitude test may decide there from this many developed ones, all on one
  //! side of the level (docs/ANALYSIS.md, "Critical velocity"). 5: a straddle-free 5 has a
  //! distribution-free chance of at most 1/32 under the other side's median.
  std::size_t magnitude_min_seeds = 5;
};

//! When a realization counts as developed (docs/ANALYSIS.md, "Developed-state check"). A realization
//! that fails any test is reported as "not developed: REASON" and enters no critical-velocity estimate.
struct DevelopedCheck {
  double min_particles_per_cell = 10.0;  // [-] mean simulated particles per developed cell
  double stationarity_z = 3.0;           // [-] |z| of the two-halves test that flags a drift ...
  double max_relative_drift = 0.2;       // [-] ... when the halves' means also differ by more than this
  double max_accumulation = 0.1;         // [-] share of the window's injected particles still in the domain
  double max_bottom_outflow = 0.5;       // [-] share of the window's injected particles that fell out at the bottom
};

//! The log scale of the order parameter (the level crossing and the onset description) and the
//! onset fit's weights (docs/ANALYSIS.md, "Critical velocity").
struct OnsetSettings {
  double floor = 0.02;      // [-] order parameters below this are set to it before the log (censoring floor)
  double prior_df = 2.0;    // [-] onset weights: prior degrees of freedom of the moderated per-point variances
};

//! The box over which solid fraction and simulated-particle counts are summed before the order
//! parameter's RMS and its Poisson floor are taken (docs/ANALYSIS.md, "Filter"): part of the
//! estimand, so that grids of different resolution measure the same quantity. The default is the
//! paper's cell, 4 mm x 20 mm. A solver grid that refines it (whole cells per box, whole boxes per
//! channel) is summed onto it; when it was given and a grid does not refine it, the study is
//! refused; when it was not given and a grid does not refine it, that grid's own cell is the box
//! (the report says so).
struct FilterBox {
  double width = 0.004;   // [m] lateral (y)
  double height = 0.020;  // [m] axial (z)
  bool given = false;     //!< `analysis.filter` in the spec
};

struct AnalysisSettings {
  DevelopedRegion developed;
  FilterBox filter;
  ClusterSettings cluster;
  UnstableRule unstable;
  DevelopedCheck check;
  OnsetSettings onset;
  std::string velocity_key = "gas.superficial_velocity";
  double confidence = 0.95;     // [-] level of every interval
  double significance = 0.05;   // [-] level of the transition tests
  int bootstrap_resamples = 2000;   // per-point bootstrap of means
  std::uint64_t bootstrap_seed = 1996;
  int sequence_frames = 8;      // frames in the Fig. 3 style time sequence
  double sequence_interval = 0.1;  // [s] at least this apart (0: consecutive snapshots)
  bool exclude_mass_imbalance = true;
  //! The outputs whose Sobol' indices a Saltelli study reports (docs/SENSITIVITY.md): per-point
  //! metric names (MetricRegistry's table) or "unstable", in the given order. Unset: the default
  //! list of sensitivityOutputs (analysis/InputSensitivity.hpp); toJson() has the key only when set.
  std::optional<std::vector<std::string>> sensitivity_outputs;
  std::string cache_tag;  //!< "" for the main analysis; alternative analyses cache under their own tag

  nlohmann::json toJson() const;
  //! hex16 of the canonical dump of toJson() and kMetricsVersion: the metrics cache key.
  std::string hash() const;
};

//! Parse `analysis` (object or null) and `developed` (object or null). `origin` prefixes errors
//! (e.g. "results/demo/index.json"). Throws riser::SceneError naming the JSON path.
AnalysisSettings parseSettings(const nlohmann::json& analysis, const nlohmann::json& developed,
                               const std::string& origin);

}  // namespace riser::analysis
