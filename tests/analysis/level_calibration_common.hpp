#pragma once
// Calibration of U_L's magnitude set (analysis/LevelCrossing.hpp: the log-mean method, U_L's headline
// before the sign tests; the headline is calibrated in median_calibration_common.hpp) and of
// the logistic U_50 (logisticCriticalVelocity) against truths neither was built from. Shared by
// test_level_calibration.cpp (default suite, R = 200 on a subset of cells) and
// test_level_calibration_full.cpp (label `slow`, R = 400 on every cell, the Markdown tables of
// docs/results/calibration.md). Header only: tests/CMakeLists.txt builds every tests/<layer>/*.cpp
// into its own executable.
//
// A truth is a median curve m(U) of the order parameter (the relative excess RMS), non-increasing,
// shaped like the paper riser's (1.34-1.45 at 4.75-5 m/s, 0.6 near 5.25, 0.46 at 5.5, 0.34 at 6,
// 0.25 at 7, 0.18 at 8, 0.15 at 10). One realization at U:
//   log y = log m(U) + sd(U) eps,  eps ~ N(0, 1),
// with sd(U) centred on the truth's own crossing U_L (the spread peaks at the transition):
//   real  : 0.01 + 0.056 exp(-((U - U_L) / w)^2), w = 0.45 below U_L, 0.52 above (0.066 at U_L,
//           0.051 / 0.026 at 0.25 / 0.5 m/s below it, 0.017 at 0.75 above, 0.010 far above: fig4's)
//   heavy : 0.05 + 0.25 / (1 + exp((U - U_L - 0.25) / 0.15))  (0.05 far above, 0.26-0.30 at and below)
//   none  : sd = 0 (noise-free; the analysis floors sample variances at 1e-30).
// Informative exclusion (the runs that choke or do not become stationary are not developed, and they
// are the ones with the highest y): at 4.75 m/s the round(4/6 n) highest of n seeds are dropped, at
// 5 m/s round(1/6 n) (fig4: 4 of 6 and 1 of 6), at 4.9 m/s (only in the adaptive-shaped design) 1
// of 2 as in the committed adaptive study; at least one seed is kept.
// Targets: U_L with m(U_L) = L (bisection; at a cliff the cliff's position) and U_50 with
// P(y > L | U) = 1/2 (bisection of the model's probability; equal to U_L for this log-symmetric
// noise: the test checks it).
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/LevelCrossing.hpp"
#include "analysis/Stats.hpp"
#include "core/util/Hash.hpp"

