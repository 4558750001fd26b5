#include "analysis/SobolIndices.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "analysis/SampleDesign.hpp"

namespace riser::analysis {

namespace {

// Every estimate is a smooth function g of means over the rows of per-row terms T_j (below). So a
// bootstrap resample or a jackknife leave-one-out is a new mean of the same terms: O(N K) per
// resample, O(N K) for the whole jackknife, whatever the model cost was.
//
// Terms of row j (m = the run's mean over seeds, s2 = its sample variance, D_i = m_ABi - m_A):
//   0            m_A + m_B
//   1            m_A^2 + m_B^2
//   2            mean over the row's d + 2 runs of s2
//   3 + i        m_B D_i
//   3 + d + i    D_i
//   3 + 2d + i   D_i^2 - (s2_A + s2_ABi) / r
std::size_t termCount(std::size_t d) { return 3 + 3 * d; }

// Statistics, in this order: mean, var_total, var_seed, var_mean, seed_share, then S_i, S_Ti,
// S_i / Var(f), S_Ti / Var(f) (d each).
std::size_t statCount(std::size_t d) { return 5 + 4 * d; }

struct Terms {
  std::size_t d = 0, rows = 0, seeds = 0;
  std::vector<double> t;  // rows x termCount(d)
  const double* row(std::size_t j) const { return &t[j * termCount(d)]; }
};

Terms rowTerms(const SaltelliOutputs& o) {
  const std::size_t d = o.inputs, r = o.seeds, K = termCount(d);
  Terms T{d, o.rows, r, std::vector<double>(o.rows * K)};
  std::vector<double> m(d + 2), s2(d + 2);
  for (std::size_t j = 0; j < o.rows; ++j) {
    for (std::size_t b = 0; b < d + 2; ++b) {
      const std::size_t run = saltelliRun(d, {j, b});
      // Two-pass mean and variance: the outputs may carry a large common offset.
      double sum = 0;
      for (std::size_t k = 0; k < r; ++k) sum += o.at(run, k);
      const double mb = sum / static_cast<double>(r);
      double ss = 0;
      for (std::size_t k = 0; k < r; ++k) ss += (o.at(run, k) - mb) * (o.at(run, k) - mb);
      m[b] = mb, s2[b] = ss / static_cast<double>(r - 1);
    }
    double* t = &T.t[j * K];
    const double mA = m[kBlockA], mB = m[kBlockB];
    t[0] = mA + mB;
    t[1] = mA * mA + mB * mB;
    double w = 0;
    for (double v : s2) w += v;
    t[2] = w / static_cast<double>(d + 2);
    for (std::size_t i = 0; i < d; ++i) {
      const double D = m[blockAB(i)] - mA;
      t[3 + i] = mB * D;
      t[3 + d + i] = D;
      t[3 + 2 * d + i] = D * D - (s2[kBlockA] + s2[blockAB(i)]) / static_cast<double>(r);
    }
  }
  return T;
}

//! The statistics from the means M of the terms over n rows.
void statistics(const double* M, std::size_t n, std::size_t d, std::size_t r, double* out) {
  const double mu = M[0] / 2;
  // Sample variance of the 2n run means m_A, m_B (denominator 2n - 1): E = Var(f) + sigma^2 / r.
  const double nn = 2.0 * static_cast<double>(n);
  const double varMeans = (M[1] / 2 - mu * mu) * nn / (nn - 1);
  const double varSeed = M[2];
  const double varTotal = varMeans + (1 - 1.0 / static_cast<double>(r)) * varSeed;  // (1)
  const double varMean = varTotal - varSeed;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto ratio = [&](double a, double b) { return b > 0 ? a / b : nan; };
  out[0] = mu;
  out[1] = varTotal;
  out[2] = varSeed;
  out[3] = varMean;
  out[4] = ratio(varSeed, varTotal);
  for (std::size_t i = 0; i < d; ++i) {
    const double Vi = M[3 + i] - mu * M[3 + d + i];  // Saltelli 2010 (b), centred
    const double VTi = M[3 + 2 * d + i] / 2;         // Jansen 1999, noise removed
    out[5 + i] = ratio(Vi, varTotal);
    out[5 + d + i] = ratio(VTi, varTotal);
    out[5 + 2 * d + i] = ratio(Vi, varMean);
    out[5 + 3 * d + i] = ratio(VTi, varMean);
  }
}

std::vector<double> statisticsOfRows(const Terms& T, const std::vector<double>& sums, std::size_t n) {
  const std::size_t K = termCount(T.d);
  std::vector<double> M(K), out(statCount(T.d));
  for (std::size_t k = 0; k < K; ++k) M[k] = sums[k] / static_cast<double>(n);
  statistics(M.data(), n, T.d, T.seeds, out.data());
  return out;
}

//! The interval of one statistic from its bootstrap replicates (NaNs dropped) and, for BCa, its
//! jackknife values.
std::optional<Interval> bootInterval(double theta, std::vector<double> boot, const std::vector<double>& jack,
                                     double conf, BootstrapMethod method) {
  boot.erase(std::remove_if(boot.begin(), boot.end(), [](double v) { return !std::isfinite(v); }), boot.end());
  if (boot.size() < 2 || !std::isfinite(theta)) return std::nullopt;
  std::sort(boot.begin(), boot.end());
  const double B = static_cast<double>(boot.size());
  double lo = (1 - conf) / 2, hi = (1 + conf) / 2;
  if (method == BootstrapMethod::BCa) {
    // Bias correction z0 from the share of replicates below the estimate (ties count half).
    const auto below = std::lower_bound(boot.begin(), boot.end(), theta) - boot.begin();
    const auto upto = std::upper_bound(boot.begin(), boot.end(), theta) - boot.begin();
    double p0 = (static_cast<double>(below) + 0.5 * static_cast<double>(upto - below)) / B;
    p0 = std::clamp(p0, 0.5 / B, 1 - 0.5 / B);
    const double z0 = gsl_cdf_ugaussian_Pinv(p0);
    // Acceleration from the jackknife (Efron 1987, Eq. 6.6; Efron & Tibshirani 1993, Eq. 14.15).
    double jm = 0;
    std::size_t nj = 0;
    for (double v : jack)
      if (std::isfinite(v)) jm += v, ++nj;
    double a = 0;
    if (nj > 1) {
      jm /= static_cast<double>(nj);
      double s2 = 0, s3 = 0;
      for (double v : jack)
        if (std::isfinite(v)) {
          const double dv = jm - v;
          s2 += dv * dv, s3 += dv * dv * dv;
        }
      if (s2 > 0) a = s3 / (6 * std::pow(s2, 1.5));
    }
    auto adjust = [&](double alpha) {
      const double z = gsl_cdf_ugaussian_Pinv(alpha);
      const double w = z0 + (z0 + z) / (1 - a * (z0 + z));
      return gsl_cdf_ugaussian_P(w);
    };
    lo = adjust(lo), hi = adjust(hi);
  }
  auto q = [&](double p) {
    // Type-7 quantile of the sorted replicates.
    const double h = std::clamp(p, 0.0, 1.0) * (B - 1);
    const auto k = static_cast<std::size_t>(std::floor(h));
    if (k + 1 >= boot.size()) return boot.back();
    return boot[k] + (h - static_cast<double>(k)) * (boot[k + 1] - boot[k]);
  };
  return Interval{q(lo), q(hi)};
}

}  // namespace

SobolResult sobolIndices(const SaltelliOutputs& o, const SobolSettings& s) {
  const std::size_t d = o.inputs, n = o.rows;
  if (d == 0) throw std::invalid_argument("Sobol' indices: no inputs");
  if (n < 2) throw std::invalid_argument("Sobol' indices: fewer than 2 rows");
  if (o.seeds < 2)
    throw std::invalid_argument("Sobol' indices: " + std::to_string(o.seeds) +
                                " seed(s) per run; the seed share needs r >= 2");
  if (o.y.size() != saltelliRuns(d, n) * o.seeds)
    throw std::invalid_argument("Sobol' indices: " + std::to_string(o.y.size()) + " outputs for " +
                                std::to_string(saltelliRuns(d, n)) + " runs x " + std::to_string(o.seeds) + " seeds");
  for (double v : o.y)
    if (!std::isfinite(v)) throw std::invalid_argument("Sobol' indices: a non-finite output (drop its row)");
  if (!(s.confidence > 0 && s.confidence < 1)) throw std::invalid_argument("Sobol' indices: confidence not in (0, 1)");

  const Terms T = rowTerms(o);
  const std::size_t K = termCount(d), Q = statCount(d);
  std::vector<double> sums(K, 0.0);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t k = 0; k < K; ++k) sums[k] += T.row(j)[k];
  const std::vector<double> theta = statisticsOfRows(T, sums, n);

