#include "analysis/Stats.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace riser::analysis {

Rng::Rng(std::uint64_t seed) : r_(gsl_rng_alloc(gsl_rng_mt19937)) {
  if (!r_) throw std::bad_alloc();
  // mt19937 takes an unsigned long seed; fold the 64 bits so distinct seeds stay distinct.
  gsl_rng_set(r_, static_cast<unsigned long>(seed ^ (seed >> 32)));
}
Rng::~Rng() { gsl_rng_free(r_); }
std::size_t Rng::uniformIndex(std::size_t n) const { return gsl_rng_uniform_int(r_, n); }
double Rng::uniform() const { return gsl_rng_uniform(r_); }
double Rng::gaussian(double sigma) const { return gsl_ran_gaussian(r_, sigma); }

double mean(const std::vector<double>& x) {
  if (x.empty()) return 0.0;
  return gsl_stats_mean(x.data(), 1, x.size());
}

double sampleSd(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  return gsl_stats_sd(x.data(), 1, x.size());
}

double quantile(std::vector<double> x, double p) {
  if (x.empty()) throw std::invalid_argument("quantile of an empty sample");
  std::sort(x.begin(), x.end());
  // Linear interpolation between order statistics (type 7), as GSL defines it.
  return gsl_stats_quantile_from_sorted_data(x.data(), 1, x.size(), p);
}

std::optional<Interval> studentInterval(const std::vector<double>& x, double conf) {
  if (x.size() < 2) return std::nullopt;
  double m = mean(x), se = sampleSd(x) / std::sqrt(static_cast<double>(x.size()));
  double t = gsl_cdf_tdist_Pinv(0.5 + conf / 2, static_cast<double>(x.size() - 1));
  return Interval{m - t * se, m + t * se};
}

std::optional<Interval> bootstrapMeanInterval(const std::vector<double>& x, double conf, int resamples,
                                              const Rng& rng) {
  if (x.size() < 2) return std::nullopt;
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (auto& mb : means) {
    long double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) s += x[rng.uniformIndex(x.size())];
    mb = static_cast<double>(s / x.size());
  }
  double a = (1 - conf) / 2;
  return Interval{quantile(means, a), quantile(means, 1 - a)};
}

Summary studentSummary(const std::vector<double>& x, double conf) {
  Summary s;
  s.n = x.size();
  s.mean = mean(x);
  s.sd = sampleSd(x);
  s.se = s.n > 0 ? s.sd / std::sqrt(static_cast<double>(s.n)) : 0.0;
  s.t_ci = studentInterval(x, conf);
  return s;
}

Summary summarize(const std::vector<double>& x, double conf, int resamples, const Rng& rng) {
  Summary s = studentSummary(x, conf);
  // A percentile bootstrap of fewer than 10 values is too discrete (and too narrow by (n-1)/n)
  // to report: the Student-t interval stands alone there.
  if (s.n >= kMinBootstrapSample) s.boot_ci = bootstrapMeanInterval(x, conf, resamples, rng);
  return s;
}

Correlation correlation(const std::vector<double>& x) {
  Correlation c;
  c.n = x.size();
  if (c.n == 0) return c;
  double m = mean(x);
  std::vector<double> d(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) d[i] = x[i] - m;
  auto autocov = [&](std::size_t k) {
    long double s = 0;
    for (std::size_t i = 0; i + k < d.size(); ++i) s += d[i] * d[i + k];
    return static_cast<double>(s / d.size());  // biased estimator, as Geyer's theory assumes
  };
  double g0 = autocov(0);
  double sd = sampleSd(x);
  if (g0 <= 0 || c.n < 4) {
    c.tau = 1.0;
  } else {
    // Geyer (1992) initial positive sequence: Gamma_m = rho_{2m} + rho_{2m+1}, summed while positive.
    double sum = 0;  // sum over pairs Gamma_m, m >= 0; tau = -1 + 2 sum
    for (std::size_t m2 = 0; m2 + 1 < c.n; m2 += 2) {
      double gamma = (autocov(m2) + autocov(m2 + 1)) / g0;
      if (gamma <= 0) break;
      sum += gamma;
    }
    c.tau = std::max(1.0, -1.0 + 2.0 * sum);
  }
  c.n_eff = c.n / c.tau;
  c.se_mean = sd / std::sqrt(c.n_eff);
  if (c.n >= 4) {
    std::size_t b = static_cast<std::size_t>(std::floor(std::sqrt(static_cast<double>(c.n))));
    std::size_t len = c.n / b;
    std::vector<double> bm;
    for (std::size_t k = 0; k < b; ++k) {
      long double s = 0;
      for (std::size_t i = k * len; i < (k + 1) * len; ++i) s += x[i];
      bm.push_back(static_cast<double>(s / len));
    }
    c.batches = b;
    c.se_batch = sampleSd(bm) / std::sqrt(static_cast<double>(b));
  }
  return c;
}

}  // namespace riser::analysis
