#pragma once
//! The critical superficial velocity from replicated realizations (docs/ANALYSIS.md, "Critical
//! velocity"). One estimand, U_L: the velocity at which P(y > L | U) = 1/2, where the median order
//! parameter over seeds crosses the declared level L, a property of the physics and the run protocol,
//! the same on every design. Its estimators:
//!  (a) level: the headline set of exact sign tests in two fixed sequences (analysis/LevelCrossing.hpp),
//!      valid for any distribution of the seeds, with the magnitude set (log-symmetric seeds) and the
//!      interpolated median crossing beside it;
//!  (b) logistic: U_50, the same number under a logistic P(y > L | U), by Firth-penalised logistic
//!      regression (Firth 1993); the test of slope 0 compares the full model's penalised likelihood
//!      with its maximum at slope 0 (Heinze and Schemper 2002); a profile penalised-likelihood
//!      interval; under complete or quasi-complete separation no point estimate, only the bracket.
//! Where (a) and (b) disagree, one's assumption has failed. And one description: (c) onset, the
//! breakpoint of a broken-stick fit of log y on this design, with its residual df and tau^2; no
//! interval and no claim (its limit moves with the design).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/LevelCrossing.hpp"
#include "analysis/Stats.hpp"
#include "layout/Estimator.hpp"

namespace riser::analysis {

//! Per distinct velocity: count, mean of z and its moderated variance (Smyth 2004: the sample
//! variance shrunk toward the pooled one with prior_df degrees of freedom).
struct PointMeans {
  std::vector<double> u, n, mean, var;
  double pooled_var = 0.0;
  double pooled_df = 0.0;
  double tau2 = 0.0;  //!< between-velocity discrepancy variance added to each mean's variance
  //! Weight of velocity j's mean: 1 / (var_j / n_j + tau2).
  double weight(std::size_t j) const { return 1.0 / (var[j] / n[j] + tau2); }
};
PointMeans pointMeans(const std::vector<double>& u, const std::vector<double>& z, double prior_df);

struct OnsetFit {
  bool ok = false;
  std::string why;                   //!< when !ok
  double uc = 0, a = 0, b = 0, d = 0;  //!< log y = a + b (U - u_mean) + d (uc - U)_+
  double u_mean = 0;
  double sse = 0;                    //!< weighted residual sum of squares of the means at uc
  double null_a = 0, null_b = 0, sse_null = 0;  //!< log y = null_a + null_b (U - u_mean)
  double tau2 = 0.0;                 //!< discrepancy variance (Paule-Mandel) the weights include
  std::size_t n = 0, distinct = 0;
  std::vector<double> grid, profile; //!< uc candidates and sse(uc)
};
//! `z` = log of the order parameter (callers clamp at a floor first).
OnsetFit fitOnset(const std::vector<double>& u, const std::vector<double>& z, double prior_df);
//! The weighted SSE of the onset model with its breakpoint held at `uc` (inf when it cannot be fitted).
double onsetSseAt(const std::vector<double>& u, const std::vector<double>& z, double prior_df, double uc,
                  double tau2 = 0.0);

//! logit P = b0 + b1 (U - u_mean), Firth-penalised maximum likelihood.
struct LogisticFit {
  bool ok = false;
  std::string why;
  double b0 = 0, b1 = 0, u_mean = 0;
  double u50 = 0;                   //!< u_mean - b0 / b1
  double pll = 0;                   //!< penalised log-likelihood at the maximum
  double pll_slope0 = 0;            //!< its maximum over b0 at b1 = 0, same (full-model) penalty
  double lr_stat = 0, p_value = 1;  //!< 2 (pll - pll_slope0) against chi^2(1)
  std::size_t n = 0, unstable = 0;
};
LogisticFit fitLogistic(const std::vector<double>& u, const std::vector<int>& unstable);

//! Complete or quasi-complete separation of unstable (low U) from stable (high U) realizations:
//! `lo` the largest U up to which every realization is unstable, `hi` the smallest U from which
//! every one is stable.
struct Separation {
  bool separated = false, complete = false;
  double lo = 0, hi = 0;
};
Separation separation(const std::vector<double>& u, const std::vector<int>& unstable);

//! The three estimators (layout/Estimator.hpp), in the order criticalVelocities returns them.
using layout::Estimator;
using layout::toString;
//! The method's position in a result vector ordered as criticalVelocities returns it.
constexpr std::size_t ucIndex(Estimator m) { return static_cast<std::size_t>(m); }

//! What a method's range is: the U_L confidence set, a U_50 interval, the grid's bracket under
//! separation, or nothing located.
enum class RangeKind { Set, Interval, Bracket, None };
//! "set", "ci", "bracket", "none": the range kind's name in report.json and design.json.
std::string toString(RangeKind k);
//! The inverse of toString; none for any other name.
std::optional<RangeKind> rangeKindFromString(const std::string& name);

//! One method's answer: the decision, the estimate only when supported, and its interval or bracket.
struct CriticalVelocity {
  Estimator method = Estimator::Level;
  bool supported = false;
  std::string decision;                //!< one sentence: why (not) supported
  std::optional<double> estimate;      //!< null when not supported or separated
  std::optional<double> ci_lo, ci_hi;  //!< nullopt side with `supported`: open (beyond the sampled range)
  std::string ci_method;               //!< "test inversion ...", "profile penalised likelihood", ...
  std::optional<double> bracket_lo, bracket_hi;  //!< separated data: U_50 lies in this grid gap
  std::optional<double> breakpoint;              //!< onset: the descriptive breakpoint (never an estimate)
  std::optional<LevelCrossing> crossing;         //!< level: the per-velocity classes the set is made of
  std::string validity;                //!< what the interval's coverage rests on (design caveats)
  nlohmann::json fit;                  //!< every fitted number, for report.json
  nlohmann::json toJson() const;
  //! method, supported, estimate, range (interval or bracket, null sides open), range_kind.
  nlohmann::json brief() const;
  //! The range [lo, hi] the estimand is reported in (U_L set, U_50 interval or bracket); open sides
  //! are +-inf; none when nothing is located (and always for the onset description).
  std::optional<Interval> range() const;
  RangeKind rangeKind() const;
};

//! The result of method `m` in `uc` (ordered as criticalVelocities returns it); throws
//! std::out_of_range when `uc` does not hold it, so a reordered vector cannot be misread.
const CriticalVelocity& ucOf(const std::vector<CriticalVelocity>& uc, Estimator m);

struct UcOptions {
  double confidence = 0.95;
  double significance = 0.05;
  double level = 0.6;            //!< L: the level crossing's level and the logistic's unstable threshold
  double floor = 0.02;           //!< order parameters below it are clamped before the log
  double prior_df = 2.0;
  std::uint64_t seed = 1996;
  std::size_t magnitude_min_seeds = 5;  //!< U_L: LevelOptions::magnitude_min_seeds
};

//! `stratum[i]` groups realizations of one grid point; `outcome` each realization's (empty: all
//! developed).
CriticalVelocity levelCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& stratum, const UcOptions& opt,
                                       const std::vector<Outcome>& outcome = {});
CriticalVelocity onsetCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& stratum, const UcOptions& opt);
CriticalVelocity logisticCriticalVelocity(const std::vector<double>& u, const std::vector<int>& unstable,
                                          const std::vector<int>& stratum, const UcOptions& opt);

}  // namespace riser::analysis
