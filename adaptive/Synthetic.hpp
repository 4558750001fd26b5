#pragma once
//! A cheap synthetic riser with a known U_c, for benchmarking threshold designs (docs/ADAPTIVE.md):
//! each realization's order parameter, cost, choking and failure drawn as the real riser's are
//! distributed in the Fig. 4 study (docs/results/fig4_velocity). Model (the median curve in one of
//! three shapes, so a design is benchmarked on truths its estimator was not built from):
//!   mu(U)      kinked:     0.15 exp(0.1 (7 - U)) exp(jump (U_c - U)_+)
//!              saturating: 0.15 exp(0.1 (7 - U)) exp(log 7 / (1 + exp(8 (U - U_c))))  (a plateau
//!                          near 1.3 below U_c, as the real order parameter at 4.75-5 m/s)
//!              smooth:     0.15 + 0.45 exp(-1.8 (U - U_c))   (convex, no kink, 0.6 at U_c)
//!   y          = mu(U) exp(sd_log(U) eps) + floor_sd eps'                  (eps, eps' ~ N(0, 1))
//!   sd_log(U)  heavy: 0.05 + 0.25 / (1 + exp(2 (U - U_c)))  spread growing sixfold toward instability
//!              real:  0.01 + 0.06 / (1 + exp(4 (U - U_c)))  fig4's sizes: 0.01 far above, 0.07 below
//!   floor_sd   the residual sampling noise of the simulated particles in the excess RMS
//!   choking    below u_choke (the solids fall out of the bottom: not developed)
//!   failure    a numerical failure with probability failure_rate, at any velocity
//!   cost(U)    = cost_high + (cost_low - cost_high) / (1 + exp(4 (U - 5.3)))  [core-s], the fig4
//!                wall times: about 65 s on the homogeneous side, 230 s at U <= 5.
//! A realization is a pure function of (replicate, U, seed index).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "adaptive/Design.hpp"

namespace riser::adaptive {

struct SyntheticRiser {
  enum class Shape { Kinked, Saturating, Smooth };
  Shape shape = Shape::Kinked;
  bool real_noise = false;    // sd_log at fig4's sizes instead of the heavier default
  double uc = 5.5;            // [m/s] the shape's location (the onset of the kinked truth)
  double jump = 3.0;          // [1/(m/s)] log-slope of the rise below U_c
  double floor_sd = 0.01;     // [-] sampling-noise floor of the order parameter
  double u_choke = 4.6;       // [m/s] choking below this
  double failure_rate = 0.02; // [-]
  double cost_high = 65.0;    // [core-s] per realization, homogeneous side
  double cost_low = 230.0;    // [core-s] per realization, at and below the transition
  double threshold = 0.6;     // unstable.threshold (the default order parameter's)
  double mu(double u) const;
  double sdLog(double u) const;
  double cost(double u) const;
  Outcome draw(double u, int seed_index, std::uint64_t replicate) const;
};

//! One design's course on the synthetic riser.
struct DesignTrace {
  std::vector<Outcome> outcomes;
  analysis::CriticalVelocity final;  //!< the estimator on every outcome at the end
  double core_hours = 0;
  std::optional<StopReason> stop;  //!< none for a grid
  int batches = 0;
  nlohmann::json history = nlohmann::json::array();  //!< per batch: velocities, core-hours, range after
};

//! The adaptive design run to its stop (decide -> draw -> estimate, batch by batch).
DesignTrace runAdaptive(const ensemble::AdaptiveDesign& d, int seeds, const SyntheticRiser& truth,
                        const analysis::UcOptions& opt, std::uint64_t replicate);
//! A fixed grid: every velocity with `seeds` seeds, one estimate at the end.
DesignTrace runGrid(const std::vector<double>& u, int seeds, layout::Estimator estimator,
                    const SyntheticRiser& truth, const analysis::UcOptions& opt, std::uint64_t replicate);

//! Adaptive against the grid over many replicates (docs/ADAPTIVE.md, "Benchmark").
struct Comparison {
  int replicates = 0;
  double grid_core_hours = 0, grid_width = 0, grid_coverage = 0;    //!< means; width: median of closed ranges
  double adaptive_core_hours = 0, adaptive_width = 0, adaptive_coverage = 0;
  double adaptive_reached = 0;  //!< share of adaptive designs that stopped on the width target
  double cost_ratio = 0;        //!< grid / adaptive core-hours
  nlohmann::json toJson() const;
};
//! The grid is `grid_velocities` evenly over u_range x `grid_seeds`; the adaptive design's target
//! width is the grid's median width (so both end equally precise) unless `target_from_grid` is
//! false. Replicate r's true U_c is uc_lo + (uc_hi - uc_lo) frac(0.5 + 0.618034 r) (the same for
//! both designs): U_c is not known in advance, and a grid's precision depends on where it falls.
Comparison compare(const ensemble::AdaptiveDesign& d, int seeds, int grid_velocities, int grid_seeds,
                   SyntheticRiser truth, const analysis::UcOptions& opt, int replicates, double uc_lo,
                   double uc_hi, bool target_from_grid = true);

}  // namespace riser::adaptive