  std::vector<std::optional<Interval>> ci(Q);
  if (s.resamples > 0) {
    // Bootstrap over rows: replicate b's statistics in boot[q][b].
    const Rng rng(s.seed);
    std::vector<std::vector<double>> boot(Q, std::vector<double>(static_cast<std::size_t>(s.resamples)));
    std::vector<double> bs(K);
    for (int b = 0; b < s.resamples; ++b) {
      std::fill(bs.begin(), bs.end(), 0.0);
      for (std::size_t j = 0; j < n; ++j) {
        const double* t = T.row(rng.uniformIndex(n));
        for (std::size_t k = 0; k < K; ++k) bs[k] += t[k];
      }
      const auto st = statisticsOfRows(T, bs, n);
      for (std::size_t q = 0; q < Q; ++q) boot[q][static_cast<std::size_t>(b)] = st[q];
    }
    // Row jackknife, for the BCa acceleration.
    std::vector<std::vector<double>> jack(Q, std::vector<double>(n));
    if (s.method == BootstrapMethod::BCa) {
      std::vector<double> loo(K);
      for (std::size_t j = 0; j < n; ++j) {
        for (std::size_t k = 0; k < K; ++k) loo[k] = sums[k] - T.row(j)[k];
        const auto st = statisticsOfRows(T, loo, n - 1);
        for (std::size_t q = 0; q < Q; ++q) jack[q][j] = st[q];
      }
    }
    for (std::size_t q = 0; q < Q; ++q) ci[q] = bootInterval(theta[q], boot[q], jack[q], s.confidence, s.method);
  }

