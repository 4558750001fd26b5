// U_50 (docs/ANALYSIS.md, "Critical velocity"): the Firth-penalised logistic fit, the separation
// check, and logisticCriticalVelocity with its profile penalised-likelihood interval.
#include "analysis/CriticalVelocity.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "analysis/UcDetail.hpp"

namespace riser::analysis {

using nlohmann::json;
using uc_detail::finiteOrNull;
using uc_detail::fmt;
using uc_detail::designNote;
using uc_detail::kInf;

namespace {

//! Penalised log-likelihood of logit P = b0 + b1 x with Firth's penalty 1/2 log det I(b0, b1) of the
//! full two-parameter model (also where b1 is held fixed: the test and the profile use it).
double penalisedLogLik(const std::vector<double>& x, const std::vector<int>& y, double b0, double b1) {
  double ll = 0, i00 = 0, i01 = 0, i11 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    double eta = b0 + b1 * x[i];
    // log P and log(1 - P) without overflow.
    double lp = eta >= 0 ? -std::log1p(std::exp(-eta)) : eta - std::log1p(std::exp(eta));
    double lq = eta >= 0 ? -eta - std::log1p(std::exp(-eta)) : -std::log1p(std::exp(eta));
    ll += y[i] ? lp : lq;
    double w = std::exp(lp + lq);
    i00 += w;
    i01 += w * x[i];
    i11 += w * x[i] * x[i];
  }
  double det = i00 * i11 - i01 * i01;
  if (!(det > 0)) return -kInf;
  return ll + 0.5 * std::log(det);
}

//! Maximum of a unimodal function on [lo, hi]: a scan of 48 points, then golden section around the best.
double maximise1d(const std::function<double(double)>& f, double lo, double hi, double* arg) {
  const int n = 48;
  double best = -kInf, bx = lo;
  for (int i = 0; i <= n; ++i) {
    double x = lo + (hi - lo) * i / n, v = f(x);
    if (v > best) {
      best = v;
      bx = x;
    }
  }
  double h = (hi - lo) / n, a = std::max(lo, bx - h), b = std::min(hi, bx + h);
  const double g = (std::sqrt(5.0) - 1) / 2;
  double c = b - g * (b - a), e = a + g * (b - a), fc = f(c), fe = f(e);
  for (int it = 0; it < 60 && b - a > 1e-10 * (1 + std::fabs(a)); ++it) {
    if (fc > fe) {
      b = e; e = c; fe = fc; c = b - g * (b - a); fc = f(c);
    } else {
      a = c; c = e; fc = fe; e = a + g * (b - a); fe = f(e);
    }
  }
  double m = (a + b) / 2, fm = f(m);
  if (fm > best) {
    best = fm;
    bx = m;
  }
  *arg = bx;
  return best;
}

// Standardised x = (U - u_mean) / sd keeps the search ranges in units of the design: the penalised
// likelihood ratio and U_1/2 do not depend on the units of U (Firth's penalty is invariant to
// linear reparametrisation up to a constant).
constexpr double kSlopeRange = 40.0;  // |b1| per standard deviation of U
constexpr double kInterceptRange = 40.0;

struct Standardised {
  std::vector<double> x;
  double mean = 0, sd = 1;
};
Standardised standardise(const std::vector<double>& u) {
  Standardised s;
  s.mean = gsl_stats_mean(u.data(), 1, u.size());
  s.sd = u.size() > 1 ? gsl_stats_sd_m(u.data(), 1, u.size(), s.mean) : 1.0;
  if (!(s.sd > 0)) s.sd = 1.0;
  for (double v : u) s.x.push_back((v - s.mean) / s.sd);
  return s;
}

//! max over b1 of the penalised log-likelihood with logit P = b1 (x - x50).
double profileAtCrossing(const std::vector<double>& x, const std::vector<int>& y, double x50) {
  double arg;
  return maximise1d([&](double b1) { return penalisedLogLik(x, y, -b1 * x50, b1); }, -kSlopeRange, kSlopeRange, &arg);
}

}  // namespace

