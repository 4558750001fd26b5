#pragma once
//! The critical velocity under input uncertainty (docs/ANALYSIS.md, "The critical velocity under
//! uncertain inputs"): U_L as a function of the uncertain inputs X, from a nested design, a grid of
//! velocities at every input sample (a study whose `uncertain` block is crossed with a velocity
//! grid).
//!
//! Estimand: the distribution of U_L(X) over the inputs' distribution, U_L(x) being the level
//! crossing of LevelCrossing.hpp at fixed inputs x, and how U_L moves with each input.
//! Estimator:
//!  - per input sample s, the level crossing of its own realizations (every velocity, every seed),
//!    its set [lo_s, hi_s] at the simultaneous level 1 - alpha / n (Bonferroni over the n samples),
//!    so every sample's set holds its U_L at once with probability >= 1 - alpha. The seed variance
//!    of log y is moderated towards one model (log variance linear in U) pooled over all samples of
//!    the group: a sample's two seeds at three velocities are too few for its own. If the inputs
//!    change the seed variance, the pooled model's prior degrees of freedom fall (Smyth's estimate
//!    from the excess scatter) and each sample leans on its own variances;
//!  - the interval [min_s lo_s, max_s hi_s]: it holds U_L(x_s) of every sampled input with
//!    probability >= 1 - alpha, so both the spread over the inputs (as far as the samples reach) and
//!    each sample's estimation error; like each set, it is a union of whole grid gaps;
//!  - the closed samples' interpolated crossings: their quantiles (descriptive: the interpolation
//!    inside a grid gap is not an estimate with an interval), and their least-squares regression on
//!    the inputs, each input in units of its sample sd: the effect of one sd of an input on U_L in
//!    m/s, with t intervals simultaneous over the inputs (Bonferroni; the residual holds the
//!    interpolation error and the seed noise), and R^2. Samples whose U_L is outside the grid
//!    (open sets) are censored out of both, which the report states;
//!  - a study still running: a sample with a realization not yet run waits (left out of all the
//!    above, counted); the complete samples are the design's first ones, an outcome-blind subset.
//! Nested, not a joint design over (U, x) with a model: the order parameter falls steeply across
//! the transition (fig4: 1.34 at 5 m/s, 0.61 at 5.25, 0.46 at 5.5), which no smooth monotone model
//! in U fits, while the per-sample level crossing needs no model and is the study's own estimator.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Regression.hpp"
#include "analysis/Stats.hpp"
#include "layout/StudyIndex.hpp"

namespace riser::analysis {

struct StudyResult;

struct UlSample {
  std::size_t run = 0;            //!< the input sample's index in the design
  std::vector<double> x;          //!< its inputs, in UlUnderInputs::inputs order
  std::size_t velocities = 0;          //!< velocities with a developed realization
  std::size_t realizations = 0;        //!< developed realizations
  std::size_t velocities_planned = 0;  //!< the sample's velocities in the design
  double lo = 0, hi = 0;          //!< the set at the simultaneous level (+-inf: open)
  std::optional<double> interpolated;
};

struct UlUnderInputs {
  nlohmann::json fixed;           //!< the grid values that are neither inputs nor the velocity
  std::vector<std::string> inputs;
  double confidence = 0.95;       //!< of the interval
  double each_confidence = 0.95;  //!< of each sample's set: 1 - (1 - confidence) / n
  std::size_t samples_planned = 0;  //!< input samples of the group in the index
  //! Samples with a realization not yet run (missing or running): left out of the sets, the
  //! interval, the quantiles and the effects until it lands.
  std::size_t samples_waiting = 0;
  std::vector<UlSample> samples;  //!< every complete input sample with a developed realization, by run
  std::size_t closed = 0;         //!< samples whose set is bounded on both sides
  double variance_prior_df = 0;   //!< of the seed-variance model pooled over the samples
  double lo = 0, hi = 0;          //!< the interval (+-inf: open on that side)
  std::vector<double> probabilities, quantiles;  //!< of the interpolated crossings
  //! The interpolated U_L of the closed samples on the standardized inputs; its intervals at
  //! `effects_confidence` = 1 - alpha / d (Bonferroni over the inputs). Empty effects: `effects_why_not`.
  LinearEffects regression;
  double effects_confidence = 0.95;
  std::string why_not, effects_why_not;
  nlohmann::json toJson() const;
};


//! One entry per group of the other grid keys; empty when the study has no input samples or no
//! velocity grid.
std::vector<UlUnderInputs> ulUnderInputs(const layout::StudyIndex& index, const StudyResult& r);

}  // namespace riser::analysis
