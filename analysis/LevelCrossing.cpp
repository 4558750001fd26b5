#include "analysis/LevelCrossing.hpp"

#include "analysis/ReportFormat.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_sf_psi.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace riser::analysis {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Exact data (noise-free tests, identical seeds) have sample variance 0; the log-variance model
// needs a finite value. 1e-30 on the log scale of y is far below any real scatter (1e-4 and up).
constexpr double kTinyVar = 1e-30;


//! The inverse of the trigamma function (Smyth 2004's Newton iteration, as limma's trigammaInverse).
double trigammaInverse(double y) {
  if (y > 1e7) return 1.0 / std::sqrt(y);
  if (y < 1e-6) return 1.0 / y;
  double x = 0.5 + 1.0 / y;
  for (int it = 0; it < 50; ++it) {
    double tri = gsl_sf_psi_1(x);
    double dif = tri * (1.0 - tri / y) / gsl_sf_psi_n(2, x);
    x += dif;
    if (-dif / x < 1e-8) break;
  }
  return x;
}


}  // namespace

const char* levelClassName(LevelClass c) {
  switch (c) {
    case LevelClass::Above: return "above";
    case LevelClass::Below: return "below";
    case LevelClass::Ambiguous: return "ambiguous";
  }
  return "ambiguous";
}

const char* outcomeName(Outcome o) {
  switch (o) {
    case Outcome::Developed: return "developed";
    case Outcome::Dense: return "dense";
    case Outcome::Unresolved: return "unresolved";
    case Outcome::Failed: return "failed";
  }
  return "failed";
}

std::optional<Outcome> outcomeFromString(const std::string& name) {
  for (Outcome o : {Outcome::Developed, Outcome::Dense, Outcome::Unresolved, Outcome::Failed})
    if (name == outcomeName(o)) return o;
  return std::nullopt;
}

const char* levelRuleName(LevelRule r) {
  switch (r) {
    case LevelRule::None: return "none";
    case LevelRule::Sign: return "sign";
    case LevelRule::Magnitude: return "magnitude";
  }
  return "none";
}

double signTestP(std::size_t k, std::size_t n) {
  if (k == 0) return 1.0;
  if (k > n) return 0.0;
  return gsl_cdf_binomial_Q(static_cast<unsigned>(k - 1), 0.5, static_cast<unsigned>(n));
}

std::size_t signTestMinRuns(double alpha) {
  std::size_t n = 1;
  while (std::pow(0.5, static_cast<double>(n)) > alpha && n < 64) ++n;
  return n;
}

double VarianceModel::var(double u) const { return std::exp(c0 + c1 * (u - u0)); }

bool LevelCrossing::closed() const { return std::isfinite(lo) && std::isfinite(hi); }
bool LevelCrossing::magnitudeClosed() const { return std::isfinite(mag_lo) && std::isfinite(mag_hi); }
bool LevelCrossing::unresolvedMatter() const {
  auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
  return !(same(lo_if_above, lo) && same(hi_if_above, hi) && same(lo_if_below, lo) && same(hi_if_below, hi));
}

std::vector<double> antitonic(const std::vector<double>& x, const std::vector<double>& w) {
  // Pool adjacent violators of a non-increasing sequence: blocks of (weighted mean, weight, size).
  struct Block {
    double mean, weight;
    std::size_t size;
  };
  std::vector<Block> b;
  for (std::size_t i = 0; i < x.size(); ++i) {
    b.push_back({x[i], w[i], 1});
    while (b.size() > 1 && b[b.size() - 2].mean < b.back().mean) {
      Block top = b.back();
      b.pop_back();
      Block& prev = b.back();
      double wt = prev.weight + top.weight;
      prev.mean = wt > 0 ? (prev.mean * prev.weight + top.mean * top.weight) / wt : 0.5 * (prev.mean + top.mean);
      prev.weight = wt;
      prev.size += top.size;
    }
  }
  std::vector<double> out;
  for (const auto& blk : b) out.insert(out.end(), blk.size, blk.mean);
  return out;
}

