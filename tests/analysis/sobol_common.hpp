#pragma once
// Analytic test functions for the Sobol' indices (tests/analysis/test_sobol_indices*.cpp): the
// Ishigami function and the Sobol' g function with their closed-form variance decompositions, a
// stochastic "simulator" made of either plus Gaussian noise of known variance (a pure function of
// (x, seed), as a riser realization is), and the coverage experiment.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "core/util/SampleDesign.hpp"
#include "analysis/SobolIndices.hpp"
#include "core/util/Hash.hpp"

namespace sobtest {

using namespace riser::analysis;
using namespace riser::sampling;

//! A deterministic model f, its inputs and its exact decomposition; the noise added to it.
struct Problem {
  std::string name;
  std::vector<InputDistribution> inputs;
  std::function<double(const double*)> f;
  double mean = 0, var_f = 0;               // E[f], Var(f)
  std::vector<double> v_first, v_total;     // Var(E[f|X_i]), E[Var(f|X_~i)]
  std::function<double(const double*)> noise_sd;  // sd of the noise at x
  double var_seed = 0;                      // E[noise_sd(X)^2]
  std::size_t d() const { return inputs.size(); }
  double varTotal() const { return var_f + var_seed; }
};

// Ishigami & Homma 1990: f = sin x1 + a sin^2 x2 + b x3^4 sin x1, x_i ~ U(-pi, pi). Decomposition
// (e.g. Saltelli et al. 2008, Global Sensitivity Analysis: The Primer, §1.2.10):
//   V1 = b pi^4 / 5 + b^2 pi^8 / 50 + 1/2, V2 = a^2 / 8, V3 = 0, V13 = 8 b^2 pi^8 / 225.
inline Problem ishigami(double seedShare = 0.2, double a = 7, double b = 0.1) {
  const double pi = std::numbers::pi, pi4 = std::pow(pi, 4), pi8 = std::pow(pi, 8);
  Problem p;
  p.name = "Ishigami";
  p.inputs.assign(3, uniformInput(-pi, pi));
  p.f = [a, b](const double* x) {
    return std::sin(x[0]) + a * std::sin(x[1]) * std::sin(x[1]) + b * std::pow(x[2], 4) * std::sin(x[0]);
  };
  const double V1 = b * pi4 / 5 + b * b * pi8 / 50 + 0.5, V2 = a * a / 8, V13 = 8 * b * b * pi8 / 225;
  p.mean = a / 2;
  p.var_f = V1 + V2 + V13;
  p.v_first = {V1, V2, 0.0};
  p.v_total = {V1 + V13, V2, V13};
  // Noise variance s^2 with s^2 / (Var f + s^2) = seedShare.
  const double s2 = p.var_f * seedShare / (1 - seedShare);
  p.noise_sd = [s = std::sqrt(s2)](const double*) { return s; };
  p.var_seed = s2;
  return p;
}

// Sobol' g function (Saltelli & Sobol' 1995): f = prod_k (|4 x_k - 2| + a_k) / (1 + a_k),
//! "S3", "ST3|f": appended, since GCC 12's -Wrestrict misfires on "S" + std::string&&.
inline std::string indexName(const char* prefix, std::size_t k, const char* tail = "") {
  std::string s = prefix;
  s += std::to_string(k);
  s += tail;
  return s;
}

// x_k ~ U(0, 1). V_k = 1 / (3 (1 + a_k)^2), Var f = prod (1 + V_k) - 1,
// V_Tk = V_k prod_{j != k} (1 + V_j).
inline Problem gFunction(double seedShare = 0.2, std::vector<double> a = {0, 1, 4.5, 9, 99, 99}) {
  Problem p;
  p.name = "Sobol g";
  const std::size_t d = a.size();
  p.inputs.assign(d, uniformInput(0, 1));
  p.f = [a](const double* x) {
    double y = 1;
    for (std::size_t k = 0; k < a.size(); ++k) y *= (std::fabs(4 * x[k] - 2) + a[k]) / (1 + a[k]);
    return y;
  };
  std::vector<double> V(d);
  double prod = 1;
  for (std::size_t k = 0; k < d; ++k) V[k] = 1 / (3 * (1 + a[k]) * (1 + a[k])), prod *= 1 + V[k];
  p.mean = 1;
  p.var_f = prod - 1;
  for (std::size_t k = 0; k < d; ++k) {
    p.v_first.push_back(V[k]);
    p.v_total.push_back(V[k] * prod / (1 + V[k]));
  }
  const double s2 = p.var_f * seedShare / (1 - seedShare);
  p.noise_sd = [s = std::sqrt(s2)](const double*) { return s; };
  p.var_seed = s2;
  return p;
}

//! A standard normal variate from a seed (Box-Muller on two counter hashes): the "realization"'s
//! noise is a pure function of its seed.
inline double gaussianOfSeed(std::uint64_t seed) {
  const double u1 = (static_cast<double>(riser::splitmix64(seed) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = (static_cast<double>(riser::splitmix64(seed ^ 0x5bd1e995ULL) >> 11) + 0.5) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

//! The Saltelli design's runs of problem p, r seeds each: y = f(x) + noise_sd(x) eps(seed).
inline SaltelliOutputs simulate(const Problem& p, const DesignSettings& ds, std::size_t rows, std::size_t seeds,
                                std::uint64_t noiseBase) {
  const std::size_t d = p.d();
  const PointSet x = toInputs(p.inputs, saltelliPoints(ds, d, rows));
  SaltelliOutputs o{d, rows, seeds, std::vector<double>(x.count * seeds)};
  for (std::size_t run = 0; run < x.count; ++run) {
    const double* xr = &x.u[run * d];
    const double fx = p.f(xr), sd = p.noise_sd(xr);
    for (std::size_t k = 0; k < seeds; ++k) o.y[run * seeds + k] = fx + sd * gaussianOfSeed(runSeed(noiseBase, run, k));
  }
  return o;
}

//! One estimated statistic and its truth.
struct Stat {
  std::string name;
  double truth;
  const Estimate& (*get)(const SobolResult&, std::size_t);
  std::size_t i;
};

inline std::vector<Stat> statsOf(const Problem& p) {
  std::vector<Stat> s;
  const double VY = p.varTotal(), Vf = p.var_f;
  for (std::size_t i = 0; i < p.d(); ++i)
    s.push_back({indexName("S", i + 1), p.v_first[i] / VY,
                 [](const SobolResult& r, std::size_t k) -> const Estimate& { return r.first[k]; }, i});
  for (std::size_t i = 0; i < p.d(); ++i)
    s.push_back({indexName("ST", i + 1), p.v_total[i] / VY,
                 [](const SobolResult& r, std::size_t k) -> const Estimate& { return r.total[k]; }, i});
  s.push_back({"seed", p.var_seed / VY, [](const SobolResult& r, std::size_t) -> const Estimate& { return r.seed_share; }, 0});
  for (std::size_t i = 0; i < p.d(); ++i)
    s.push_back({indexName("S", i + 1, "|f"), p.v_first[i] / Vf,
                 [](const SobolResult& r, std::size_t k) -> const Estimate& { return r.first_mean[k]; }, i});
  for (std::size_t i = 0; i < p.d(); ++i)
    s.push_back({indexName("ST", i + 1, "|f"), p.v_total[i] / Vf,
                 [](const SobolResult& r, std::size_t k) -> const Estimate& { return r.total_mean[k]; }, i});
  return s;
}

//! Seeds of replicate `rep` of an experiment: design, noise and bootstrap streams all distinct.
inline DesignSettings replicateDesign(DesignKind kind, std::uint64_t tag, int rep) {
  DesignSettings ds;
  ds.kind = kind;
  ds.seed = riser::hashCombine(tag, static_cast<std::uint64_t>(rep));
  return ds;
}

struct CoverageCell {
  std::vector<Stat> stats;
  std::vector<int> covered;         // per stat
  std::vector<double> width, bias;  // per stat, mean over replicates
  std::vector<double> sd;           // per stat, sd of the estimates over replicates
  int replicates = 0;
  double share(std::size_t q) const { return static_cast<double>(covered[q]) / replicates; }
};

//! R replicates of (design, noise, bootstrap) at N rows and r seeds: the share of intervals that
//! hold the truth, per statistic.
inline CoverageCell coverage(const Problem& p, DesignKind kind, std::size_t rows, std::size_t seeds, int R,
                             const SobolSettings& base) {
  CoverageCell c;
  c.stats = statsOf(p);
  c.covered.assign(c.stats.size(), 0);
  c.width.assign(c.stats.size(), 0.0);
  c.bias.assign(c.stats.size(), 0.0);
  c.sd.assign(c.stats.size(), 0.0);
  c.replicates = R;
  std::vector<double> sq(c.stats.size(), 0.0);
  const std::uint64_t tag = riser::fnv1a64(p.name) ^ (rows * 0x9e37ULL) ^ static_cast<std::uint64_t>(kind);
  for (int rep = 0; rep < R; ++rep) {
    const DesignSettings ds = replicateDesign(kind, tag, rep);
    const SaltelliOutputs o = simulate(p, ds, rows, seeds, riser::hashCombine(ds.seed, 1));
    SobolSettings s = base;
    s.seed = riser::hashCombine(ds.seed, 2);
    const SobolResult res = sobolIndices(o, s);
    for (std::size_t q = 0; q < c.stats.size(); ++q) {
      const Estimate& e = c.stats[q].get(res, c.stats[q].i);
      c.bias[q] += (e.value - c.stats[q].truth) / R;
      sq[q] += (e.value - c.stats[q].truth) * (e.value - c.stats[q].truth) / R;
      if (!e.ci) continue;
      c.width[q] += (e.ci->hi - e.ci->lo) / R;
      if (e.ci->lo <= c.stats[q].truth && c.stats[q].truth <= e.ci->hi) ++c.covered[q];
    }
  }
  for (std::size_t q = 0; q < c.stats.size(); ++q)
    c.sd[q] = std::sqrt(std::max(sq[q] - c.bias[q] * c.bias[q], 0.0) * R / std::max(R - 1, 1));
  return c;
}

inline double coverageBound(double conf, int R) { return conf - 2 * std::sqrt(conf * (1 - conf) / R); }

inline std::string coverageLine(const std::string& label, const CoverageCell& c) {
  std::string s = label;
  char buf[96];
  for (std::size_t q = 0; q < c.stats.size(); ++q) {
    std::snprintf(buf, sizeof buf, " %s=%.3f", c.stats[q].name.c_str(), c.share(q));
    s += buf;
  }
  return s;
}

}  // namespace sobtest
