// Sample designs (core/util/SampleDesign) and the Sobol' indices of a stochastic output
// (analysis/SobolIndices), fast version (default suite): the designs extend, the Saltelli runs and
// roles, the transforms' bounds and weights; on the Ishigami and g functions plus Gaussian noise of
// known variance (seed share 20 %, r = 2 seeds): convergence to the analytic indices as N grows, the
// noise correction of the total index, the seed share, and the coverage of the bootstrap-t
// intervals over 200 replicates at N = 512. The larger grid (N = 256 to 4096, a Sobol' base, the
// percentile and BCa intervals, up to 1000 replicates) is test_sobol_indices_full.cpp (ctest label
// `slow`). All seeds fixed.
#include <gtest/gtest.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_qrng.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>

#include "sobol_common.hpp"

using namespace riser::analysis;
using namespace riser::sampling;
using namespace sobtest;

namespace {

bool samePrefix(const PointSet& small, const PointSet& large) {
  if (small.dim != large.dim || small.count > large.count) return false;
  for (std::size_t i = 0; i < small.u.size(); ++i)
    if (small.u[i] != large.u[i]) return false;
  return true;
}

bool inOpenUnit(const PointSet& p) {
  for (double v : p.u)
    if (!(v > 0 && v < 1)) return false;
  return true;
}

}  // namespace

// --- Designs -----------------------------------------------------------------------------------

TEST(SampleDesign, MonteCarloAndSobolExtend) {
  for (DesignKind kind : {DesignKind::MonteCarlo, DesignKind::Sobol}) {
    for (bool shift : {true, false}) {
      DesignSettings s;
      s.kind = kind, s.seed = 42, s.sobol_digital_shift = shift;
      const PointSet p100 = unitPoints(s, 5, 0, 100), p1000 = unitPoints(s, 5, 0, 1000);
      EXPECT_TRUE(samePrefix(p100, p1000)) << designKindName(kind);
      EXPECT_TRUE(inOpenUnit(p1000)) << designKindName(kind);
      // A window of the sequence is the same points as the prefix's tail.
      const PointSet w = unitPoints(s, 5, 100, 50);
      for (std::size_t i = 0; i < w.u.size(); ++i) ASSERT_EQ(w.u[i], p1000.u[500 + i]);
    }
  }
  // Different seeds, different points (MC, shifted Sobol').
  DesignSettings a, b;
  a.seed = 1, b.seed = 2;
  EXPECT_NE(unitPoints(a, 3, 0, 4).u, unitPoints(b, 3, 0, 4).u);
}

TEST(SampleDesign, SobolIsGslsSequence) {
  const std::size_t dim = 7, n = 300;
  // raw: the Sobol' sequence's points 0 .. n - 1; GSL returns them from point 1 on.
  gsl_qrng* q = gsl_qrng_alloc(gsl_qrng_sobol, dim);
  std::vector<double> raw(n * dim, 0.0);
  for (std::size_t i = 1; i < n; ++i) gsl_qrng_get(q, &raw[i * dim]);
  gsl_qrng_free(q);
  EXPECT_EQ(raw[dim], 0.5);
  // Unshifted: GSL's stream as it is (points 1, 2, ...).
  DesignSettings s;
  s.kind = DesignKind::Sobol, s.sobol_digital_shift = false;
  const PointSet p = unitPoints(s, dim, 0, n - 1);
  for (std::size_t i = 0; i < (n - 1) * dim; ++i) ASSERT_EQ(p.u[i], raw[dim + i]);
  // Shifted: points 0, 1, ... as (x 2^30 XOR shift_k + 1/2) 2^-30 with one shift per dimension:
  // GSL's 30-bit integers, point 0 giving the shift itself.
  s.sobol_digital_shift = true, s.seed = 7;
  const PointSet ps = unitPoints(s, dim, 0, n);
  const double scale = 1073741824.0;
  for (std::size_t k = 0; k < dim; ++k) {
    const auto shift = static_cast<std::uint32_t>(ps(0, k) * scale - 0.5);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(raw[i * dim + k] * scale, std::floor(raw[i * dim + k] * scale));  // 30-bit integers
      ASSERT_EQ(ps(i, k), ((static_cast<std::uint32_t>(raw[i * dim + k] * scale) ^ shift) + 0.5) / scale);
    }
  }
  // The first 2^m shifted points are still a net: each 1-D projection of the first 256 points has
  // exactly one point in each interval [k/256, (k+1)/256).
  for (std::size_t k = 0; k < dim; ++k) {
    std::set<int> cells;
    for (std::size_t i = 0; i < 256; ++i) cells.insert(static_cast<int>(ps(i, k) * 256));
    EXPECT_EQ(cells.size(), 256u);
  }
  EXPECT_THROW(unitPoints(s, kSobolMaxDim + 1, 0, 1), std::invalid_argument);
  EXPECT_NO_THROW(unitPoints(s, kSobolMaxDim, 0, 1));
}

