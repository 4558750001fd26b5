#pragma once
// Calibration of the level crossing U_L and the logistic U_50 (analysis/CriticalVelocity.hpp) on
// the synthetic truths the onset fit was built from (history: the onset's interval they calibrated
// no longer exists; the calibration against truths the methods were not built from is
// level_calibration_common.hpp). Shared by test_calibration.cpp (fast, default suite) and
// test_calibration_full.cpp (>= 400 replicates per cell, ctest label `slow`). Header only:
// tests/CMakeLists.txt builds every tests/<layer>/*.cpp into its own executable.
//
// Model of one realization's order parameter (the relative excess RMS) at velocity U:
//   mu(U)     = 0.15 exp(0.1 (7 - U)) exp(k (U_c - U)_+),  k = 3 per m/s     (kinked truths)
//   mu(U)     = 0.15 exp(0.3 (7 - U))                                          (smooth truth)
//   log y     = log mu(U) + sd_log(U) eps,  eps ~ N(0, 1)
//   sd_log(U) = 0.05 + 0.25 / (1 + exp(2 (U - U_s)))   (U_s = U_c; 5.5 for the smooth truth)
// so the spread grows sixfold toward instability (heteroscedastic): the heavier of the two noise
// sizes of level_calibration_common.hpp. The median of y is mu(U) and the noise log-symmetric, so
// U_L (mu = 0.6) and U_50 (P(y > 0.6) = 1/2) are the same velocity, logisticTruth().
#include <gsl/gsl_cdf.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/Stats.hpp"

