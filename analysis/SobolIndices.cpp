#include "analysis/SobolIndices.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/util/SampleDesign.hpp"

namespace riser::analysis {

using namespace sampling;  // the run numbering of the Saltelli design (core/util/SampleDesign.hpp)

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

//! Type-7 quantile of sorted values.
double quantileSorted(const std::vector<double>& v, double p) {
  const double h = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto k = static_cast<std::size_t>(std::floor(h));
  if (k + 1 >= v.size()) return v.back();
  return v[k] + (h - static_cast<double>(k)) * (v[k + 1] - v[k]);
}

std::vector<double> statisticsOfRows(const Terms& T, const std::vector<double>& sums, std::size_t n) {
  const std::size_t K = termCount(T.d);
  std::vector<double> M(K), out(statCount(T.d));
  for (std::size_t k = 0; k < K; ++k) M[k] = sums[k] / static_cast<double>(n);
  statistics(M.data(), n, T.d, T.seeds, out.data());
  return out;
}

//! The terms each statistic depends on (the mean, the variances, each index's own terms): the
//! delta-method variance needs only these entries of the terms' covariance.
std::vector<std::vector<std::size_t>> dependencies(std::size_t d) {
  const std::vector<std::size_t> var = {0, 1, 2};
  std::vector<std::vector<std::size_t>> dep(statCount(d));
  dep[0] = {0};
  dep[1] = dep[3] = dep[4] = var;
  dep[2] = {2};
  for (std::size_t i = 0; i < d; ++i) {
    const std::vector<std::size_t> first = {0, 1, 2, 3 + i, 3 + d + i}, total = {0, 1, 2, 3 + 2 * d + i};
    dep[5 + i] = dep[5 + 2 * d + i] = first;
    dep[5 + d + i] = dep[5 + 3 * d + i] = total;
  }
  return dep;
}

//! Delta-method (linearisation) standard errors of every statistic at term means M over n rows,
//! given the rows' second moments about the full sample's means M0 (S2[k * K + l] = mean of
//! (T_k - M0_k)(T_l - M0_l), filled for the needed pairs with k <= l). The gradient of the statistics in M is
//! taken by central differences with steps of 1e-5 term standard deviations (sd0); the
//! statistics are rational functions of M, smooth where the variances are positive.
struct Linearisation {
  std::size_t d = 0, r = 0, K = 0, Q = 0;
  std::vector<std::vector<std::size_t>> dep;
  std::vector<double> M0, sd0;