TEST(SampleDesign, LatinHypercubeIsFixedSize) {
  DesignSettings s;
  s.kind = DesignKind::LatinHypercube, s.seed = 3, s.lhs_points = 64;
  const PointSet p = unitPoints(s, 4, 0, 64);
  EXPECT_TRUE(inOpenUnit(p));
  for (std::size_t k = 0; k < 4; ++k) {
    std::set<int> strata;
    for (std::size_t i = 0; i < 64; ++i) strata.insert(static_cast<int>(p(i, k) * 64));
    EXPECT_EQ(strata.size(), 64u) << "one point per stratum in column " << k;
  }
  // Points within the design are a function of (seed, N, index); beyond it they are refused.
  EXPECT_TRUE(samePrefix(unitPoints(s, 4, 0, 10), p));
  EXPECT_THROW(unitPoints(s, 4, 60, 5), std::invalid_argument);
  s.lhs_points = 0;
  EXPECT_THROW(unitPoints(s, 4, 0, 1), std::invalid_argument);
}

TEST(SampleDesign, SaltelliRunsAndRoles) {
  const std::size_t d = 4, N = 32;
  EXPECT_EQ(saltelliRuns(d, N), N * (d + 2));
  for (std::size_t run = 0; run < saltelliRuns(d, N); ++run) {
    const SaltelliRole role = saltelliRole(d, run);
    EXPECT_EQ(saltelliRun(d, role), run);
    EXPECT_LT(role.row, N);
  }
  EXPECT_TRUE(saltelliRole(d, 0).isA());
  EXPECT_TRUE(saltelliRole(d, 1).isB());
  EXPECT_EQ(saltelliRole(d, 2 + 3).input(), 3u);
  EXPECT_EQ(saltelliRole(d, d + 2).row, 1u);
  for (DesignKind kind : {DesignKind::MonteCarlo, DesignKind::Sobol, DesignKind::LatinHypercube}) {
    DesignSettings s;
    s.kind = kind, s.seed = 11;
    const PointSet p = saltelliPoints(s, d, N);
    ASSERT_EQ(p.count, N * (d + 2));
    ASSERT_EQ(p.dim, d);
    for (std::size_t j = 0; j < N; ++j) {
      const std::size_t a = saltelliRun(d, {j, kBlockA}), b = saltelliRun(d, {j, kBlockB});
      for (std::size_t i = 0; i < d; ++i) {
        const std::size_t ab = saltelliRun(d, {j, blockAB(i)});
        for (std::size_t k = 0; k < d; ++k) ASSERT_EQ(p(ab, k), k == i ? p(b, k) : p(a, k));
        EXPECT_NE(p(a, i), p(b, i));
      }
    }
    if (kind != DesignKind::LatinHypercube) {
      EXPECT_TRUE(samePrefix(saltelliPoints(s, d, N), saltelliPoints(s, d, 4 * N))) << designKindName(kind);
    }
  }
  DesignSettings sob;
  EXPECT_THROW(saltelliPoints(sob, 21, 4), std::invalid_argument);  // 42 Sobol' dimensions
  sob.kind = DesignKind::MonteCarlo;
  EXPECT_NO_THROW(saltelliPoints(sob, 21, 4));
}

TEST(SampleDesign, RunSeedsAreDistinct) {
  std::set<std::uint64_t> seen;
  for (std::size_t run = 0; run < 200; ++run)
    for (std::size_t k = 0; k < 4; ++k) seen.insert(runSeed(5, run, k));
  EXPECT_EQ(seen.size(), 800u);
}

// --- Transforms ----------------------------------------------------------------------------------