VarianceModel varianceModel(const std::vector<double>& u, const std::vector<double>& s2, const std::vector<double>& df,
                            bool excessTested) {
  // Bias-corrected log sample variances (E log s^2 = log sigma^2 + psi(nu/2) - log(nu/2), with
  // sampling variance trigamma(nu/2)) regressed on U, weighted by the inverse of that sampling
  // variance; linear from 3 velocities with a variance, a constant below that.
  std::vector<double> xu, e, w, nu;
  for (std::size_t j = 0; j < u.size(); ++j) {
    xu.push_back(u[j]);
    e.push_back(std::log(std::max(s2[j], kTinyVar)) - (gsl_sf_psi(df[j] / 2) - std::log(df[j] / 2)));
    w.push_back(1.0 / gsl_sf_psi_1(df[j] / 2));
    nu.push_back(df[j]);
  }
  VarianceModel vm;
  vm.velocities = xu.size();
  if (!xu.empty()) {
    double sw = 0, su = 0;
    for (std::size_t i = 0; i < xu.size(); ++i) sw += w[i], su += w[i] * xu[i];
    vm.u0 = su / sw;
    std::size_t params = 1;
    if (xu.size() >= 3) {
      std::vector<double> xc(xu.size());
      for (std::size_t i = 0; i < xu.size(); ++i) xc[i] = xu[i] - vm.u0;
      double c00, c01, c11, chisq;
      gsl_fit_wlinear(xc.data(), 1, w.data(), 1, e.data(), 1, xc.size(), &vm.c0, &vm.c1, &c00, &c01, &c11, &chisq);
      params = 2;
    } else {
      double se = 0;
      for (std::size_t i = 0; i < xu.size(); ++i) se += w[i] * e[i];
      vm.c0 = se / sw;
    }
    // Prior degrees of freedom (Smyth 2004): the residual spread of the log variances beyond what
    // their chi^2 sampling explains, 2 x trigammaInverse of that excess; none in excess: the trend
    // is as good as the data can tell. Capped by the degrees of freedom the trend itself rests on
    // (the pooled sum, less one per slope): a trend fitted to four 2-seed velocities is not worth
    // more than the 3 degrees of freedom it was fitted from.
    double dfSum = 0, triMean = 0, rss = 0;
    for (std::size_t i = 0; i < xu.size(); ++i) {
      double r = e[i] - (vm.c0 + vm.c1 * (xu[i] - vm.u0));
      rss += r * r;
      dfSum += nu[i];
      triMean += gsl_sf_psi_1(nu[i] / 2) / xu.size();
    }
    const double cap = std::max(0.0, dfSum - static_cast<double>(params - 1));
    double d0 = cap;
    if (xu.size() > params) {
      double excess = rss / static_cast<double>(xu.size() - params) - triMean;
      // Tested: the excess less two of its standard errors, the part that is not sampling noise
      // (the log of a chi^2 with few degrees of freedom is heavy-tailed: its 4th cumulant is the
      // pentagamma psi_3(nu/2)). Continuous: just beyond the noise the prior df fall from the cap
      // smoothly instead of jumping to Smyth's estimate of the whole excess.
      if (excessTested && excess > 0) {
        double m4 = 0;
        for (std::size_t i = 0; i < xu.size(); ++i) {
          const double t1 = gsl_sf_psi_1(nu[i] / 2);
          m4 += (2 * t1 * t1 + gsl_sf_psi_n(3, nu[i] / 2)) / xu.size();
        }
        excess -= 2 * std::sqrt(m4 / static_cast<double>(xu.size() - params));
      }
      if (excess > 0) d0 = std::min(cap, 2.0 * trigammaInverse(excess));
    }
    vm.prior_df = d0;
  }
  return vm;
}

