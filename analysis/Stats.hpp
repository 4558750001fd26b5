#pragma once
//! Small statistics kit over GSL: descriptive statistics, Student-t and bootstrap intervals,
//! the effective sample size of a correlated series. GSL objects sit behind RAII wrappers.
#include <gsl/gsl_rng.h>

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace riser::analysis {

//! RAII gsl_rng (Mersenne Twister mt19937), seeded explicitly so that every result is reproducible.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  ~Rng();
  Rng(const Rng&) = delete;
  Rng& operator=(const Rng&) = delete;
  gsl_rng* get() const { return r_; }
  std::size_t uniformIndex(std::size_t n) const;  //!< in [0, n)
  double uniform() const;                          //!< in [0, 1)
  double gaussian(double sigma) const;

 private:
  gsl_rng* r_;
};

double mean(const std::vector<double>& x);
double sampleSd(const std::vector<double>& x);  //!< n-1 denominator; 0 for n < 2
//! Linear-interpolation quantile (type 7) of unsorted data.
double quantile(std::vector<double> x, double p);

struct Interval {
  double lo, hi;
};

//! Mean +- t_{n-1, (1+conf)/2} sd / sqrt(n) (gsl_cdf_tdist_Pinv); nullopt for n < 2.
std::optional<Interval> studentInterval(const std::vector<double>& x, double conf);
//! Percentile bootstrap interval of the mean, resampling the values with replacement.
std::optional<Interval> bootstrapMeanInterval(const std::vector<double>& x, double conf, int resamples,
                                              const Rng& rng);

//! Smallest sample given a percentile bootstrap interval (per point).
inline constexpr std::size_t kMinBootstrapSample = 10;

//! Mean, sd and both intervals of one sample (the bootstrap one from kMinBootstrapSample values).
struct Summary {
  std::size_t n = 0;
  double mean = 0, sd = 0, se = 0;
  std::optional<Interval> t_ci, boot_ci;
};
//! The same without the bootstrap: n, mean, sd, se and the Student-t interval (draws nothing).
Summary studentSummary(const std::vector<double>& x, double conf);
Summary summarize(const std::vector<double>& x, double conf, int resamples, const Rng& rng);

//! Time correlation of a series: integrated autocorrelation time by Geyer's initial positive
//! sequence, n_eff = n / tau, and the standard error of the mean from it; plus a batch-means
//! standard error (sqrt(n) batches) as a cross-check.
struct Correlation {
  std::size_t n = 0;
  double tau = 1.0;     //!< integrated autocorrelation time, 1 + 2 sum rho_k (>= 1 by construction)
  double n_eff = 0.0;   //!< n / tau
  double se_mean = 0.0; //!< sd / sqrt(n_eff)
  double se_batch = 0.0;  //!< batch-means standard error (0 when n < 4)
  std::size_t batches = 0;
};
Correlation correlation(const std::vector<double>& x);

}  // namespace riser::analysis