TEST(SampleDesign, TransformsHitTheirBounds) {
  const auto u = uniformInput(0.9, 0.98);
  EXPECT_EQ(fromUnit(u, 0), 0.9);
  EXPECT_EQ(fromUnit(u, 1), 0.98);
  EXPECT_NEAR(fromUnit(u, 0.5), 0.94, 1e-15);
  const auto n = normalInput(0.3, 0.05, 0.2, 0.4);
  EXPECT_EQ(fromUnit(n, 0), 0.2);
  EXPECT_EQ(fromUnit(n, 1), 0.4);
  EXPECT_NEAR(fromUnit(n, 0.5), 0.3, 1e-12);
  EXPECT_NEAR(fromUnit(n, 1e-12), 0.2, 1e-9);
  EXPECT_NEAR(fromUnit(n, 1 - 1e-12), 0.4, 1e-9);
  // A truncation far in the upper tail (6 to 7 sd above the mean) keeps its precision and bounds.
  const auto tail = normalInput(0, 1, 6, 7);
  for (double v : {1e-9, 0.25, 0.5, 0.75, 1 - 1e-9}) {
    const double x = fromUnit(tail, v);
    EXPECT_GE(x, 6);
    EXPECT_LE(x, 7);
  }
  EXPECT_NEAR(fromUnit(tail, 0.5), 6 + std::log(2) / 6, 0.01);  // exponential-like tail: median ~ ln 2 / z
  // Same in the lower tail, by symmetry.
  EXPECT_NEAR(fromUnit(normalInput(0, 1, -7, -6), 0.5), -fromUnit(tail, 0.5), 1e-9);
  // Untruncated normal: the quantile function.
  const auto z = normalInput(1, 2);
  EXPECT_NEAR(fromUnit(z, 0.975), 1 + 2 * gsl_cdf_ugaussian_Pinv(0.975), 1e-12);
  EXPECT_TRUE(std::isinf(fromUnit(z, 0)));
  // Lognormal truncated to [lo, hi]: ln X ~ N(mu, sd) restricted.
  const auto ln = logNormalInput(std::log(0.3), 0.5, 0.1, 0.8);
  EXPECT_EQ(fromUnit(ln, 0), 0.1);
  EXPECT_EQ(fromUnit(ln, 1), 0.8);
  EXPECT_NEAR(fromUnit(ln, 1e-12), 0.1, 1e-9);
  EXPECT_NEAR(fromUnit(ln, 1 - 1e-12), 0.8, 1e-9);
  EXPECT_NEAR(fromUnit(logNormalInput(std::log(0.3), 0.5), 0.5), 0.3, 1e-12);  // median exp(mu)
  // Faults.
  EXPECT_THROW(uniformInput(1, 1), std::invalid_argument);
  EXPECT_THROW(normalInput(0, 0), std::invalid_argument);
  EXPECT_THROW(normalInput(0, 1, 60, 70), std::invalid_argument);  // no mass in double precision
  EXPECT_THROW(logNormalInput(0, 1, -1, 2), std::invalid_argument);
  EXPECT_THROW(fromUnit(u, 1.5), std::invalid_argument);
}

TEST(SampleDesign, TruncatedNormalHasItsMean) {
  // E[X] of N(mu, sd) on [lo, hi] = mu + sd (phi(a) - phi(b)) / (Phi(b) - Phi(a)).
  const double mu = 0.3, sd = 0.1, lo = 0.25, hi = 0.6;
  const double a = (lo - mu) / sd, b = (hi - mu) / sd;
  auto phi = [](double x) { return std::exp(-x * x / 2) / std::sqrt(2 * std::numbers::pi); };
  const double truth = mu + sd * (phi(a) - phi(b)) / (gsl_cdf_ugaussian_P(b) - gsl_cdf_ugaussian_P(a));
  DesignSettings s;
  s.kind = DesignKind::Sobol;
  const PointSet p = toInputs({normalInput(mu, sd, lo, hi)}, unitPoints(s, 1, 0, 4096));
  double m = 0;
  for (double v : p.u) m += v / p.count;
  EXPECT_NEAR(m, truth, 1e-4);  // QMC on a smooth 1-D integrand
}