std::vector<LevelPoint> logPoints(const std::vector<double>& u, const std::vector<double>& y, double floor) {
  std::map<double, std::vector<double>> by;
  for (std::size_t i = 0; i < u.size() && i < y.size(); ++i)
    if (std::isfinite(u[i]) && std::isfinite(y[i])) by[u[i]].push_back(std::log(std::max(y[i], floor)));
  std::vector<LevelPoint> points;
  for (auto& [uu, z] : by) {
    LevelPoint p;
    p.u = uu;
    p.n = z.size();
    p.mean = gsl_stats_mean(z.data(), 1, z.size());
    p.var = z.size() > 1 ? gsl_stats_variance(z.data(), 1, z.size()) : 0.0;
    p.sd = std::sqrt(p.var);
    points.push_back(p);
  }
  return points;
}

namespace {

//! The magnitude set of the developed realizations (u, y): today's estimator for log-symmetric
//! seeds, its classes in mag_cls and its set in [mag_lo, mag_hi].
LevelCrossing magnitudeCrossing(const std::vector<double>& u, const std::vector<double>& y, const LevelOptions& opt) {
  LevelCrossing c;
  c.level = opt.level;
  c.log_level = std::log(opt.level);
  c.confidence = opt.confidence;
  c.points = logPoints(u, y, opt.floor);
  std::vector<double> s2;  // the own sample variances, before var is moderated below
  for (const auto& p : c.points) s2.push_back(p.var);
  if (c.points.empty()) return c;

  // The variance model: fitted here from the velocities' own sample variances, unless one fitted
  // elsewhere is given (pooled over a nested design's input samples).
  {
    std::vector<double> xu, v, nu;
    for (std::size_t j = 0; j < c.points.size(); ++j) {
      if (c.points[j].n < 2) continue;
      xu.push_back(c.points[j].u);
      v.push_back(s2[j]);
      nu.push_back(c.points[j].n - 1.0);
    }
    c.variance = opt.variance ? *opt.variance : varianceModel(xu, v, nu);
  }
  const VarianceModel& vm = c.variance;

  // Moderated variances and the one-sided bounds at alpha / k.
  for (auto& p : c.points) {
    double own = p.n > 1 ? p.n - 1.0 : 0.0;
    double ownVar = p.sd * p.sd;
    p.df = own + (vm.velocities ? vm.prior_df : 0.0);
    p.tested = p.df > 0;
    if (!p.tested) continue;
    double prior = vm.velocities ? vm.var(p.u) : 0.0;
    double pd = vm.velocities ? vm.prior_df : 0.0;
    p.var = (own * ownVar + pd * prior) / (own + pd);
    p.se = std::sqrt(p.var / static_cast<double>(p.n));
    ++c.tested;
  }
  c.alpha_each = c.tested ? (1.0 - opt.confidence) / static_cast<double>(c.tested) : 0.0;
  for (auto& p : c.points) {
    if (!p.tested) {
      p.lower = -kInf, p.upper = kInf;
      continue;
    }
    double q = gsl_cdf_tdist_Qinv(c.alpha_each, p.df);
    p.lower = p.mean - q * p.se;
    p.upper = p.mean + q * p.se;
    if (p.lower > c.log_level) p.mag_cls = LevelClass::Above;
    else if (p.upper < c.log_level) p.mag_cls = LevelClass::Below;
  }

  // The set by test inversion: above the highest velocity significantly above L, up to the lowest
  // velocity beyond it significantly below L.
  for (const auto& p : c.points)
    if (p.mag_cls == LevelClass::Above) c.mag_lo = p.u;
  for (const auto& p : c.points)
    if (p.mag_cls == LevelClass::Below && p.u > c.mag_lo) {
      c.mag_hi = p.u;
      break;
    }
  // The antitonic fit of the means (weights n / var).
  std::vector<double> means, weights;
  for (const auto& p : c.points) {
    means.push_back(p.mean);
    weights.push_back(p.tested && p.var > 0 ? p.n / p.var : static_cast<double>(p.n));
  }
  std::vector<double> fit = antitonic(means, weights);
  for (std::size_t j = 0; j < c.points.size(); ++j) c.points[j].fitted = fit[j];
  return c;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

//! The two fixed sequences on counts with `extraAbove` / `extraBelow` added per velocity (the
//! unresolved realizations counted on one side); records classes and sides when `record`.
struct Sequences {
  double lo = -kInf, hi = kInf;
  SetSide lo_side, hi_side;
};
Sequences sequences(LevelCrossing& c, const std::vector<std::size_t>& extraAbove, const std::vector<std::size_t>& extraBelow,
                    std::size_t minSeeds, bool record) {
  Sequences s;
  const double logL = c.log_level;
  auto counts = [&](std::size_t j, std::size_t& a, std::size_t& b) {
    a = c.points[j].above + extraAbove[j];
    b = c.points[j].below + extraBelow[j];
  };
  // The magnitude test at one velocity at each sequence's level: the moderated t bound of the mean
  // of log y (only where its assumption was checked: magnitude_allowed).
  // (Extra counts are unresolved runs, and a velocity with any is never magnitude_allowed.)
  auto magnitude = [&](const LevelPoint& p, bool above) {
    if (!p.magnitude_allowed) return false;
    const double q = gsl_cdf_tdist_Qinv(c.alpha_side, p.df);
    return above ? p.mean - q * p.se > logL : p.mean + q * p.se < logL;
  };
  const std::size_t signMin = signTestMinRuns(c.alpha_side);
  auto run = [&](bool up) {
    SetSide side;
    std::string stop;
    const std::size_t n = c.points.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t j = up ? k : n - 1 - k;
      LevelPoint& p = c.points[j];
      std::size_t a, b;
      counts(j, a, b);
      // Tested only where a rejection is possible: enough counted runs for the sign test to reach
      // alpha / 2, or the magnitude test's seeds. A velocity that cannot reject is skipped rather
      // than ending the sequence (its seeds are independent of the others', so the first tested
      // velocity past U_L still errs with probability at most alpha / 2); a lone seed never decides.
      const bool signCan = a + b >= std::max(minSeeds, signMin);
      const bool magCan = p.n >= std::max<std::size_t>(minSeeds, 2) && p.dense == 0 && p.unresolved == 0;
      if (!signCan && !magCan) continue;
      const double pv = up ? signTestP(a, a + b) : signTestP(b, a + b);
      const bool sign = pv <= c.alpha_side, mag = !sign && magnitude(p, up);
      if (!sign && !mag) {
        if (record) p.sequence_tested = true;
        stop = "stopped at U = " + num(p.u) + " m/s (" + std::to_string(up ? a : b) + " of " + std::to_string(a + b) +
               (up ? " above" : " below") + " L, sign-test p = " + pValueText(pv) +
               (p.magnitude_allowed ? "; the magnitude test does not reject either" : "") + ")";
        break;
      }
      side.u = p.u;
      if (record) p.sequence_tested = true;
      side.rule = sign ? LevelRule::Sign : LevelRule::Magnitude;
      side.text = sign ? "sign test at " + num(p.u) + " m/s: " + std::to_string(up ? a : b) + " of " +
                             std::to_string(a + b) + (up ? " above" : " below") + " L (p = " + pValueText(pv) + ")"
                       : "magnitude test at " + num(p.u) + " m/s: its " + std::to_string(p.n) +
                             " developed seeds all " + (up ? "above" : "below") + " L, the median's bound at " +
                             num(c.alpha_side) + " clears L (valid for log-symmetric scatter)";
      if (record) {
        p.cls = up ? LevelClass::Above : LevelClass::Below;
        p.rule = side.rule;
      }
    }
    if (std::isnan(side.u)) {
      side.text = std::string(up ? "open below" : "open above") + ": the sequence " +
                  (up ? "up from the lowest" : "down from the highest") + " velocity " +
                  (stop.empty() ? "found no velocity with enough counted realizations to reject (" + std::to_string(std::max(minSeeds, signMin)) +
                                      " for the sign test, or " + std::to_string(std::max<std::size_t>(minSeeds, 2)) +
                                      " developed ones for the magnitude test)"
                                : stop);
    } else if (!stop.empty()) {
      side.text += "; then " + stop;
    }
    return side;
  };
  s.lo_side = run(true);
  s.hi_side = run(false);
  if (!std::isnan(s.lo_side.u)) s.lo = s.lo_side.u;
  if (!std::isnan(s.hi_side.u)) s.hi = s.hi_side.u;
  return s;
}

}  // namespace