  std::vector<double> standardErrors(const std::vector<double>& M, const std::vector<double>& S2, std::size_t n) const {
    std::vector<double> G(Q * K, 0.0), Mp = M, plus(Q), minus(Q);
    for (std::size_t k = 0; k < K; ++k) {
      if (!(sd0[k] > 0)) continue;  // a constant term contributes no variance
      const double h = 1e-5 * sd0[k];
      Mp[k] = M[k] + h;
      statistics(Mp.data(), n, d, r, plus.data());
      Mp[k] = M[k] - h;
      statistics(Mp.data(), n, d, r, minus.data());
      Mp[k] = M[k];
      for (std::size_t q = 0; q < Q; ++q) G[q * K + k] = (plus[q] - minus[q]) / (2 * h);
    }
    std::vector<double> se(Q);
    for (std::size_t q = 0; q < Q; ++q) {
      double v = 0;
      for (std::size_t k : dep[q])
        for (std::size_t l : dep[q]) {
          // Covariance about M from moments about M0.
          const double c = S2[std::min(k, l) * K + std::max(k, l)] - (M[k] - M0[k]) * (M[l] - M0[l]);
          v += G[q * K + k] * G[q * K + l] * c;
        }
      se[q] = v > 0 ? std::sqrt(v / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
    }
    return se;
  }
};

//! Bootstrap-t interval [theta - t_(1-a/2) se, theta - t_(a/2) se] from the replicates'
//! studentised values t_b = (theta_b - theta) / se_b (Efron & Tibshirani 1993, §12.5; Hall 1988).
std::optional<Interval> studentizedInterval(double theta, double se, std::vector<double> t, double conf) {
  t.erase(std::remove_if(t.begin(), t.end(), [](double v) { return !std::isfinite(v); }), t.end());
  if (t.size() < 2 || !std::isfinite(theta) || !std::isfinite(se)) return std::nullopt;
  std::sort(t.begin(), t.end());
  const double a = (1 - conf) / 2;
  return Interval{theta - quantileSorted(t, 1 - a) * se, theta - quantileSorted(t, a) * se};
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
  return Interval{quantileSorted(boot, lo), quantileSorted(boot, hi)};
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
    const bool studentized = s.method == BootstrapMethod::Studentized;
    // For the bootstrap-t: the terms centred on their full-sample means, and the pairs (k, l) of
    // terms whose second moments the standard errors need.
    Linearisation lin{d, o.seeds, K, Q, dependencies(d), std::vector<double>(K), std::vector<double>(K)};
    std::vector<double> Tc;
    std::vector<std::size_t> pairs, pk, pl;  // p = k * K + l, and its k and l
    std::vector<double> S2full(K * K, 0.0);
    if (studentized) {
      for (std::size_t k = 0; k < K; ++k) lin.M0[k] = sums[k] / static_cast<double>(n);
      Tc.resize(T.t.size());
      for (std::size_t j = 0; j < n; ++j)
        for (std::size_t k = 0; k < K; ++k) Tc[j * K + k] = T.row(j)[k] - lin.M0[k];
      std::vector<char> need(K * K, 0);
      for (const auto& dq : lin.dep)
        for (std::size_t k : dq)
          for (std::size_t l : dq) need[std::min(k, l) * K + std::max(k, l)] = 1;  // symmetric: k <= l
      for (std::size_t p = 0; p < K * K; ++p)
        if (need[p]) pairs.push_back(p), pk.push_back(p / K), pl.push_back(p % K);
      for (std::size_t j = 0; j < n; ++j)
        for (std::size_t p : pairs) S2full[p] += Tc[j * K + p / K] * Tc[j * K + p % K] / static_cast<double>(n);
      for (std::size_t k = 0; k < K; ++k) lin.sd0[k] = std::sqrt(std::max(S2full[k * K + k], 0.0));
    }
    const std::vector<double> seFull =
        studentized ? lin.standardErrors(lin.M0, S2full, n) : std::vector<double>(Q, 0.0);

    // Bootstrap over rows: replicate b's statistics (or, for the bootstrap-t, their studentised
    // values) in boot[q][b].
    const Rng rng(s.seed);
    std::vector<std::vector<double>> boot(Q, std::vector<double>(static_cast<std::size_t>(s.resamples)));
    std::vector<double> bs(K), S2(K * K);
    for (int b = 0; b < s.resamples; ++b) {
      std::fill(bs.begin(), bs.end(), 0.0);
      std::fill(S2.begin(), S2.end(), 0.0);
      for (std::size_t j = 0; j < n; ++j) {
        const std::size_t row = rng.uniformIndex(n);
        const double* t = T.row(row);
        for (std::size_t k = 0; k < K; ++k) bs[k] += t[k];
        if (studentized) {
          const double* tc = &Tc[row * K];
          for (std::size_t m = 0; m < pairs.size(); ++m) S2[pairs[m]] += tc[pk[m]] * tc[pl[m]];
        }
      }
      const auto st = statisticsOfRows(T, bs, n);
      if (studentized) {
        std::vector<double> Mb(K);
        for (std::size_t k = 0; k < K; ++k) Mb[k] = bs[k] / static_cast<double>(n);
        for (std::size_t p : pairs) S2[p] /= static_cast<double>(n);
        const auto se = lin.standardErrors(Mb, S2, n);
        for (std::size_t q = 0; q < Q; ++q) boot[q][static_cast<std::size_t>(b)] = (st[q] - theta[q]) / se[q];
      } else {
        for (std::size_t q = 0; q < Q; ++q) boot[q][static_cast<std::size_t>(b)] = st[q];
      }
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
    for (std::size_t q = 0; q < Q; ++q)
      ci[q] = studentized ? studentizedInterval(theta[q], seFull[q], boot[q], s.confidence)
                          : bootInterval(theta[q], boot[q], jack[q], s.confidence, s.method);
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