TEST(SampleDesign, DiscreteChoiceReproducesItsWeights) {
  const auto c = choiceInput({10, 20, 30, 40}, {1, 2, 0, 5});
  std::map<double, int> count;
  DesignSettings s;
  s.kind = DesignKind::MonteCarlo, s.seed = 9;
  const int n = 80000;
  const PointSet p = unitPoints(s, 1, 0, n);
  for (double u : p.u) ++count[fromUnit(c, u)];
  const double w[] = {1 / 8.0, 2 / 8.0, 0, 5 / 8.0};
  const double v[] = {10, 20, 30, 40};
  for (int k = 0; k < 4; ++k) {
    const double share = static_cast<double>(count[v[k]]) / n;
    EXPECT_NEAR(share, w[k], 4 * std::sqrt(w[k] * (1 - w[k]) / n) + 1e-12) << v[k];
  }
  EXPECT_EQ(count[30], 0);  // weight 0: never chosen
  EXPECT_EQ(fromUnit(c, 1), 40);
  EXPECT_EQ(fromUnit(c, 0), 10);
  EXPECT_EQ(fromUnit(choiceInput({1, 2}), 0.49), 1);  // equal weights by default
  EXPECT_EQ(fromUnit(choiceInput({1, 2}), 0.5), 2);
  EXPECT_THROW(choiceInput({}), std::invalid_argument);
  EXPECT_THROW(choiceInput({1, 2}, {1}), std::invalid_argument);
  EXPECT_THROW(choiceInput({1, 2}, {1, -1}), std::invalid_argument);
  EXPECT_THROW(choiceInput({1, 2}, {0, 0}), std::invalid_argument);
}

// --- Indices -----------------------------------------------------------------------------------

TEST(SobolIndices, RefusesBadInput) {
  const Problem p = ishigami();
  DesignSettings ds;
  SaltelliOutputs o = simulate(p, ds, 16, 2, 1);
  SobolSettings s;
  s.resamples = 0;
  EXPECT_NO_THROW(sobolIndices(o, s));
  SaltelliOutputs one = simulate(p, ds, 16, 1, 1);
  EXPECT_THROW(sobolIndices(one, s), std::invalid_argument);
  SaltelliOutputs bad = o;
  bad.y.pop_back();
  EXPECT_THROW(sobolIndices(bad, s), std::invalid_argument);
  bad = o;
  bad.y[5] = std::nan("");
  EXPECT_THROW(sobolIndices(bad, s), std::invalid_argument);
}

TEST(SobolIndices, DeterministicAndConsistent) {
  const Problem p = gFunction();
  DesignSettings ds;
  ds.seed = 5;
  const SaltelliOutputs o = simulate(p, ds, 128, 2, 17);
  SobolSettings s;
  s.resamples = 300;
  const SobolResult a = sobolIndices(o, s), b = sobolIndices(o, s);
  for (std::size_t i = 0; i < p.d(); ++i) {
    EXPECT_EQ(a.first[i].value, b.first[i].value);
    EXPECT_EQ(a.first[i].ci->lo, b.first[i].ci->lo);
    EXPECT_EQ(a.total[i].ci->hi, b.total[i].ci->hi);
    // The two normalisations differ by the factor Var(Y) / Var(f).
    EXPECT_NEAR(a.first_mean[i].value, a.first[i].value * a.var_total.value / a.var_mean.value, 1e-12);
  }
  EXPECT_NEAR(a.var_mean.value + a.var_seed.value, a.var_total.value, 1e-12);
  EXPECT_NEAR(a.seed_share.value, a.var_seed.value / a.var_total.value, 1e-15);
  s.seed = 6;
  EXPECT_NE(sobolIndices(o, s).first[0].ci->lo, a.first[0].ci->lo);
  s.resamples = 0;
  EXPECT_FALSE(sobolIndices(o, s).first[0].ci.has_value());
}

// Error of the point estimates (RMSE over 20 replicates and over every index S_i, S_Ti and the seed
// share, all relative to Var(Y)) at N = 256, 1024, 4096: it shrinks, at about the Monte Carlo rate
// 1/sqrt(N) (ratio 0.5 per factor 4 in N).
TEST(SobolIndices, ConvergesToTheAnalyticIndices) {
  const int R = 20;
  for (const Problem& p : {ishigami(), gFunction()}) {
    for (DesignKind kind : {DesignKind::MonteCarlo, DesignKind::Sobol}) {
      std::vector<double> rmse;
      std::string line = p.name + " " + designKindName(kind) + " RMSE:";
      for (std::size_t N : {256u, 1024u, 4096u}) {
        const auto stats = statsOf(p);
        double se = 0;
        int cnt = 0;
        for (int rep = 0; rep < R; ++rep) {
          const DesignSettings ds = replicateDesign(kind, 0xC0 + N, rep);
          const SaltelliOutputs o = simulate(p, ds, N, 2, riser::hashCombine(ds.seed, 1));
          SobolSettings s;
          s.resamples = 0;
          const SobolResult res = sobolIndices(o, s);
          for (const Stat& st : stats) {
            if (st.name.find('|') != std::string::npos) continue;  // the Var(Y) normalisation here
            const double e = st.get(res, st.i).value - st.truth;
            se += e * e, ++cnt;
          }
        }
        rmse.push_back(std::sqrt(se / cnt));
        line += " N=" + std::to_string(N) + ":" + std::to_string(rmse.back());
      }
      std::printf("%s\n", line.c_str());
      EXPECT_LT(rmse[1], 0.75 * rmse[0]) << line;
      EXPECT_LT(rmse[2], 0.75 * rmse[1]) << line;
      EXPECT_LT(rmse[2], 0.03) << line;
    }
  }
}