LevelCrossing levelCrossing(const std::vector<double>& u, const std::vector<double>& y, const LevelOptions& opt) {
  return levelCrossing(u, y, std::vector<Outcome>(u.size(), Outcome::Developed), opt);
}

LevelCrossing levelCrossing(const std::vector<double>& u, const std::vector<double>& y,
                            const std::vector<Outcome>& outcome, const LevelOptions& opt) {
  const double logL = std::log(opt.level);
  // Per velocity: the developed realizations for the magnitude set, the counts for the headline.
  struct Tally {
    std::size_t above = 0, below = 0, dense = 0, unresolved = 0;
    std::vector<double> logs;  // counted: developed log max(y, floor); dense at max(log y, just above log L)
  };
  std::map<double, Tally> by;
  std::vector<double> du, dy;
  for (std::size_t i = 0; i < u.size() && i < y.size(); ++i) {
    if (!std::isfinite(u[i])) continue;
    const Outcome o = i < outcome.size() ? outcome[i] : Outcome::Developed;
    if (o == Outcome::Failed) continue;
    if (o == Outcome::Developed && !std::isfinite(y[i])) continue;  // no order parameter: nothing to count
    Tally& t = by[u[i]];
    switch (o) {
      case Outcome::Developed:
        du.push_back(u[i]), dy.push_back(y[i]);
        (y[i] > opt.level ? t.above : t.below)++;
        t.logs.push_back(std::log(std::max(y[i], opt.floor)));
        break;
      case Outcome::Dense: {
        ++t.dense, ++t.above;
        // Above L whatever its window measured: for the median, at its own y when that is above L.
        const double z = std::isfinite(y[i]) && y[i] > opt.level ? std::log(y[i]) : logL + 1e-9;
        t.logs.push_back(z);
        break;
      }
      case Outcome::Unresolved: ++t.unresolved; break;
      case Outcome::Failed: break;
    }
  }
  LevelCrossing m = magnitudeCrossing(du, dy, opt);
  LevelCrossing c = m;
  c.points.clear();
  for (auto& [uu, t] : by) {
    LevelPoint p;
    auto it = std::find_if(m.points.begin(), m.points.end(), [&](const LevelPoint& q) { return q.u == uu; });
    if (it != m.points.end()) p = *it;
    p.u = uu;
    p.lower = it != m.points.end() ? p.lower : -kInf;
    p.upper = it != m.points.end() ? p.upper : kInf;
    p.above = t.above, p.below = t.below, p.dense = t.dense, p.unresolved = t.unresolved;
    p.p_above = signTestP(p.above, p.counted());
    p.p_below = signTestP(p.below, p.counted());
    if (!t.logs.empty()) p.median_log = median(t.logs);
    p.magnitude_allowed = p.tested && p.n >= std::max<std::size_t>(opt.magnitude_min_seeds, 2) && p.dense == 0 &&
                          p.unresolved == 0 && (p.above == 0 || p.below == 0);
    c.dense += p.dense, c.unresolved += p.unresolved;
    c.points.push_back(p);
  }
  c.alpha_side = (1.0 - opt.confidence) / 2.0;
  c.magnitude_min_seeds = std::max<std::size_t>(opt.magnitude_min_seeds, 1);
  c.interpolated.reset();
  c.notes.clear();
  c.violations.clear();
  c.lo = -kInf, c.hi = kInf;
  if (c.points.empty()) return c;

  const std::size_t k = c.points.size();
  const std::vector<std::size_t> none(k, 0);
  std::vector<std::size_t> unres(k);
  for (std::size_t j = 0; j < k; ++j) unres[j] = c.points[j].unresolved;
  Sequences s = sequences(c, none, none, c.magnitude_min_seeds, true);
  c.lo = s.lo, c.hi = s.hi, c.lo_side = s.lo_side, c.hi_side = s.hi_side;
  if (c.lo >= c.hi) {
    c.violations.push_back("the sequence up from the lowest velocity reached U = " + num(c.lo) +
                           " m/s, the sequence down from the highest U = " + num(c.hi) +
                           " m/s: the median is not monotone in U there, or one test erred; the set is their hull");
    c.notes.push_back(c.violations.back());
    std::swap(c.lo, c.hi);
  }
  Sequences sa = sequences(c, unres, none, c.magnitude_min_seeds, false);
  Sequences sb = sequences(c, none, unres, c.magnitude_min_seeds, false);
  c.lo_if_above = std::min(sa.lo, sa.hi), c.hi_if_above = std::max(sa.lo, sa.hi);
  c.lo_if_below = std::min(sb.lo, sb.hi), c.hi_if_below = std::max(sb.lo, sb.hi);
  if (c.unresolved) {
    std::string where;
    for (const auto& p : c.points)
      if (p.unresolved) where += (where.empty() ? "" : ", ") + std::to_string(p.unresolved) + " at " + num(p.u);
    c.notes.push_back(std::to_string(c.unresolved) + " unresolved realization" + (c.unresolved == 1 ? "" : "s") +
                      " (" + where + " m/s) not counted: " +
                      (c.unresolvedMatter() ? "counted above L the set would be " + rangeText(c.lo_if_above, c.hi_if_above) +
                                                  ", below L " + rangeText(c.lo_if_below, c.hi_if_below)
                                            : std::string("counted on either side they leave the set as it is")));
  }

  // The point: the antitonic fit of the per-velocity medians (weights: counted realizations).
  std::vector<std::size_t> idx;
  std::vector<double> med, w;
  for (std::size_t j = 0; j < k; ++j)
    if (c.points[j].counted()) idx.push_back(j), med.push_back(c.points[j].median_log), w.push_back(c.points[j].counted());
  std::vector<double> fit = antitonic(med, w);
  for (std::size_t i = 0; i < idx.size(); ++i) c.points[idx[i]].median_fitted = fit[i];
  auto at = [&](double za, double zb, double ua, double ub) { return ua + (za - logL) / (za - zb) * (ub - ua); };
  for (std::size_t i = 1; i < idx.size(); ++i)
    if (fit[i - 1] > logL && fit[i] <= logL) {
      c.interpolated = at(fit[i - 1], fit[i], c.points[idx[i - 1]].u, c.points[idx[i]].u);
      break;
    }
  if (c.interpolated) c.outside_set = *c.interpolated < c.lo || *c.interpolated > c.hi;
  // The raw medians' crossings, first to last (more than one: not monotone in U).
  std::vector<double> crossings;
  for (std::size_t i = 1; i < idx.size(); ++i) {
    const bool a = med[i - 1] > logL, b = med[i] > logL;
    if (a != b) crossings.push_back(at(med[i - 1], med[i], c.points[idx[i - 1]].u, c.points[idx[i]].u));
  }
  if (!crossings.empty()) c.crossing_first = crossings.front(), c.crossing_last = crossings.back();
  if (crossings.size() > 1)
    c.notes.push_back("the per-velocity medians cross the level " + std::to_string(crossings.size()) +
                      " times, first at " + num(crossings.front()) + " and last at " + num(crossings.back()) +
                      " m/s: not monotone in U on this design");
  for (const auto& p : c.points)
    if (p.sequence_tested && p.cls == LevelClass::Ambiguous && p.u > c.lo && p.u < c.hi)
      c.notes.push_back("U = " + num(p.u) + " m/s: " + std::to_string(p.above) + " of " + std::to_string(p.counted()) +
                        " above L, inside the set");
  return c;
}

}  // namespace riser::analysis
