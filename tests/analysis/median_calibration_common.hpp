#pragma once
// Calibration of U_L's headline set (analysis/LevelCrossing.hpp: exact sign tests in two fixed
// sequences, the magnitude test only where checked) against truths it was not built from, beside
// the magnitude set (the log-mean method U_L used before, which keeps only developed runs) on the
// same simulated tables. Shared by test_median_calibration.cpp (default suite: every cell, R = 400)
// and test_median_calibration_full.cpp (label `slow`: R = 2000, the Markdown of
// docs/results/calibration.md). Header only.
//
// The estimand is the same on every truth and design: U_L where P(y > L | U) = 1/2 (the median of
// one realization's order parameter crosses L), found by bisection of each truth's own P.
//
// Truths: the distribution of one realization's outcome at U.
//   mixture      : a dense branch (log y ~ N(log 1.25, 0.10)) with probability q(U) = 1 / (1 +
//                  exp((U - 5.2) / 0.12)), else the dilute branch (log y ~ N(log b(U), 0.06), b the
//                  stable baseline 0.14 + 0.32 exp(-0.75 (U - 5.5)), itself crossing L near 5.02):
//                  bimodal seeds straddling L, the log-mean's crossing is not the median's.
//   slow-mixture : the same branches, q's scale 0.30 m/s (a slow transition, mixed over 1 m/s).
//   mixture-dense: the mixture, and a dense-branch run ends not developed (still accumulating or
//                  choking at its end: Outcome::Dense, its y not used) with probability 0.6 (the
//                  committed studies: 3 of 4 at 5.1 m/s in adaptive_threshold, 4 of 6 at 4.75 in
//                  fig4), and any run ends unresolved with probability 0.05 whatever its branch.
//   t3           : log y = log m(U) + 0.08 t_3, m the saturating curve with its step at 5.18: heavy
//                  tails, symmetric (the median is m).
//   edge-mixture : the mixture with its logistic centred at 5.222 m/s, so that P(y > L) = 0.45 at the
//                  design point 5.25 just past U_L: two seeds there are both dense one time in five,
//                  the case a magnitude test on few seeds gets wrong (it sizes magnitude_min_seeds).
//   real-dense   : log y = log m(U) + sd_real(U) N(0, 1) (the fig4-sized noise of
//                  level_calibration_common.hpp) on the saturating curve, and runs with y > 1 end
//                  Dense with probability 0.6: the magnitude set's exclusion at the committed rate.
// Designs: the committed ones (the demo, fig4 as run, the adaptive study's 2-seed run and its 6-seed rerun), one with lone
// seeds beside U*, one with two seeds at 5.25 between 6-seed velocities, and a 0.1 m/s grid 4.9-5.7
// plus 6 and 7 m/s at 6, 20, 50 and 60 seeds.
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/LevelCrossing.hpp"
#include "analysis/Stats.hpp"
#include "core/util/Hash.hpp"