// With independent seeds in f(A) and f(A_B^i), Jansen's squared difference of seed means carries
// the noise 2 (sigma^2 / r) / 2 = sigma^2 / r: the seed share over r, 0.1 here. The corrected
// estimator is unbiased: averaged over replicates it is within its standard error of the truth,
// while the uncorrected one is off by sigma^2 / (r Var Y). Also with noise whose sd depends on x_1
// (heteroscedastic), which the run-by-run correction handles.
TEST(SobolIndices, TotalIndexIsCorrectedForTheSeedNoise) {
  for (bool hetero : {false, true}) {
    Problem p = gFunction();
    if (hetero) {
      // sd(x) = c (0.5 + x_1), E[sd^2] = c^2 (0.25 + 0.5 + 1/3) = c^2 13/12; same E[Var(Y|X)] as before.
      const double c = std::sqrt(p.var_seed * 12 / 13);
      p.noise_sd = [c](const double* x) { return c * (0.5 + x[0]); };
    }
    const int R = 40;
    const std::size_t N = 512, r = 2;
    std::vector<double> meanCorr(p.d(), 0), meanRaw(p.d(), 0), sq(p.d(), 0);
    double meanSeed = 0;
    for (int rep = 0; rep < R; ++rep) {
      const DesignSettings ds = replicateDesign(DesignKind::MonteCarlo, 0x7A + hetero, rep);
      const SaltelliOutputs o = simulate(p, ds, N, r, riser::hashCombine(ds.seed, 1));
      SobolSettings s;
      s.resamples = 0;
      const SobolResult res = sobolIndices(o, s);
      meanSeed += res.seed_share.value / R;
      for (std::size_t i = 0; i < p.d(); ++i) {
        // Jansen without the correction, from the seed means.
        double raw = 0;
        for (std::size_t j = 0; j < N; ++j) {
          const std::size_t a = saltelliRun(p.d(), {j, kBlockA}), ab = saltelliRun(p.d(), {j, blockAB(i)});
          const double ma = (o.at(a, 0) + o.at(a, 1)) / 2, mab = (o.at(ab, 0) + o.at(ab, 1)) / 2;
          raw += (ma - mab) * (ma - mab) / (2.0 * N);
        }
        meanRaw[i] += raw / res.var_total.value / R;
        meanCorr[i] += res.total[i].value / R;
        sq[i] += res.total[i].value * res.total[i].value / R;
      }
    }
    const double VY = p.varTotal();
    EXPECT_NEAR(meanSeed, p.var_seed / VY, 0.01);
    for (std::size_t i = 0; i < p.d(); ++i) {
      const double truth = p.v_total[i] / VY;
      const double se = std::sqrt(std::max(sq[i] - meanCorr[i] * meanCorr[i], 0.0) / (R - 1));
      std::printf("%s ST%zu: truth %.4f corrected %.4f (se %.4f) uncorrected %.4f\n", hetero ? "hetero" : "homo",
                  i + 1, truth, meanCorr[i], se, meanRaw[i]);
      EXPECT_NEAR(meanCorr[i], truth, 3 * se + 1e-3);
      EXPECT_NEAR(meanRaw[i] - truth, p.var_seed / (r * VY), 0.02);
    }
  }
}

TEST(SobolIndices, SeedShareIsRecoveredWithinItsInterval) {
  for (const Problem& p : {ishigami(), gFunction()}) {
    DesignSettings ds;
    ds.seed = 77;
    const SaltelliOutputs o = simulate(p, ds, 1024, 2, 78);
    const SobolResult res = sobolIndices(o, SobolSettings{});
    const double truth = p.var_seed / p.varTotal();
    std::printf("%s seed share %.4f [%.4f, %.4f] truth %.4f\n", p.name.c_str(), res.seed_share.value,
                res.seed_share.ci->lo, res.seed_share.ci->hi, truth);
    EXPECT_LE(res.seed_share.ci->lo, truth);
    EXPECT_GE(res.seed_share.ci->hi, truth);
    EXPECT_LT(res.seed_share.ci->hi - res.seed_share.ci->lo, 0.1);
    EXPECT_NEAR(res.mean.value, p.mean, 4 * std::sqrt(p.varTotal() / (2 * 1024)));
  }
}