LogisticFit fitLogistic(const std::vector<double>& u, const std::vector<int>& unstable) {
  LogisticFit l;
  l.n = u.size();
  for (int v : unstable) l.unstable += v ? 1 : 0;
  if (l.n < 2) {
    l.why = "fewer than 2 realizations";
    return l;
  }
  Standardised s = standardise(u);
  double spread = 0;
  for (double v : s.x) spread = std::max(spread, std::fabs(v));
  if (u.size() < 2 || spread == 0 || *std::min_element(u.begin(), u.end()) == *std::max_element(u.begin(), u.end())) {
    l.why = "a single velocity";
    return l;
  }
  const auto& x = s.x;
  // Newton iterations with Firth's modified score (Heinze and Schemper 2002, eq. 2), step halving
  // on the penalised log-likelihood.
  double b[2] = {0, 0}, pll = penalisedLogLik(x, unstable, 0, 0);
  for (int it = 0; it < 200; ++it) {
    double i00 = 0, i01 = 0, i11 = 0;
    std::vector<double> p(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      double eta = b[0] + b[1] * x[i];
      p[i] = 1.0 / (1.0 + std::exp(-eta));
      double w = p[i] * (1 - p[i]);
      i00 += w;
      i01 += w * x[i];
      i11 += w * x[i] * x[i];
    }
    double det = i00 * i11 - i01 * i01;
    if (!(det > 0)) break;
    double v00 = i11 / det, v01 = -i01 / det, v11 = i00 / det;
    double s0 = 0, s1 = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      double w = p[i] * (1 - p[i]);
      double hdiag = w * (v00 + 2 * v01 * x[i] + v11 * x[i] * x[i]);
      double r = unstable[i] - p[i] + hdiag * (0.5 - p[i]);
      s0 += r;
      s1 += r * x[i];
    }
    double st0 = v00 * s0 + v01 * s1, st1 = v01 * s0 + v11 * s1;
    double t = 1.0, n0 = 0, n1 = 0, npll = -kInf;
    bool accepted = false;
    for (int h = 0; h < 30; ++h, t /= 2) {
      n0 = b[0] + t * st0;
      n1 = b[1] + t * st1;
      npll = penalisedLogLik(x, unstable, n0, n1);
      if (npll >= pll - 1e-12) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    double change = std::fabs(n0 - b[0]) + std::fabs(n1 - b[1]);
    b[0] = n0;
    b[1] = n1;
    pll = npll;
    if (change < 1e-10) break;
  }
  if (!std::isfinite(pll) || !std::isfinite(b[0]) || !std::isfinite(b[1])) {
    l.why = "logistic fit did not converge";
    return l;
  }
  double arg;
  l.pll = pll;
  l.pll_slope0 = maximise1d([&](double b0) { return penalisedLogLik(x, unstable, b0, 0.0); }, -kInterceptRange,
                            kInterceptRange, &arg);
  l.u_mean = s.mean;
  l.b0 = b[0];
  l.b1 = b[1] / s.sd;  // per m/s
  l.u50 = b[1] != 0 ? s.mean - s.sd * b[0] / b[1] : std::numeric_limits<double>::quiet_NaN();
  l.lr_stat = std::max(0.0, 2 * (l.pll - l.pll_slope0));
  l.p_value = gsl_cdf_chisq_Q(l.lr_stat, 1.0);
  l.ok = true;
  return l;
}

Separation separation(const std::vector<double>& u, const std::vector<int>& unstable) {
  Separation s;
  std::map<double, std::pair<int, int>> by;  // U -> (unstable, stable)
  for (std::size_t i = 0; i < u.size(); ++i) (unstable[i] ? by[u[i]].first : by[u[i]].second)++;
  if (by.size() < 2) return s;
  // lo: largest U up to which all realizations are unstable; hi: smallest U from which all are stable.
  std::optional<double> lo, hi;
  for (auto& [uu, c] : by) {
    if (c.second > 0) break;
    lo = uu;
  }
  for (auto it = by.rbegin(); it != by.rend(); ++it) {
    if (it->second.first > 0) break;
    hi = it->first;
  }
  if (!lo || !hi) return s;
  // Separated when at most one velocity lies strictly between lo and hi (it then holds both kinds).
  int between = 0;
  for (auto& [uu, c] : by)
    if (uu > *lo && uu < *hi) ++between;
  if (between > 1) return s;
  s.separated = true;
  s.complete = between == 0;
  s.lo = *lo;
  s.hi = *hi;
  return s;
}