namespace mcal {

using riser::analysis::CriticalVelocity;
using riser::analysis::LevelCrossing;
using riser::analysis::LevelRule;
using riser::analysis::Outcome;
using riser::analysis::Rng;
using riser::analysis::UcOptions;

inline constexpr double kLevel = 0.6;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr std::uint64_t kSeedBase = 20261222ULL;

// ---------------------------------------------------------------------------------------------
// Truths

inline double baseline(double u) { return 0.14 + 0.32 * std::exp(-0.75 * (u - 5.5)); }
inline double saturating(double u, double u0) {
  const double s = 1.0 / (1.0 + std::exp((u - u0) / 0.06));
  return std::exp((1.0 - s) * std::log(baseline(u)) + s * std::log(1.38));
}
inline double realSd(double u, double ul) {
  const double w = u < ul ? 0.45 : 0.52, d = (u - ul) / w;
  return 0.01 + 0.056 * std::exp(-d * d);
}

struct Draw {
  double y = 0;
  Outcome outcome = Outcome::Developed;
};

struct Truth {
  std::string key, formula;
  std::function<double(double)> probAbove;                  //!< P(y > L | U) of one realization
  std::function<Draw(double, const Rng&, double)> draw;    //!< one realization at U (ul: the truth's U_L)
};

inline double t3(const Rng& rng) {
  const double z = rng.gaussian(1.0);
  double c = 0;
  for (int i = 0; i < 3; ++i) {
    const double g = rng.gaussian(1.0);
    c += g * g;
  }
  return z / std::sqrt(c / 3.0);
}

inline double mixtureP(double u, double centre, double scale) {
  const double q = 1.0 / (1.0 + std::exp((u - centre) / scale));
  const double lL = std::log(kLevel);
  return q * gsl_cdf_ugaussian_P((std::log(1.25) - lL) / 0.10) +
         (1 - q) * gsl_cdf_ugaussian_P((std::log(baseline(u)) - lL) / 0.06);
}
inline Draw mixtureDraw(double u, const Rng& rng, double centre, double scale, double denseUndeveloped,
                        double unresolved) {
  const double q = 1.0 / (1.0 + std::exp((u - centre) / scale));
  const bool dense = rng.uniform() < q;
  Draw d;
  d.y = dense ? 1.25 * std::exp(rng.gaussian(0.10)) : baseline(u) * std::exp(rng.gaussian(0.06));
  if (dense && rng.uniform() < denseUndeveloped) d.outcome = Outcome::Dense;
  if (rng.uniform() < unresolved) d.outcome = Outcome::Unresolved;
  return d;
}

inline const std::vector<Truth>& truths() {
  static const std::vector<Truth> t = {
      {"mixture", "dense branch 1.25 with P logistic (centre 5.2, scale 0.12), dilute baseline branch",
       [](double u) { return mixtureP(u, 5.2, 0.12); },
       [](double u, const Rng& r, double) { return mixtureDraw(u, r, 5.2, 0.12, 0.0, 0.0); }},
      {"slow-mixture", "the mixture with the logistic's scale 0.30 m/s",
       [](double u) { return mixtureP(u, 5.2, 0.30); },
       [](double u, const Rng& r, double) { return mixtureDraw(u, r, 5.2, 0.30, 0.0, 0.0); }},
      {"mixture-dense", "the mixture; dense-branch runs end not developed w.p. 0.6, any run unresolved w.p. 0.05",
       [](double u) { return mixtureP(u, 5.2, 0.12); },
       [](double u, const Rng& r, double) { return mixtureDraw(u, r, 5.2, 0.12, 0.6, 0.05); }},
      {"edge-mixture", "the mixture centred at 5.222: P(y > L) = 0.45 at 5.25 m/s, just past U_L",
       [](double u) { return mixtureP(u, 5.222, 0.12); },
       [](double u, const Rng& r, double) { return mixtureDraw(u, r, 5.222, 0.12, 0.0, 0.0); }},
      {"t3", "log y = log m(U) + 0.08 t_3, m saturating with its step at 5.18",
       [](double u) {
         return gsl_cdf_tdist_P((std::log(saturating(u, 5.18)) - std::log(kLevel)) / 0.08, 3.0);
       },
       [](double u, const Rng& r, double) { return Draw{saturating(u, 5.18) * std::exp(0.08 * t3(r))}; }},
      {"real-dense", "fig4-sized log-normal noise on the saturating curve (step 5.11); y > 1 ends dense w.p. 0.6",
       [](double u) {
         // U_L of the curve itself is where m = L: the noise is log-symmetric, so P = 1/2 there.
         double lo = 3, hi = 12;
         for (int i = 0; i < 100; ++i) ((saturating(0.5 * (lo + hi), 5.11) > kLevel) ? lo : hi) = 0.5 * (lo + hi);
         return gsl_cdf_ugaussian_P((std::log(saturating(u, 5.11)) - std::log(kLevel)) / realSd(u, 0.5 * (lo + hi)));
       },
       [](double u, const Rng& r, double ul) {
         Draw d{saturating(u, 5.11) * std::exp(r.gaussian(realSd(u, ul)))};
         if (d.y > 1.0 && r.uniform() < 0.6) d.outcome = Outcome::Dense;
         return d;
       }},
  };
  return t;
}

//! U_L: P(y > L | U) = 1/2 by bisection on [3, 12] (P non-increasing for these truths).
inline double target(const Truth& t) {
  double lo = 3.0, hi = 12.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (t.probAbove(mid) > 0.5 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// ---------------------------------------------------------------------------------------------
// Designs

struct Design {
  std::string key;
  std::vector<double> u;
  std::vector<int> seeds;
};
inline Design uniform(std::string key, std::vector<double> u, int seeds) {
  std::vector<int> s(u.size(), seeds);
  return {std::move(key), std::move(u), std::move(s)};
}
inline std::vector<double> grid01() { return {4.9, 5.0, 5.1, 5.2, 5.3, 5.4, 5.5, 5.6, 5.7, 6.0, 7.0}; }
inline const std::vector<Design>& designs() {
  static const std::vector<Design> d = {
      uniform("demo 4x2", {5, 5.5, 6, 7}, 2),
      // fig4 as run, its lowest velocities included: 4, 4.5 and 4.75 m/s choke in the real study.
      uniform("fig4 13x6", {4.0, 4.5, 4.75, 5, 5.25, 5.5, 5.75, 6, 6.25, 6.5, 7, 8, 10}, 6),
      {"adaptive 2-seed run",
       {4.5, 4.9, 5.1, 5.15, 5.2, 5.25, 5.3, 5.35, 5.4, 5.45, 5.65, 6.0, 7.5, 9.0},
       {2, 2, 4, 6, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2}},
      {"lone beside U*", {4.8, 5.0, 5.4, 5.6, 6.0, 7.0}, {6, 1, 1, 6, 6, 6}},
      {"two beside U*", {4.75, 5.0, 5.25, 5.5, 6.0}, {6, 6, 2, 6, 6}},
      uniform("0.1 grid x6", grid01(), 6),
      uniform("0.1 grid x20", grid01(), 20),
      uniform("0.1 grid x50", grid01(), 50),
      uniform("0.1 grid x60", grid01(), 60),
      // The adaptive study as rerun with its 6-seed spec and continuation (docs/results/adaptive_threshold);
      // last, so that the cells above keep their draws.
      uniform("adaptive 6-seed run", {4.5, 5.1, 5.15, 5.25, 5.4, 5.65, 6.75, 9.0}, 6),
  };
  return d;
}

struct Data {
  std::vector<double> u, y;
  std::vector<int> stratum;
  std::vector<Outcome> outcome;
};
inline Data simulate(const Design& d, const Truth& t, double ul, const Rng& rng) {
  Data x;
  for (std::size_t j = 0; j < d.u.size(); ++j)
    for (int s = 0; s < d.seeds[j]; ++s) {
      Draw dr = t.draw(d.u[j], rng, ul);
      x.u.push_back(d.u[j]);
      x.y.push_back(dr.outcome == Outcome::Dense ? std::nan("") : dr.y);
      x.stratum.push_back(static_cast<int>(j));
      x.outcome.push_back(dr.outcome);
    }
  return x;
}

inline std::uint64_t replicateSeed(std::size_t design, std::size_t truth, int rep) {
  std::uint64_t h = riser::splitmix64(kSeedBase);
  h = riser::splitmix64(h ^ (1000 + design));
  h = riser::splitmix64(h ^ (2000 + truth));
  return riser::splitmix64(h ^ (1000000ULL + static_cast<std::uint64_t>(rep)));
}

// ---------------------------------------------------------------------------------------------
// Tallies

struct SetTally {
  int replicates = 0, covered = 0, closed = 0;
  double widthSum = 0;
  void add(double lo, double hi, double ul) {
    ++replicates;
    covered += (lo <= ul && ul <= hi) ? 1 : 0;
    if (std::isfinite(lo) && std::isfinite(hi)) ++closed, widthSum += hi - lo;
  }
  double coverage() const { return replicates ? static_cast<double>(covered) / replicates : std::nan(""); }
  double se() const {
    const double p = coverage();
    return std::sqrt(p * (1 - p) / replicates);
  }
  double closedShare() const { return replicates ? static_cast<double>(closed) / replicates : std::nan(""); }
  double meanWidth() const { return closed ? widthSum / closed : std::nan(""); }
};

struct Cell {
  std::size_t design = 0, truth = 0;
  double ul = 0;
  SetTally headline, magnitude;
  int magnitudeSides = 0;  //!< replicates with a side of the headline closed by the magnitude test
  int pointOutside = 0, pointCount = 0;
  double pointAbsErr = 0;
};

inline Cell runCell(std::size_t di, std::size_t ti, int replicates, std::size_t minSeeds = UcOptions{}.magnitude_min_seeds) {
  const Design& d = designs()[di];
  const Truth& t = truths()[ti];
  Cell c;
  c.design = di, c.truth = ti, c.ul = target(t);
  UcOptions opt;
  opt.magnitude_min_seeds = minSeeds;
  for (int rep = 0; rep < replicates; ++rep) {
    Rng rng(replicateSeed(di, ti, rep));
    Data x = simulate(d, t, c.ul, rng);
    CriticalVelocity r = riser::analysis::levelCriticalVelocity(x.u, x.y, x.stratum, opt, x.outcome);
    const LevelCrossing& lc = *r.crossing;
    c.headline.add(lc.lo, lc.hi, c.ul);
    c.magnitude.add(lc.mag_lo, lc.mag_hi, c.ul);
    if (lc.lo_side.rule == LevelRule::Magnitude || lc.hi_side.rule == LevelRule::Magnitude) ++c.magnitudeSides;
    if (lc.interpolated) {
      ++c.pointCount;
      c.pointOutside += lc.outside_set ? 1 : 0;
      c.pointAbsErr += std::fabs(*lc.interpolated - c.ul);
    }
  }
  return c;
}

//! coverage >= 0.95 - 2 SE (the SE at the measured coverage).
inline double bound(const SetTally& t) { return 0.95 - 2.0 * t.se(); }

inline std::string num(double v, const char* f = "%.3f") {
  if (std::isnan(v)) return "-";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

inline std::string tableHead() {
  return "| design | truth | U_L | R | coverage (SE) | closed | mean width | magnitude sides | point MAE | "
         "point outside set | magnitude set: coverage (SE) | closed | mean width |\n"
         "|---|---|---:|---:|---|---:|---:|---:|---:|---:|---|---:|---:|\n";
}
inline std::string tableRow(const Cell& c) {
  const auto& h = c.headline;
  const auto& m = c.magnitude;
  return "| " + designs()[c.design].key + " | " + truths()[c.truth].key + " | " + num(c.ul) + " | " +
         std::to_string(h.replicates) + " | " + num(h.coverage()) + " (" + num(h.se()) + ") | " +
         num(h.closedShare(), "%.2f") + " | " + num(h.meanWidth(), "%.3g") + " | " +
         num(static_cast<double>(c.magnitudeSides) / h.replicates, "%.2f") + " | " +
         num(c.pointCount ? c.pointAbsErr / c.pointCount : std::nan(""), "%.3f") + " | " +
         num(c.pointCount ? static_cast<double>(c.pointOutside) / c.pointCount : std::nan(""), "%.2f") + " | " +
         num(m.coverage()) + " (" + num(m.se()) + ") | " + num(m.closedShare(), "%.2f") + " | " +
         num(m.meanWidth(), "%.3g") + " |\n";
}

}  // namespace mcal
