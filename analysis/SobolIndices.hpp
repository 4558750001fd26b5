#pragma once
//! Variance-based sensitivity of a stochastic simulator's output Y to its uncertain inputs X
//! (docs/SENSITIVITY.md). A realization is Y = Y(X, seed); f(X) = E[Y | X] its mean response.
//! The variance of one realization splits as
//!
//!   Var(Y) = Var(f(X)) + E[Var(Y | X)]                                              (1)
//!
//! and the estimands, all relative to Var(Y), are
//!   S_i   = Var(E[f | X_i]) / Var(Y)                  first-order index of input i (Sobol' 2001)
//!   S_Ti  = E[Var(f | X_~i)] / Var(Y)                 total index of input i (Homma & Saltelli 1996)
//!   seed  = E[Var(Y | X)] / Var(Y)                    intrinsic (seed) share: the total index of
//!                                                     the seed taken as one more input
//! so that sum_i S_i + seed <= 1, with equality for an additive f. The same indices relative to
//! Var(f) (the mean response's classical indices) are reported beside them.
//!
//! Estimators, from a Saltelli design (core/util/SampleDesign) whose every run has r >= 2 seeds, f
//! replaced by the mean of the r seeds of the run (ybar, noise variance sigma^2(x) / r) and s^2 the
//! runs' sample variance over the seeds (unbiased for sigma^2(x)):
//!   E[Var(Y|X)] = mean over all N (d+2) runs of s^2                    (every run's x ~ X)
//!   Var(Y)      = var(ybar over the 2N runs A, B) + (1 - 1/r) E[Var(Y|X)]-hat       by (1)
//!   V_i         = mean_j (ybar_B - mu) (ybar_ABi - ybar_A)     Saltelli et al. 2010, Table 2 (b);
//!                 Sobol' 2007. Unbiased with independent noise in the three runs; centring by the
//!                 mean mu changes only its variance (E[ybar_ABi - ybar_A] = 0)
//!   V_Ti        = mean_j [(ybar_A - ybar_ABi)^2 - (s^2_A + s^2_ABi) / r] / 2     Jansen 1999; the
//!                 second term removes the noise the squared difference picks up (sigma^2/r from
//!                 each of the two runs), run by run, so it also holds when sigma depends on x.
//! Intervals: bootstrap over the rows of the design (a row's A, B, A_B^(i) runs and all their seeds
//! resampled together, rows being the independent units of a Monte Carlo base). By default the
//! bootstrap-t (studentised with each replicate's delta-method standard error): the per-row terms
//! of the index estimators are products of outputs, heavy-tailed, so their standard error is itself
//! uncertain at moderate N and the percentile and BCa intervals (Efron 1987; BCa's acceleration
//! from the row jackknife), also offered, undercover there (docs/SENSITIVITY.md, measured coverage).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "analysis/Stats.hpp"

namespace riser::analysis {

//! The outputs of a Saltelli design: y[run * seeds + k] is realization k of run `run`, runs numbered
//! as core/util/SampleDesign's saltelliRun. Rows are the unit of the statistics: a row with a failed
//! run must be dropped whole (renumbering the rows), never patched.
struct SaltelliOutputs {
  std::size_t inputs = 0;  //!< d
  std::size_t rows = 0;    //!< N
  std::size_t seeds = 0;   //!< r, the same for every run
  std::vector<double> y;
  double at(std::size_t run, std::size_t k) const { return y[run * seeds + k]; }
};

enum class BootstrapMethod { Percentile, BCa, Studentized };

struct SobolSettings {
  double confidence = 0.95;
  int resamples = 2000;  //!< bootstrap resamples of the rows; 0: point estimates only
  std::uint64_t seed = 1996;
  BootstrapMethod method = BootstrapMethod::Studentized;  //!< the best measured coverage
};

struct Estimate {
  double value = 0;
  std::optional<Interval> ci;  //!< absent when resamples = 0
};

struct SobolResult {
  std::size_t inputs = 0, rows = 0, seeds = 0;
  Estimate mean;        //!< E[Y]
  Estimate var_total;   //!< Var(Y) of one realization, by (1)
  Estimate var_seed;    //!< E[Var(Y | X)]
  Estimate var_mean;    //!< Var(f(X)) = var_total - var_seed
  Estimate seed_share;  //!< var_seed / var_total
  std::vector<Estimate> first, total;            //!< S_i, S_Ti relative to Var(Y)
  std::vector<Estimate> first_mean, total_mean;  //!< the same relative to Var(f(X))
};

//! The indices with their intervals. Throws std::invalid_argument for inputs = 0, rows < 2,
//! seeds < 2, a y of the wrong size or a non-finite y. Deterministic in (outputs, settings).
SobolResult sobolIndices(const SaltelliOutputs& out, const SobolSettings& s);

//! The distribution of Y under the inputs' distribution and the seeds: the realizations of the A
//! and B runs (2 N r values; the A_B^(i) runs are left out because they repeat A's and B's
//! coordinates). sd is their sample sd: a relative O(1/N) low, because the r seeds of one run share
//! its x; var_total of SobolResult is the unbiased value.
struct OutputDistribution {
  std::size_t n = 0;
  double mean = 0, sd = 0;
  std::vector<double> probabilities, quantiles;  //!< type-7 quantiles at the asked probabilities
  std::vector<double> sorted;                    //!< the values, ascending
  //! Empirical CDF: the share of values <= y.
  double cdf(double y) const;
};
OutputDistribution outputDistribution(const SaltelliOutputs& out,
                                      const std::vector<double>& probabilities = {0.05, 0.25, 0.5, 0.75, 0.95});

}  // namespace riser::analysis