  auto est = [&](std::size_t q) { return Estimate{theta[q], ci[q]}; };
  SobolResult res;
  res.inputs = d, res.rows = n, res.seeds = o.seeds;
  res.mean = est(0);
  res.var_total = est(1);
  res.var_seed = est(2);
  res.var_mean = est(3);
  res.seed_share = est(4);
  for (std::size_t i = 0; i < d; ++i) {
    res.first.push_back(est(5 + i));
    res.total.push_back(est(5 + d + i));
    res.first_mean.push_back(est(5 + 2 * d + i));
    res.total_mean.push_back(est(5 + 3 * d + i));
  }
  return res;
}

double OutputDistribution::cdf(double y) const {
  if (sorted.empty()) return 0.0;
  return static_cast<double>(std::upper_bound(sorted.begin(), sorted.end(), y) - sorted.begin()) /
         static_cast<double>(sorted.size());
}

OutputDistribution outputDistribution(const SaltelliOutputs& o, const std::vector<double>& probabilities) {
  if (o.y.size() != saltelliRuns(o.inputs, o.rows) * o.seeds)
    throw std::invalid_argument("output distribution: outputs and design sizes differ");
  OutputDistribution od;
  for (std::size_t j = 0; j < o.rows; ++j)
    for (std::size_t b : {kBlockA, kBlockB})
      for (std::size_t k = 0; k < o.seeds; ++k) od.sorted.push_back(o.at(saltelliRun(o.inputs, {j, b}), k));
  std::sort(od.sorted.begin(), od.sorted.end());
  od.n = od.sorted.size();
  if (od.n == 0) return od;
  od.mean = mean(od.sorted);
  od.sd = sampleSd(od.sorted);
  od.probabilities = probabilities;
  for (double p : probabilities) {
    if (!(p >= 0 && p <= 1)) throw std::invalid_argument("output distribution: probability outside [0, 1]");
    od.quantiles.push_back(quantile(od.sorted, p));
  }
  return od;
}

}  // namespace riser::analysis