namespace lcal {

using riser::analysis::CriticalVelocity;
using riser::analysis::LevelClass;
using riser::analysis::LevelCrossing;
using riser::analysis::Rng;
using riser::analysis::UcOptions;

inline constexpr double kLevel = 0.6;  // L: the default unstable.threshold
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr std::uint64_t kSeedBase = 20250611ULL;  // every replicate's seed derives from it

// ---------------------------------------------------------------------------------------------
// Truths

//! The stable-side baseline shared by the saturating and cliff truths: 0.46 at 5.5, 0.36 at 6,
//! 0.24 at 7, 0.19 at 8, 0.15 at 10 m/s.
inline double baseline(double u) { return 0.14 + 0.32 * std::exp(-0.75 * (u - 5.5)); }
inline constexpr double kPlateau = 1.38;

//! Saturating: a logistic step (width 0.06 m/s, centre u0) in log y from the baseline to the plateau.
inline double saturating(double u, double u0 = 5.11) {
  const double s = 1.0 / (1.0 + std::exp((u - u0) / 0.06));
  return std::exp((1.0 - s) * std::log(baseline(u)) + s * std::log(kPlateau));
}

struct Truth {
  std::string key;      // short name in the tables
  std::string formula;  // what it is
  std::function<double(double)> m;
};

inline const std::vector<Truth>& truths() {
  static const std::vector<Truth> t = {
      {"kinked", "0.25 exp(0.35 (7 - U)) exp(2.2 (5.5 - U)_+): log-linear above the kink at 5.5, slope 2.55 below",
       [](double u) { return 0.25 * std::exp(0.35 * (7.0 - u)) * std::exp(2.2 * std::max(5.5 - u, 0.0)); }},
      {"convex", "0.12 + 0.63 exp(-1.05 (U - 5)): smooth, convex (also in log y), no kink",
       [](double u) { return 0.12 + 0.63 * std::exp(-1.05 * (u - 5.0)); }},
      {"saturating", "plateau 1.38 below, baseline above, a logistic step in log y at 5.11 (width 0.06)",
       [](double u) { return saturating(u); }},
      {"cliff-gap", "1.38 below 5.375 m/s (inside a grid gap), the baseline from 5.375",
       [](double u) { return u < 5.375 ? kPlateau : baseline(u); }},
      {"cliff-point", "1.38 below 5.5 m/s (a design point), the baseline from 5.5 (m(5.5) = 0.46)",
       [](double u) { return u < 5.5 ? kPlateau : baseline(u); }},
      {"step8", "saturating x 0.85 from 8 m/s (the inlet rule doubling N_IN lowers the level)",
       [](double u) { return saturating(u) * (u >= 8.0 ? 0.85 : 1.0); }},
      // Adversarial: the saturating truth moved so that m(5.25) = 0.599, just below L at a design
      // point and at the peak of the spread: 5.25 m/s is then Below in truth and a lower bound that
      // exceeds the true median there by 0.2 % puts it Above and the set misses. Its coverage is
      // the per-velocity bound's validity at that point.
      {"edge", "the saturating truth with its step at 5.1384: m(5.25) = 0.599, U_L just below 5.25",
       [](double u) { return saturating(u, 5.1384); }},
  };
  return t;
}

//! U_L: m(U_L) = L, by bisection on [3, 12] (m non-increasing; at a cliff its position).
inline double levelTruth(const Truth& t, double level = kLevel) {
  double lo = 3.0, hi = 12.0;
  for (int it = 0; it < 200; ++it) {
    double mid = 0.5 * (lo + hi);
    (t.m(mid) > level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// ---------------------------------------------------------------------------------------------
// Noise

enum class Noise { None, Real, Heavy };
inline const char* noiseName(Noise n) {
  switch (n) {
    case Noise::None: return "none";
    case Noise::Real: return "real";
    case Noise::Heavy: return "heavy";
  }
  return "?";
}
//! sd of log y at U for a truth crossing at ul.
inline double sdLog(Noise n, double u, double ul) {
  switch (n) {
    case Noise::None: return 0.0;
    case Noise::Real: {
      const double w = u < ul ? 0.45 : 0.52, d = (u - ul) / w;
      return 0.01 + 0.056 * std::exp(-d * d);
    }
    case Noise::Heavy: return 0.05 + 0.25 / (1.0 + std::exp((u - ul - 0.25) / 0.15));
  }
  return 0.0;
}
//! P(y > L | U) under the model (a step for sd = 0).
inline double probAbove(const Truth& t, Noise n, double u, double ul, double level = kLevel) {
  const double sd = sdLog(n, u, ul), z = std::log(t.m(u)) - std::log(level);
  if (sd <= 0) return z > 0 ? 1.0 : 0.0;
  return gsl_cdf_ugaussian_P(z / sd);
}
//! U_50: P(y > L | U) = 1/2, by bisection (P non-increasing in U for these truths).
inline double fiftyTruth(const Truth& t, Noise n, double level = kLevel) {
  const double ul = levelTruth(t, level);
  double lo = 3.0, hi = 12.0;
  for (int it = 0; it < 200; ++it) {
    double mid = 0.5 * (lo + hi);
    (probAbove(t, n, mid, ul, level) > 0.5 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// ---------------------------------------------------------------------------------------------
// Designs and exclusion

struct Design {
  std::string key;
  std::vector<double> u;
  std::vector<int> seeds;  // per velocity
};
inline Design uniform(std::string key, std::vector<double> u, int seeds) {
  std::vector<int> s(u.size(), seeds);
  return {std::move(key), std::move(u), std::move(s)};
}
inline const std::vector<Design>& designs() {
  static const std::vector<Design> d = {
      uniform("demo 4x2", {5, 5.5, 6, 7}, 2),
      uniform("5x3", {5, 5.5, 6, 6.5, 7}, 3),
      uniform("6x3", {4.5, 5, 5.5, 6, 6.5, 7}, 3),
      uniform("fig4 11x6", {4.75, 5, 5.25, 5.5, 5.75, 6, 6.25, 6.5, 7, 8, 10}, 6),
      uniform("dense 12x4", {4.5, 4.75, 5, 5.25, 5.5, 5.75, 6, 6.25, 6.5, 7, 8, 10}, 4),
      uniform("coarse 6x4", {4, 5, 6, 7, 8, 10}, 4),
      uniform("{5,5.5,6,7}x6", {5, 5.5, 6, 7}, 6),
      uniform("{5,5.25,6,7}x6", {5, 5.25, 6, 7}, 6),
      uniform("{5,5.75,6.5,7}x6", {5, 5.75, 6.5, 7}, 6),
      // The committed adaptive study as run (docs/results/adaptive_threshold; its 4.5 m/s runs
      // all choked and are left out): 4.9 x 2 (one not developed), 5.25 x 4, 6, 6.05, 7.5, 9 x 2.
      {"adaptive 6", {4.9, 5.25, 6, 6.05, 7.5, 9}, {2, 4, 2, 2, 2, 2}},
  };
  return d;
}
//! The share of a velocity's seeds that is not developed (the highest y), fig4's rates.
inline double excludedShare(double u) {
  if (std::fabs(u - 4.75) < 1e-9) return 4.0 / 6.0;
  if (std::fabs(u - 5.0) < 1e-9) return 1.0 / 6.0;
  if (std::fabs(u - 4.9) < 1e-9) return 0.5;
  return 0.0;
}
inline int excludedCount(double u, int seeds) {
  long k = std::lround(excludedShare(u) * seeds);
  return static_cast<int>(std::clamp(k, 0L, static_cast<long>(seeds - 1)));
}

struct Data {
  std::vector<double> u, y;
  std::vector<int> unstable, stratum;
};
//! One replicate: every seed drawn, then the highest excluded where the design says so.
inline Data simulate(const Design& d, const Truth& t, Noise n, double ul, const Rng& rng, bool exclude = true) {
  Data x;
  for (std::size_t j = 0; j < d.u.size(); ++j) {
    const double u = d.u[j], lm = std::log(t.m(u)), sd = sdLog(n, u, ul);
    std::vector<double> z;
    for (int s = 0; s < d.seeds[j]; ++s) z.push_back(lm + (sd > 0 ? rng.gaussian(sd) : 0.0));
    std::sort(z.begin(), z.end());
    const int keep = d.seeds[j] - (exclude ? excludedCount(u, d.seeds[j]) : 0);
    for (int s = 0; s < keep; ++s) {
      const double y = std::exp(z[static_cast<std::size_t>(s)]);
      x.u.push_back(u);
      x.y.push_back(y);
      x.unstable.push_back(y > kLevel ? 1 : 0);
      x.stratum.push_back(static_cast<int>(j));
    }
  }
  return x;
}

inline std::uint64_t replicateSeed(std::size_t design, std::size_t truth, Noise n, int rep) {
  std::uint64_t h = riser::splitmix64(kSeedBase);
  h = riser::splitmix64(h ^ (1000 + design));
  h = riser::splitmix64(h ^ (2000 + truth));
  h = riser::splitmix64(h ^ (3000 + static_cast<std::uint64_t>(n)));
  return riser::splitmix64(h ^ (1000000ULL + static_cast<std::uint64_t>(rep)));
}

// ---------------------------------------------------------------------------------------------
// Tallies

inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

//! Per velocity of a design, over the replicates: how often its one-sided bounds missed the true
//! median (lower bound above log m, upper below) against the nominal alpha_each, and how often it
//! was classed on the wrong side of L.
struct VelocityTally {
  double u = 0, truthLog = 0, trueSd = 0;
  std::size_t n = 0;  // realizations kept (after the exclusion)
  bool excluded = false;  // some of its seeds excluded (its mean biased low by design)
  int tested = 0, lowerMiss = 0, upperMiss = 0, wrongAbove = 0, wrongBelow = 0, causedMiss = 0;
  double alphaSum = 0;       // sum over tested replicates of alpha_each: the expected misses per side
  double logVarRatio = 0;    // sum of log(moderated var / true var)
  double dfSum = 0;          // sum of the moderated variance's df
  double meanErr = 0;        // sum of (mean of log y - log m): the exclusion's bias
  double sdRatio() const { return tested && trueSd > 0 ? std::exp(0.5 * logVarRatio / tested) : std::nan(""); }
  double df() const { return tested ? dfSum / tested : std::nan(""); }
  double bias() const { return tested ? meanErr / tested : std::nan(""); }
};

struct LevelTally {
  int replicates = 0, covered = 0, closed = 0, openLo = 0, openHi = 0, none = 0;
  std::vector<double> widths, interpErr;
  std::vector<VelocityTally> perU;
  //! `excluded(u)`: whether the design excluded seeds at u.
  void add(const CriticalVelocity& r, double ul, const Truth& t, Noise noise,
           const std::function<bool(double)>& excluded) {
    ++replicates;
    // The magnitude set (the moderated t bounds at alpha / k): these tables calibrate it; the
    // headline sign-test set is calibrated in median_calibration_common.hpp.
    const LevelCrossing& c = *r.crossing;
    const double lo = c.mag_lo, hi = c.mag_hi;
    if (!std::isfinite(lo) && !std::isfinite(hi)) ++none;
    else if (c.magnitudeClosed()) ++closed, widths.push_back(hi - lo);
    else if (!std::isfinite(lo)) ++openLo;
    else ++openHi;
    const bool cov = lo <= ul && ul <= hi;
    covered += cov ? 1 : 0;
    if (c.interpolated) interpErr.push_back(*c.interpolated - ul);
    for (const auto& p : c.points) {
      auto it = std::find_if(perU.begin(), perU.end(), [&](const VelocityTally& v) { return v.u == p.u; });
      if (it == perU.end()) {
        VelocityTally v;
        v.u = p.u;
        v.truthLog = std::log(t.m(p.u));
        v.trueSd = sdLog(noise, p.u, ul);
        v.n = p.n;
        v.excluded = excluded(p.u);
        perU.push_back(v);
        it = perU.end() - 1;
      }
      if (!p.tested) continue;
      ++it->tested;
      if (it->trueSd > 0) it->logVarRatio += std::log(p.var / (it->trueSd * it->trueSd));
      it->dfSum += p.df;
      it->meanErr += p.mean - it->truthLog;
      it->alphaSum += c.alpha_each;
      it->lowerMiss += p.lower > it->truthLog ? 1 : 0;
      it->upperMiss += p.upper < it->truthLog ? 1 : 0;
      const double m = t.m(p.u);
      it->wrongAbove += (p.mag_cls == LevelClass::Above && !(m > kLevel)) ? 1 : 0;
      it->wrongBelow += (p.mag_cls == LevelClass::Below && !(m < kLevel)) ? 1 : 0;
      if (!cov && ((lo > ul && p.u == lo) || (hi < ul && p.u == hi))) ++it->causedMiss;
    }
  }
  double rate(int k) const { return replicates ? static_cast<double>(k) / replicates : std::nan(""); }
  double coverage() const { return rate(covered); }
  double coverageSe() const {
    const double p = coverage();
    return std::sqrt(p * (1 - p) / replicates);
  }
  //! The largest ratio of a side's bound misses to its expected count (alpha_each R), and where.
  //! Velocities with an exclusion are left out (their mean is biased low by design).
  double worstBoundRatio(double* where = nullptr, bool* lowerSide = nullptr) const {
    double worst = 0;
    for (const auto& v : perU) {
      if (v.alphaSum <= 0 || v.excluded) continue;
      for (bool lower : {true, false}) {
        double r = (lower ? v.lowerMiss : v.upperMiss) / v.alphaSum;
        if (r > worst) {
          worst = r;
          if (where) *where = v.u;
          if (lowerSide) *lowerSide = lower;
        }
      }
    }
    return worst;
  }
};

struct LogisticTally {
  int replicates = 0, supported = 0, bracket = 0, interval = 0, open = 0, covered = 0;
  std::vector<double> widths;
  void add(const CriticalVelocity& r, double target) {
    ++replicates;
    if (!r.supported) return;
    ++supported;
    if (r.bracket_lo && r.bracket_hi) ++bracket;
    else ++interval;
    auto range = r.range();
    if (!range) return;
    if (std::isfinite(range->lo) && std::isfinite(range->hi)) widths.push_back(range->hi - range->lo);
    else ++open;
    covered += (range->lo <= target && target <= range->hi) ? 1 : 0;
  }
  double rate(int k) const { return replicates ? static_cast<double>(k) / replicates : std::nan(""); }
  double coverage() const { return supported ? static_cast<double>(covered) / supported : std::nan(""); }
  double coverageSe() const {
    const double p = coverage();
    return supported ? std::sqrt(p * (1 - p) / supported) : std::nan("");
  }
};

struct Cell {
  std::size_t design = 0, truth = 0;
  Noise noise = Noise::Real;
  double ul = 0, u50 = 0;
  LevelTally level;
  LogisticTally logistic;
};

//! R replicates of one (design, truth, noise): both methods on the same simulated data.
inline Cell runCell(std::size_t di, std::size_t ti, Noise n, int replicates, bool withLogistic = true,
                    bool exclude = true) {
  const Design& d = designs()[di];
  const Truth& t = truths()[ti];
  Cell c;
  c.design = di, c.truth = ti, c.noise = n;
  c.ul = levelTruth(t);
  c.u50 = fiftyTruth(t, n);
  const UcOptions opt;
  for (int rep = 0; rep < replicates; ++rep) {
    Rng rng(replicateSeed(di, ti, n, rep));
    Data x = simulate(d, t, n, c.ul, rng, exclude);
    c.level.add(riser::analysis::levelCriticalVelocity(x.u, x.y, x.stratum, opt), c.ul, t, n, [&](double u) {
      if (!exclude) return false;
      for (std::size_t j = 0; j < d.u.size(); ++j)
        if (d.u[j] == u) return excludedCount(u, d.seeds[j]) > 0;
      return false;
    });
    if (withLogistic)
      c.logistic.add(riser::analysis::logisticCriticalVelocity(x.u, x.unstable, x.stratum, opt), c.u50);
  }
  return c;
}

//! Where the report claims the set's coverage: every design with >= 2 seeds per velocity (all of
//! them here), at the real noise size.
inline bool claimed(const Cell& c) {
  const auto& s = designs()[c.design].seeds;
  return c.noise == Noise::Real && *std::min_element(s.begin(), s.end()) >= 2;
}
//! coverage >= 0.95 - 2 SE, the SE at the measured coverage (a measured 1.0 has SE 0: passes).
inline double coverageBound(const Cell& c, double nominal = 0.95) { return nominal - 2.0 * c.level.coverageSe(); }

// ---------------------------------------------------------------------------------------------
// Noise-free: one evaluation per (design, truth)

struct NoiseFree {
  std::size_t design = 0, truth = 0;
  double ul = 0;
  double lo = -kInf, hi = kInf;  // the magnitude set
  double headLo = -kInf, headHi = kInf;  // the headline (sign-test) set
  std::optional<double> interpolated, breakpoint, bracketLo, bracketHi, u50Estimate;
  bool logisticSupported = false;
  int misclassified = 0, ambiguous = 0, untested = 0;
  std::string logisticDecision, onsetDecision;
  bool contains() const { return lo <= ul && ul <= hi; }
};
inline NoiseFree noiseFree(std::size_t di, std::size_t ti) {
  const Design& d = designs()[di];
  const Truth& t = truths()[ti];
  NoiseFree r;
  r.design = di, r.truth = ti;
  r.ul = levelTruth(t);
  Rng rng(1);  // not drawn from
  Data x = simulate(d, t, Noise::None, r.ul, rng);
  const UcOptions opt;
  CriticalVelocity lv = riser::analysis::levelCriticalVelocity(x.u, x.y, x.stratum, opt);
  r.lo = lv.crossing->mag_lo, r.hi = lv.crossing->mag_hi;
  r.headLo = lv.crossing->lo, r.headHi = lv.crossing->hi;
  r.interpolated = lv.crossing->interpolated;
  for (const auto& p : lv.crossing->points) {
    if (!p.tested) {
      ++r.untested;
      continue;
    }
    const double m = t.m(p.u);
    if (p.mag_cls == LevelClass::Ambiguous) ++r.ambiguous;
    if ((p.mag_cls == LevelClass::Above && !(m > kLevel)) || (p.mag_cls == LevelClass::Below && !(m < kLevel)) ||
        (p.mag_cls == LevelClass::Ambiguous && m != kLevel))
      ++r.misclassified;
  }
  CriticalVelocity on = riser::analysis::onsetCriticalVelocity(x.u, x.y, x.stratum, opt);
  r.breakpoint = on.breakpoint;
  r.onsetDecision = on.decision;
  CriticalVelocity lg = riser::analysis::logisticCriticalVelocity(x.u, x.unstable, x.stratum, opt);
  r.logisticSupported = lg.supported;
  r.logisticDecision = lg.decision;
  r.bracketLo = lg.bracket_lo, r.bracketHi = lg.bracket_hi, r.u50Estimate = lg.estimate;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Markdown tables

inline std::string num(double v, const char* f = "%.3f") {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
inline std::string setText(double lo, double hi) {
  std::string s = "[";
  s += num(lo, "%g");
  s += ", ";
  s += num(hi, "%g");
  s += "]";
  return s;
}

struct Table {
  std::vector<std::string> head;
  std::vector<bool> right;
  std::vector<std::vector<std::string>> rows;
  std::string str() const {
    std::vector<std::size_t> w(head.size());
    for (std::size_t i = 0; i < head.size(); ++i) w[i] = std::max<std::size_t>(head[i].size(), 3);
    for (const auto& r : rows)
      for (std::size_t i = 0; i < r.size() && i < w.size(); ++i) w[i] = std::max(w[i], r[i].size());
    auto line = [&](const std::vector<std::string>& cells) {
      std::string out = "|";
      for (std::size_t i = 0; i < head.size(); ++i) {
        const std::string v = i < cells.size() ? cells[i] : std::string();
        const std::size_t pad = w[i] - std::min(w[i], v.size());
        out += ' ';
        if (right[i]) out.append(pad, ' ');
        out += v;
        if (!right[i]) out.append(pad, ' ');
        out += " |";
      }
      return out + "\n";
    };
    std::string out = line(head), sep = "|";
    for (std::size_t i = 0; i < head.size(); ++i) {
      sep += right[i] ? " " : " :";
      sep.append(w[i] - 1, '-');
      sep += right[i] ? ": |" : " |";
    }
    out += sep + "\n";
    for (const auto& r : rows) out += line(r);
    return out;
  }
};

//! "5.25 above (32)": the velocities whose wrong class made the set miss, and how often.
inline std::string missCauses(const LevelTally& t) {
  std::string s;
  for (const auto& v : t.perU)
    if (v.causedMiss) {
      if (!s.empty()) s += ", ";
      s += num(v.u, "%g") + (std::log(kLevel) > v.truthLog ? " above" : " below") + " (" +
           std::to_string(v.causedMiss) + ")";
    }
  return s.empty() ? "-" : s;
}

inline Table levelTable() {
  return {{"design", "truth", "noise", "U_L", "R", "coverage (SE)", "closed", "open below", "open above", "none",
           "median width", "interp. bias", "interp. MAE", "worst bound miss / nominal", "misses caused by"},
          {false, false, false, true, true, false, true, true, true, true, true, true, true, false, false},
          {}};
}
inline std::vector<std::string> levelRow(const Cell& c) {
  const LevelTally& t = c.level;
  double where = 0;
  bool lower = true;
  const double worst = t.worstBoundRatio(&where, &lower);
  std::vector<double> absErr;
  for (double e : t.interpErr) absErr.push_back(std::fabs(e));
  double bias = 0;
  for (double e : t.interpErr) bias += e / static_cast<double>(t.interpErr.size());
  return {designs()[c.design].key,
          truths()[c.truth].key,
          noiseName(c.noise),
          num(c.ul),
          std::to_string(t.replicates),
          num(t.coverage()) + " (" + num(t.coverageSe()) + ")",
          num(t.rate(t.closed), "%.2f"),
          num(t.rate(t.openLo), "%.2f"),
          num(t.rate(t.openHi), "%.2f"),
          num(t.rate(t.none), "%.2f"),
          num(median(t.widths), "%.3g"),
          t.interpErr.empty() ? "-" : num(bias, "%+.3f"),
          t.interpErr.empty() ? "-" : num(median(absErr), "%.3f"),
          worst > 0 ? num(worst, "%.1f") + " (" + (lower ? "lower" : "upper") + " at " + num(where, "%g") + ")"
                    : "0",
          missCauses(t)};
}

//! Per velocity of one cell: the validity of the one-sided bounds the set is made of.
inline Table boundTable() {
  return {{"design", "truth", "noise", "U", "n kept", "m(U)", "true sd", "moderated sd / true (geo. mean)",
           "mean df", "bias of mean", "alpha_each", "lower > truth", "upper < truth", "wrong class", "caused a miss"},
          {false, false, false, true, true, true, true, true, true, true, true, true, true, true, true},
          {}};
}
inline void boundRows(const Cell& c, Table& t) {
  for (const auto& v : c.level.perU) {
    const double a = v.tested ? v.alphaSum / v.tested : std::nan("");
    t.rows.push_back({designs()[c.design].key, truths()[c.truth].key, noiseName(c.noise), num(v.u, "%g"),
                      std::to_string(v.n), num(std::exp(v.truthLog), "%.3f"), num(v.trueSd, "%.3f"),
                      num(v.sdRatio(), "%.2f"), num(v.df(), "%.1f"), num(v.bias(), "%+.3f"), num(a, "%.4f"),
                      num(v.tested ? static_cast<double>(v.lowerMiss) / v.tested : std::nan(""), "%.4f"),
                      num(v.tested ? static_cast<double>(v.upperMiss) / v.tested : std::nan(""), "%.4f"),
                      std::to_string(v.wrongAbove + v.wrongBelow), std::to_string(v.causedMiss)});
  }
}

inline Table logisticTable() {
  return {{"design", "truth", "noise", "U_50", "R", "supported", "bracket", "interval", "open", "coverage (SE)",
           "cov(all)", "median width"},
          {false, false, false, true, true, true, true, true, true, false, true, true},
          {}};
}
inline std::vector<std::string> logisticRow(const Cell& c) {
  const LogisticTally& t = c.logistic;
  return {designs()[c.design].key,
          truths()[c.truth].key,
          noiseName(c.noise),
          num(c.u50),
          std::to_string(t.replicates),
          num(t.rate(t.supported), "%.2f"),
          num(t.rate(t.bracket), "%.2f"),
          num(t.rate(t.interval), "%.2f"),
          num(t.rate(t.open), "%.2f"),
          t.supported ? num(t.coverage()) + " (" + num(t.coverageSe()) + ")" : "-",
          num(t.rate(t.covered)),
          num(median(t.widths), "%.3g")};
}

//! The noise-free table: per truth the U_L set, its interpolated point and the onset breakpoint of
//! every design, and the logistic's answer.
inline Table noiseFreeTable() {
  return {{"truth", "U_L", "design", "U_L set", "contains", "classes wrong / ambiguous", "interpolated",
           "onset breakpoint", "logistic"},
          {false, true, false, false, false, true, true, true, false},
          {}};
}
inline std::vector<std::string> noiseFreeRow(const NoiseFree& r) {
  std::string lg = "not supported";
  if (r.logisticSupported) {
    if (r.bracketLo && r.bracketHi) lg = "bracket " + setText(*r.bracketLo, *r.bracketHi);
    else lg = "estimate " + (r.u50Estimate ? num(*r.u50Estimate) : std::string("-"));
  }
  return {truths()[r.truth].key,
          num(r.ul),
          designs()[r.design].key,
          setText(r.lo, r.hi),
          r.contains() ? "yes" : "NO",
          std::to_string(r.misclassified) + " / " + std::to_string(r.ambiguous),
          r.interpolated ? num(*r.interpolated) : "-",
          r.breakpoint ? num(*r.breakpoint) : "-",
          lg};
}

inline std::string designList() {
  std::string s;
  for (const auto& d : designs()) {
    s += "- " + d.key + ": U = ";
    for (std::size_t j = 0; j < d.u.size(); ++j) {
      s += (j ? ", " : "") + num(d.u[j], "%g");
      if (d.seeds[j] != d.seeds.front() || d.key.rfind("adaptive", 0) == 0) s += " x" + std::to_string(d.seeds[j]);
    }
    bool same = std::all_of(d.seeds.begin(), d.seeds.end(), [&](int k) { return k == d.seeds.front(); });
    if (same && d.key.rfind("adaptive", 0) != 0) s += " m/s, " + std::to_string(d.seeds.front()) + " seeds";
    else s += " m/s";
    std::string ex;
    for (std::size_t j = 0; j < d.u.size(); ++j)
      if (int k = excludedCount(d.u[j], d.seeds[j]))
        ex += (ex.empty() ? "" : ", ") + std::to_string(k) + " of " + std::to_string(d.seeds[j]) + " at " +
              num(d.u[j], "%g");
    s += ex.empty() ? "; none excluded\n" : "; excluded " + ex + "\n";
  }
  return s;
}

}  // namespace lcal
