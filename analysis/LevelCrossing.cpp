#include "analysis/LevelCrossing.hpp"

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

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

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

json side(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

const char* levelClassName(LevelClass c) {
  switch (c) {
    case LevelClass::Above: return "above";
    case LevelClass::Below: return "below";
    case LevelClass::Ambiguous: return "ambiguous";
  }
  return "ambiguous";
}

double VarianceModel::var(double u) const { return std::exp(c0 + c1 * (u - u0)); }

bool LevelCrossing::closed() const { return std::isfinite(lo) && std::isfinite(hi); }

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

LevelCrossing levelCrossing(const std::vector<double>& u, const std::vector<double>& y, const LevelOptions& opt) {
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
    if (p.lower > c.log_level) p.cls = LevelClass::Above;
    else if (p.upper < c.log_level) p.cls = LevelClass::Below;
  }

  // The set by test inversion: above the highest velocity significantly above L, up to the lowest
  // velocity beyond it significantly below L.
  for (const auto& p : c.points)
    if (p.cls == LevelClass::Above) c.lo = p.u;
  for (const auto& p : c.points)
    if (p.cls == LevelClass::Below && p.u > c.lo) {
      c.hi = p.u;
      break;
    }
  for (const auto& p : c.points) {
    if (p.cls == LevelClass::Below && p.u < c.lo) {
      c.violations.push_back("U = " + num(p.u) + " m/s is significantly below the level although U = " + num(c.lo) +
                             " m/s above it is significantly above: the median is not monotone in U there (a second "
                             "crossing, or a level step); the set holds the highest crossing");
      c.notes.push_back(c.violations.back());
    }
    if (p.tested && p.cls == LevelClass::Ambiguous)
      c.notes.push_back("U = " + num(p.u) + " m/s: class ambiguous (its " + std::to_string(p.n) +
                        " realization" + (p.n == 1 ? "" : "s") + " put the median within its bound of the level)");
    if (!p.tested) c.notes.push_back("U = " + num(p.u) + " m/s: one realization and no variance model: not classified");
  }

  // The antitonic fit of the means (weights n / var), interpolated at log L inside a closed set.
  std::vector<double> means, weights;
  for (const auto& p : c.points) {
    means.push_back(p.mean);
    weights.push_back(p.tested && p.var > 0 ? p.n / p.var : static_cast<double>(p.n));
  }
  std::vector<double> fit = antitonic(means, weights);
  for (std::size_t j = 0; j < c.points.size(); ++j) c.points[j].fitted = fit[j];
  if (c.closed()) {
    for (std::size_t j = 1; j < c.points.size(); ++j) {
      const auto &a = c.points[j - 1], &b = c.points[j];
      if (a.fitted > c.log_level && b.fitted <= c.log_level) {
        double t = (a.fitted - c.log_level) / (a.fitted - b.fitted);
        c.interpolated = std::clamp(a.u + t * (b.u - a.u), c.lo, c.hi);
        break;
      }
    }
    if (!c.interpolated) c.interpolated = 0.5 * (c.lo + c.hi);  // the fit stays on one side: the set's middle
  }
  return c;
}

json toJson(const LevelCrossing& c) {
  json pts = json::array();
  for (const auto& p : c.points)
    pts.push_back({{"u", p.u},
                   {"n", p.n},
                   {"mean_log", p.mean},
                   {"sd_log", p.sd},
                   {"moderated_var", p.var},
                   {"df", p.df},
                   {"se", p.se},
                   {"lower", side(p.lower)},
                   {"upper", side(p.upper)},
                   {"fitted_log", p.fitted},
                   {"median", std::exp(p.mean)},
                   {"class", p.tested ? levelClassName(p.cls) : "untested"}});
  return {{"estimand", "U_L: the velocity at which the median over seeds of the order parameter crosses the level"},
          {"level", c.level},
          {"log_level", c.log_level},
          {"confidence", c.confidence},
          {"alpha_each", c.alpha_each},
          {"tested_velocities", c.tested},
          {"set", json::array({side(c.lo), side(c.hi)})},
          {"interpolated", c.interpolated ? json(*c.interpolated) : json(nullptr)},
          {"variance_model",
           {{"log_var", "c0 + c1 (U - u0)"},
            {"c0", c.variance.c0},
            {"c1", c.variance.c1},
            {"u0", c.variance.u0},
            {"prior_df", c.variance.prior_df},
            {"velocities", c.variance.velocities}}},
          {"points", pts},
          {"notes", c.notes}};
}

}  // namespace riser::analysis
