#pragma once
//! The critical superficial velocity U_c by two stated methods, each with a bootstrap-over-seeds
//! interval and an explicit decision whether the data support a transition at all:
//!  (a) hinge: continuous two-segment fit of RMS vs U (gsl_multifit_nlinear, started from a
//!      profile grid over the breakpoint), tested against a straight line (extra-sum-of-squares F);
//!  (b) logistic: U at which P(unstable | U) = 1/2 from a Firth-penalised logistic fit, tested
//!      against a constant probability (penalised likelihood ratio).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Stats.hpp"

namespace riser::analysis {

//! y = a + b_left * min(U - uc, 0) + b_right * max(U - uc, 0), least squares over all realizations.
struct HingeFit {
  bool ok = false;
  std::string why;  //!< when !ok
  double a = 0, b_left = 0, b_right = 0, uc = 0;
  double sse = 0;
  double line_a = 0, line_b = 0, sse_line = 0;  //!< straight line y = line_a + line_b U
  std::size_t n = 0, distinct = 0;
  double f_stat = 0, p_value = 1;  //!< hinge vs line, F(2, n - 4)
  bool used_nlinear = false;       //!< the gsl_multifit_nlinear refinement was accepted
};
HingeFit fitHinge(const std::vector<double>& u, const std::vector<double>& y);

//! logit P = b0 + b1 (U - u_mean) (Firth 1993 penalised maximum likelihood; finite under separation).
struct LogisticFit {
  bool ok = false;
  std::string why;
  double b0 = 0, b1 = 0, u_mean = 0;
  double u50 = 0;                 //!< u_mean - b0 / b1
  double lr_stat = 0, p_value = 1;  //!< penalised LR test of b1 = 0, chi^2(1)
  std::size_t n = 0, unstable = 0;
};
LogisticFit fitLogistic(const std::vector<double>& u, const std::vector<int>& unstable);

//! One method's answer: the decision, the estimate only when supported, and its interval.
struct CriticalVelocity {
  std::string method;
  bool supported = false;
  std::string decision;  //!< one sentence: why (not) supported
  std::optional<double> estimate;
  std::optional<double> ci_lo, ci_hi;  //!< nullopt with supported: unbounded (beyond the sampled range)
  int resamples = 0, failed_resamples = 0;
  nlohmann::json fit;  //!< every fitted number, for report.json
  nlohmann::json toJson() const;
};

struct UcOptions {
  double confidence = 0.95;
  double significance = 0.05;
  int resamples = 1000;
  std::uint64_t seed = 1996;
};

//! `stratum[i]` groups realizations of one grid point; the bootstrap resamples within strata.
CriticalVelocity hingeCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& stratum, const UcOptions& opt);
CriticalVelocity logisticCriticalVelocity(const std::vector<double>& u, const std::vector<int>& unstable,
                                          const std::vector<int>& stratum, const UcOptions& opt);

}  // namespace riser::analysis