TEST(SobolIndices, OutputDistribution) {
  // Y = x_1 + noise with x_1 ~ U(0, 1) and noise N(0, 0.1^2): mean 1/2, Var = 1/12 + 0.01.
  Problem p;
  p.name = "linear";
  p.inputs = {uniformInput(0, 1), uniformInput(0, 1)};
  p.f = [](const double* x) { return x[0]; };
  p.noise_sd = [](const double*) { return 0.1; };
  DesignSettings ds;
  ds.kind = DesignKind::MonteCarlo;
  const SaltelliOutputs o = simulate(p, ds, 4000, 2, 3);
  const OutputDistribution od = outputDistribution(o);
  EXPECT_EQ(od.n, 2u * 4000 * 2);
  EXPECT_NEAR(od.mean, 0.5, 0.01);
  EXPECT_NEAR(od.sd, std::sqrt(1.0 / 12 + 0.01), 0.01);
  EXPECT_NEAR(od.quantiles[2], 0.5, 0.02);  // the median
  EXPECT_NEAR(od.cdf(0.5), 0.5, 0.01);
  EXPECT_EQ(od.cdf(-10), 0.0);
  EXPECT_EQ(od.cdf(10), 1.0);
  for (std::size_t k = 1; k < od.quantiles.size(); ++k) EXPECT_LE(od.quantiles[k - 1], od.quantiles[k]);
  // The indices of an additive model: S_1 + seed = 1, S_2 = S_T2 = 0.
  const SobolResult res = sobolIndices(o, SobolSettings{});
  EXPECT_NEAR(res.first[0].value + res.seed_share.value, 1, 0.05);
  EXPECT_NEAR(res.first[1].value, 0, 0.03);
  EXPECT_NEAR(res.total[1].value, 0, 0.01);
}

// Coverage of the 95 % intervals (the default bootstrap-t, 1000 resamples) of every index (relative
// to Var(Y) and to Var(f)) and of the seed share over R = 200 replicates (independent design, noise
// and bootstrap seeds) at N = 512, r = 2, Monte Carlo base. A problem has 2d + 1 statistics (13 for
// the g function): at 0.95 - 2 SE each, one of them would miss by chance about every fourth run of
// a method of exact coverage. So each statistic is held to 0.95 - 3 SE (0.904; a chance miss in
// about 2 % of runs) and their mean to 0.95 - 2 SE (0.919; the statistics are positively
// correlated, so the SE of the mean is at most that of one). The full grid (N = 256 to 4096, up to
// 1000 replicates, 0.95 - 2 SE per statistic, the percentile and BCa intervals beside it) is
// test_sobol_indices_full.cpp.
TEST(SobolIndices, CoverageOfTheBootstrapIntervals) {
  const auto t0 = std::chrono::steady_clock::now();
  const int R = 200;
  const double se = std::sqrt(0.95 * 0.05 / R);
  SobolSettings s;
  s.resamples = 1000;
  for (const Problem& p : {ishigami(), gFunction()}) {
    const CoverageCell c = coverage(p, DesignKind::MonteCarlo, 512, 2, R, s);
    std::printf("%s\n", coverageLine(p.name + " MC N=512 bootstrap-t R=200:", c).c_str());
    double sum = 0;
    int m = 0;
    for (std::size_t q = 0; q < c.stats.size(); ++q) {
      EXPECT_GE(c.share(q), 0.95 - 3 * se)
          << p.name << " " << c.stats[q].name << " truth " << c.stats[q].truth << " bias " << c.bias[q];
      // The noisy Ishigami function's indices and seed share (relative to Var(Y)) are held to
      // 0.95 - 2 SE each, the acceptance level for the method (docs/SENSITIVITY.md).
      if (p.name == "Ishigami" && c.stats[q].name.find('|') == std::string::npos) {
        EXPECT_GE(c.share(q), 0.95 - 2 * se) << c.stats[q].name;
      }
      if (c.stats[q].name.find('|') == std::string::npos) sum += c.share(q), ++m;  // the Var(Y) ones
    }
    std::printf("%s mean coverage %.3f\n", p.name.c_str(), sum / m);
    EXPECT_GE(sum / m, 0.95 - 2 * se) << p.name;
  }
  std::printf("coverage: %.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}