namespace cal {

using riser::analysis::CriticalVelocity;
using riser::analysis::Rng;
using riser::analysis::UcOptions;

inline constexpr double kThreshold = 0.6;  // the default unstable.threshold (rms_excess_relative)
inline constexpr double kJump = 3.0;       // k: log-slope of the jump below U_c [1/(m/s)]

struct Truth {
  std::string name;
  bool kink = true;      // false: the smooth log-linear truth, no transition
  double uc = 5.5;       // kinked truths: the true U_c
  bool inRange = true;   // false: no transition inside the sampled range
};

inline const std::vector<Truth>& truths() {
  static const std::vector<Truth> t = {{"Uc=5.5", true, 5.5, true},
                                       {"Uc=4.6", true, 4.6, true},
                                       {"Uc=3.5", true, 3.5, false},
                                       {"smooth", false, 0.0, false}};
  return t;
}

inline double muTruth(const Truth& t, double u) {
  if (!t.kink) return 0.15 * std::exp(0.3 * (7.0 - u));
  return 0.15 * std::exp(0.1 * (7.0 - u)) * std::exp(kJump * std::max(t.uc - u, 0.0));
}
inline double sdLog(const Truth& t, double u) {
  double centre = t.kink ? t.uc : 5.5;
  return 0.05 + 0.25 / (1.0 + std::exp(2.0 * (u - centre)));
}
//! P(y > threshold) at U under the noise model.
inline double probUnstable(const Truth& t, double u, double threshold = kThreshold) {
  return gsl_cdf_ugaussian_Q((std::log(threshold) - std::log(muTruth(t, u))) / sdLog(t, u));
}
//! The U at which P(y > threshold) = 1/2 (bisection: P falls with U), the logistic method's truth.
inline double logisticTruth(const Truth& t, double threshold = kThreshold) {
  double lo = -20.0, hi = 30.0;
  for (int it = 0; it < 200; ++it) {
    double m = 0.5 * (lo + hi);
    (probUnstable(t, m, threshold) > 0.5 ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

struct Design {
  std::string name;
  std::vector<double> u;
};
inline const std::vector<Design>& designs() {
  static const std::vector<Design> d = {
      {"coarse", {4, 5, 6, 7, 8, 10}},
      {"dense", {4.5, 4.75, 5.0, 5.25, 5.5, 5.75, 6.0, 6.25, 6.5, 7, 8, 10}}};
  return d;
}

struct Data {
  std::vector<double> u, y;
  std::vector<int> unstable, stratum;
};
inline Data simulate(const Design& d, int seeds, const Truth& t, const Rng& rng) {
  Data x;
  for (std::size_t j = 0; j < d.u.size(); ++j)
    for (int s = 0; s < seeds; ++s) {
      double u = d.u[j];
      double y = muTruth(t, u) * std::exp(rng.gaussian(sdLog(t, u)));
      x.u.push_back(u);
      x.y.push_back(y);
      x.unstable.push_back(y > kThreshold ? 1 : 0);
      x.stratum.push_back(static_cast<int>(j));
    }
  return x;
}

//! Tallies of one method over the replicates of one cell.
struct Tally {
  int replicates = 0, supported = 0, interval = 0, bracket = 0, open = 0, covered = 0;
  int finite = 0;
  double widthSum = 0.0;
  void add(const CriticalVelocity& r, std::optional<double> truth) {
    ++replicates;
    if (!r.supported) return;
    ++supported;
    if (r.bracket_lo && r.bracket_hi) ++bracket;
    else ++interval;
    if (!r.bracket_lo && (!r.ci_lo || !r.ci_hi)) ++open;
    if (!r.bracket_lo && r.ci_lo && r.ci_hi) {
      ++finite;
      widthSum += *r.ci_hi - *r.ci_lo;
    }
    auto range = r.range();
    if (truth && range && range->lo <= *truth && *truth <= range->hi) ++covered;
  }
  double rate(int k) const { return replicates ? static_cast<double>(k) / replicates : 0.0; }
  //! Coverage among the replicates that report a range (interval or bracket), and its binomial SE.
  double coverage() const { return supported ? static_cast<double>(covered) / supported : std::nan(""); }
  double coverageSe() const {
    double c = coverage();
    return supported ? std::sqrt(c * (1 - c) / supported) : std::nan("");
  }
  double meanWidth() const { return finite ? widthSum / finite : std::nan(""); }
};

struct Cell {
  std::string method, design, truth;
  int seeds = 0;
  std::optional<double> target;  // the value an interval should cover (nullopt: smooth truth)
  bool transitionInRange = true;
  Tally tally;
};

struct CellPair {
  Cell level, logistic;
};

inline std::uint64_t cellSeed(std::size_t design, int seeds, std::size_t truth, int rep) {
  return 1000003ULL * (1 + design) + 10007ULL * static_cast<std::uint64_t>(seeds) + 101ULL * (1 + truth) +
         7919ULL * 7919ULL * static_cast<std::uint64_t>(rep);
}

//! R replicates of one (design, seeds, truth): both methods on the same simulated data.
inline CellPair runCell(std::size_t di, int seeds, std::size_t ti, int replicates) {
  const Design& d = designs()[di];
  const Truth& t = truths()[ti];
  CellPair c;
  const double target = logisticTruth(t);
  c.level = {"level", d.name, t.name, seeds, std::optional<double>(target), t.inRange, {}};
  c.logistic = {"logistic", d.name, t.name, seeds, std::optional<double>(target), t.inRange, {}};
  const UcOptions opt;
  for (int rep = 0; rep < replicates; ++rep) {
    Rng rng(cellSeed(di, seeds, ti, rep));
    Data x = simulate(d, seeds, t, rng);
    c.level.tally.add(riser::analysis::levelCriticalVelocity(x.u, x.y, x.stratum, opt), c.level.target);
    c.logistic.tally.add(riser::analysis::logisticCriticalVelocity(x.u, x.unstable, x.stratum, opt),
                         c.logistic.target);
  }
  return c;
}

//! 0.05 + 2 sqrt(0.05 0.95 / R): the most "supported" a no-transition truth may give.
inline double falsePositiveBound(int replicates, double level = 0.05) {
  return level + 2.0 * std::sqrt(level * (1 - level) / replicates);
}

inline std::string num(double v, const char* f = "%.3f") {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

struct Column {
  const char* title;
  int width;
  bool right;  // right-aligned (numbers)
};
inline const std::vector<Column>& columns() {
  static const std::vector<Column> c = {{"method", 8, false},   {"design", 6, false},       {"seeds", 5, true},
                                        {"truth", 6, false},    {"target", 6, true},        {"R", 4, true},
                                        {"supported", 9, true}, {"interval", 8, true},      {"bracket", 7, true},
                                        {"open", 5, true},      {"coverage (SE)", 13, false}, {"cov(all)", 8, true},
                                        {"width", 6, true},     {"FP", 5, true}};
  return c;
}
inline std::string tableLine(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (std::size_t i = 0; i < columns().size(); ++i) {
    const Column& c = columns()[i];
    const std::string v = i < cells.size() ? cells[i] : std::string();
    const std::size_t pad = v.size() < static_cast<std::size_t>(c.width) ? c.width - v.size() : 0;
    out.push_back(' ');
    if (c.right) out.append(pad, ' ');
    out.append(v);
    if (!c.right) out.append(pad, ' ');
    out.append(" |");
  }
  out.push_back('\n');
  return out;
}
//! Markdown header and alignment lines: every line of the table starts with "| " and has fixed widths.
inline std::string tableHeader() {
  std::vector<std::string> titles;
  std::string sep = "|";
  for (const auto& c : columns()) {
    titles.push_back(c.title);
    sep.append(c.right ? " " : " :");
    sep.append(static_cast<std::size_t>(c.width - 1), '-');
    sep.append(c.right ? ": |" : " |");
  }
  return tableLine(titles) + sep + "\n";
}

inline std::string tableRow(const Cell& c) {
  const Tally& t = c.tally;
  std::string cov = "-";
  if (c.target && t.supported) cov = num(t.coverage()) + " (" + num(t.coverageSe()) + ")";
  return tableLine({c.method, c.design, std::to_string(c.seeds), c.truth, c.target ? num(*c.target, "%.3f") : "-",
                    std::to_string(t.replicates), num(t.rate(t.supported)), num(t.rate(t.interval)),
                    c.method == "logistic" ? num(t.rate(t.bracket)) : "-", num(t.rate(t.open), "%.2f"), cov,
                    c.target ? num(t.rate(t.covered)) : "-", num(t.meanWidth()),
                    c.transitionInRange || c.method != "logistic" ? "-" : num(t.rate(t.supported))});
}

inline std::string tableLegend() {
  return "R replicates; supported / interval / bracket / open: shares of R (level: a set located, closed or with an "
         "open side; open: a range with an unbounded side); coverage: share of the supported replicates whose set, "
         "interval or bracket holds the target, with its binomial SE; cov(all): the same share of all R; width: mean "
         "width of the finite ranges [m/s]; FP: the logistic's \"supported\" rate where the truth crosses below the "
         "sampled range. Target: U_L = U_50, where the median of y is 0.6 (= where P(y > 0.6) = 1/2).\n";
}

}  // namespace cal