CriticalVelocity logisticCriticalVelocity(const std::vector<double>& u, const std::vector<int>& unstable,
                                          const std::vector<int>& stratum, const UcOptions& opt) {
  CriticalVelocity r;
  r.method = Estimator::Logistic;
  r.ci_method = "profile penalised likelihood";
  LogisticFit l = fitLogistic(u, unstable);
  Separation sep = separation(u, unstable);
  r.fit = {{"ok", l.ok},
           {"n", l.n},
           {"unstable", l.unstable},
           {"b0", l.b0},
           {"b1", l.b1},
           {"u_mean", l.u_mean},
           {"u50", finiteOrNull(l.u50)},
           {"penalised_loglik", finiteOrNull(l.pll)},
           {"penalised_loglik_slope0", finiteOrNull(l.pll_slope0)},
           {"lr_stat", l.lr_stat},
           {"p_value", l.p_value},
           {"separated", sep.separated},
           {"complete_separation", sep.complete}};
  if (l.n > 0 && l.unstable == 0) {
    r.decision = "no transition in the sampled range: all " + std::to_string(l.n) + " realizations are stable";
    return r;
  }
  if (l.n > 0 && l.unstable == l.n) {
    r.decision = "no transition in the sampled range: all " + std::to_string(l.n) + " realizations are unstable";
    return r;
  }
  if (!l.ok) {
    r.decision = "no transition can be assessed: " + l.why;
    return r;
  }
  if (!(l.b1 < 0)) {
    r.decision = "no transition supported: the probability of instability does not decrease with U";
    return r;
  }
  if (!(l.p_value < opt.significance)) {
    r.decision = "no transition supported: P(unstable) does not depend significantly on U (penalised LR = " +
                 fmt("%.3g", l.lr_stat) + ", p = " + fmt("%.3g", l.p_value) + ")";
    return r;
  }
  if (sep.separated) {
    r.supported = true;
    r.bracket_lo = sep.lo;
    r.bracket_hi = sep.hi;
    r.ci_method = "bracket";
    r.decision = std::string(sep.complete ? "complete" : "quasi-complete") +
                 " separation (penalised LR = " + fmt("%.3g", l.lr_stat) + ", p = " + fmt("%.2g", l.p_value) +
                 "): every realization is unstable up to U = " + fmt("%g", sep.lo) +
                 " and stable from U = " + fmt("%g", sep.hi) +
                 "; the grid brackets U_50 there and gives no point estimate";
    r.validity = "a bracket is as wide as the grid gap; sample inside it to narrow it";
    return r;
  }
  const double umin = *std::min_element(u.begin(), u.end()), umax = *std::max_element(u.begin(), u.end());
  // Profile penalised likelihood of U_1/2 on a grid over the range and a margin of one range each side.
  Standardised s = standardise(u);
  const double q = gsl_cdf_chisq_Pinv(opt.confidence, 1.0) / 2;
  const double x50 = (l.u50 - s.mean) / s.sd;
  const double xmin = (umin - s.mean) / s.sd, xmax = (umax - s.mean) / s.sd, span = xmax - xmin;
  double lo = kInf, hi = -kInf;
  const int grid = 200;
  bool openLo = false, openHi = false;
  for (int i = 0; i <= grid; ++i) {
    double xc = xmin - span + 3 * span * i / grid;
    if (l.pll - profileAtCrossing(s.x, unstable, xc) <= q) {
      lo = std::min(lo, xc);
      hi = std::max(hi, xc);
      if (i == 0) openLo = true;
      if (i == grid) openHi = true;
    }
  }
  lo = std::min(lo, x50);
  hi = std::max(hi, x50);
  // Refine each end by bisection between the last point inside and the first outside.
  auto inside = [&](double xc) { return l.pll - profileAtCrossing(s.x, unstable, xc) <= q; };
  auto refine = [&](double in, double out) {
    for (int it = 0; it < 30; ++it) {
      double m = (in + out) / 2;
      (inside(m) ? in : out) = m;
    }
    return in;
  };
  const double step = 3 * span / grid;
  if (!openLo) lo = refine(lo, lo - step);
  if (!openHi) hi = refine(hi, hi + step);
  if (l.u50 < umin || l.u50 > umax) {
    r.decision = "no transition supported inside the sampled range: the fitted 1/2 crossing U = " + fmt("%.4g", l.u50) +
                 " lies outside [" + fmt("%g", umin) + ", " + fmt("%g", umax) + "]";
    return r;
  }
  r.supported = true;
  r.estimate = l.u50;
  if (!openLo) r.ci_lo = s.mean + s.sd * lo;
  if (!openHi) r.ci_hi = s.mean + s.sd * hi;
  r.decision = "transition supported: P(unstable) falls with U (penalised LR = " + fmt("%.3g", l.lr_stat) +
               ", p = " + fmt("%.2g", l.p_value) + ") and crosses 1/2 inside the sampled range";
  if (r.ci_lo && *r.ci_lo < umin) r.decision += "; the interval extends below the sampled range";
  if (r.ci_hi && *r.ci_hi > umax) r.decision += "; the interval extends above the sampled range";
  r.validity = designNote(stratum, "logistic", 4);
  return r;
}

}  // namespace riser::analysis
