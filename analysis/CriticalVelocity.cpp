#include "analysis/CriticalVelocity.hpp"

#include "analysis/LevelCrossing.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_sf_psi.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>

namespace riser::analysis {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
json optNum(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }
json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::vector<std::vector<std::size_t>> strataMembers(const std::vector<int>& stratum) {
  std::map<int, std::vector<std::size_t>> m;
  for (std::size_t i = 0; i < stratum.size(); ++i) m[stratum[i]].push_back(i);
  std::vector<std::vector<std::size_t>> out;
  for (auto& [k, v] : m) out.push_back(v);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Onset fit.

//! The onset column's contribution at one breakpoint: with the weighted straight line fitted, the
//! three-column fit's SSE is the line's minus the squared projection of the line's residuals on the
//! onset column made orthogonal to the line's columns (an exact identity of least squares). d <= 0
//! (the order parameter would fall toward low U) is held at d = 0: SSE of the line.
struct Profiler {
  const PointMeans& p;
  std::vector<double> w, x, r;  // weights, U - u_mean, residuals of the weighted line
  double sw = 0, swx = 0, swxx = 0;
  explicit Profiler(const PointMeans& pm, double uMean, double a, double b) : p(pm) {
    const std::size_t k = p.u.size();
    w.resize(k);
    x.resize(k);
    r.resize(k);
    for (std::size_t j = 0; j < k; ++j) {
      w[j] = p.weight(j);
      x[j] = p.u[j] - uMean;
      r[j] = p.mean[j] - (a + b * x[j]);
      sw += w[j];
      swx += w[j] * x[j];
      swxx += w[j] * x[j] * x[j];
    }
  }
  //! The SSE reduction at breakpoint uc (>= 0), and the onset slope d.
  double reduction(double uc, double* dOut) const {
    const std::size_t k = p.u.size();
    double sh = 0, shx = 0;
    std::vector<double> h(k);
    for (std::size_t j = 0; j < k; ++j) {
      h[j] = std::max(uc - p.u[j], 0.0);
      sh += w[j] * h[j];
      shx += w[j] * h[j] * x[j];
    }
    // Weighted projection of h on span{1, x}: solve the 2x2 Gram system.
    double det = sw * swxx - swx * swx;
    double c0 = (swxx * sh - swx * shx) / det, c1 = (sw * shx - swx * sh) / det;
    double hh = 0, hr = 0;
    for (std::size_t j = 0; j < k; ++j) {
      double hp = h[j] - c0 - c1 * x[j];
      hh += w[j] * hp * hp;
      hr += w[j] * hp * r[j];
    }
    // A column (numerically) inside span{1, x}: U_c at or beyond an end of the range.
    if (!(hh > 1e-12 * std::max(1.0, sh * sh / sw))) {
      *dOut = 0;
      return 0.0;
    }
    double d = hr / hh;
    *dOut = d;
    return d > 0 ? hr * hr / hh : 0.0;
  }
};

constexpr int kProfileGrid = 240;

}  // namespace

PointMeans pointMeans(const std::vector<double>& u, const std::vector<double>& z, double prior_df) {
  std::map<double, std::vector<double>> by;
  for (std::size_t i = 0; i < u.size(); ++i) by[u[i]].push_back(z[i]);
  PointMeans p;
  double ss = 0, df = 0;
  std::vector<double> s2;
  for (auto& [uu, v] : by) {
    p.u.push_back(uu);
    p.n.push_back(static_cast<double>(v.size()));
    p.mean.push_back(gsl_stats_mean(v.data(), 1, v.size()));
    double var = v.size() > 1 ? gsl_stats_variance(v.data(), 1, v.size()) : 0.0;
    s2.push_back(var);
    if (v.size() > 1) {
      ss += var * (v.size() - 1.0);
      df += v.size() - 1.0;
    }
  }
  p.pooled_df = df;
  p.pooled_var = df > 0 ? ss / df : 0.0;
  // The prior each velocity's variance is shrunk toward: a local (Gaussian-kernel) average of the
  // neighbouring velocities' log variances, bandwidth a tenth of the sampled range, each corrected
  // for the bias of the log of a chi^2 variate (E log s^2 = log sigma^2 + psi(nu/2) - log(nu/2)) and
  // weighted by its degrees of freedom (Smyth's moderated variances with a trend, as limma-trend).
  // The spread of replicated runs grows sharply toward instability: shrinking toward one pooled
  // value over-weights the noisy unstable side and undercovers (docs/results/calibration.md).
  std::vector<double> prior(p.u.size(), p.pooled_var);
  {
    std::vector<double> xu, ly, wv;
    for (std::size_t j = 0; j < p.u.size(); ++j) {
      double nu = p.n[j] - 1.0;
      if (nu < 1 || !(s2[j] > 0)) continue;
      xu.push_back(p.u[j]);
      ly.push_back(std::log(s2[j]) - (gsl_sf_psi(nu / 2) - std::log(nu / 2)));
      wv.push_back(nu);
    }
    const double h = 0.1 * (p.u.back() - p.u.front());
    if (!xu.empty() && h > 0)
      for (std::size_t j = 0; j < p.u.size(); ++j) {
        double sw = 0, sl = 0;
        for (std::size_t i = 0; i < xu.size(); ++i) {
          double d = (xu[i] - p.u[j]) / h, w = wv[i] * std::exp(-0.5 * d * d);
          sw += w;
          sl += w * ly[i];
        }
        if (sw > 0) prior[j] = std::exp(sl / sw);
      }
  }
  // Moderated variances: each point's own (n_j - 1) degrees of freedom plus prior_df of the trend,
  // so a 2-seed point's variance is not estimated from one degree of freedom alone.
  // A floor of 1e-6 of the pooled variance (and an absolute 1e-12) keeps exact data finite.
  const double tiny = std::max(1e-12, 1e-6 * p.pooled_var);
  for (std::size_t j = 0; j < p.u.size(); ++j) {
    double own = p.n[j] - 1.0;
    double v = (own + prior_df) > 0 ? (own * s2[j] + prior_df * prior[j]) / (own + prior_df) : prior[j];
    p.var.push_back(std::max(v, tiny));
  }
  return p;
}

namespace {
OnsetFit fitOnsetWith(const PointMeans& p, std::size_t n);
}  // namespace

OnsetFit fitOnset(const std::vector<double>& u, const std::vector<double>& z, double prior_df) {
  PointMeans p = pointMeans(u, z, prior_df);
  OnsetFit f = fitOnsetWith(p, u.size());
  const double k = static_cast<double>(p.u.size());
  // The model is an idealisation: a smooth, convex rise is not piecewise log-linear, and with the
  // sampling variances alone as weights the most precise velocities (the homogeneous side, where
  // seeds agree to 0.1 %) would place the breakpoint wherever they first leave a straight line. A
  // between-velocity discrepancy variance tau^2 (random-effects meta-regression; the Paule-Mandel
  // estimator: the weighted SSE of the fit equals its degrees of freedom) is added to every mean's
  // variance. It is 0 when the model fits within the sampling noise.
  if (!f.ok || k <= 4 || !(f.sse > k - 4)) return f;
  auto excess = [&](double t2) {
    PointMeans q = p;
    q.tau2 = t2;
    OnsetFit g = fitOnsetWith(q, u.size());
    return g.ok ? g.sse - (k - 4) : 0.0;
  };
  // Q(tau^2) falls monotonically: bracket from the spread of the means, then bisect on the log
  // scale to 0.5 % (the weights, not tau^2 itself, are what matters).
  double hi = std::max(gsl_stats_variance(p.mean.data(), 1, p.mean.size()), 1e-12);
  for (int it = 0; it < 60 && excess(hi) > 0; ++it) hi *= 4;
  double lo = hi * 1e-6;
  if (excess(lo) <= 0) {
    hi = lo;
  } else {
    for (int it = 0; it < 40 && hi > 1.005 * lo; ++it) {
      double m = std::sqrt(lo * hi);
      (excess(m) > 0 ? lo : hi) = m;
    }
  }
  p.tau2 = hi;
  OnsetFit g = fitOnsetWith(p, u.size());
  g.tau2 = p.tau2;
  return g;
}

namespace {
OnsetFit fitOnsetWith(const PointMeans& p, std::size_t n) {
  OnsetFit f;
  f.n = n;
  f.tau2 = p.tau2;
  f.distinct = p.u.size();
  if (f.distinct < 4) {
    f.why = "fewer than 4 distinct velocities (" + std::to_string(f.distinct) + ")";
    return f;
  }
  if (p.pooled_df < 1) {
    f.why = "no velocity with two or more realizations: the spread cannot be estimated";
    return f;
  }
  const std::size_t k = p.u.size();
  f.u_mean = gsl_stats_mean(p.u.data(), 1, k);
  std::vector<double> x(k), w(k);
  for (std::size_t j = 0; j < k; ++j) {
    x[j] = p.u[j] - f.u_mean;
    w[j] = p.weight(j);
  }
  double c0, c1, cov00, cov01, cov11, chisq;
  if (gsl_fit_wlinear(x.data(), 1, w.data(), 1, p.mean.data(), 1, k, &c0, &c1, &cov00, &cov01, &cov11, &chisq) !=
      GSL_SUCCESS) {
    f.why = "the weighted straight line could not be fitted";
    return f;
  }
  f.null_a = c0;
  f.null_b = c1;
  f.sse_null = chisq;
  Profiler prof(p, f.u_mean, c0, c1);
  const double lo = p.u.front(), hi = p.u.back();
  double best = -1, bestUc = lo, bestD = 0;
  for (int i = 0; i <= kProfileGrid; ++i) {
    double uc = lo + (hi - lo) * i / kProfileGrid, d = 0;
    double red = prof.reduction(uc, &d);
    f.grid.push_back(uc);
    f.profile.push_back(chisq - red);
    if (red > best) {
      best = red;
      bestUc = uc;
      bestD = d;
    }
  }
  // Golden-section refinement between the neighbours of the best grid point.
  {
    double h = (hi - lo) / kProfileGrid, a = std::max(lo, bestUc - h), b = std::min(hi, bestUc + h);
    const double g = (std::sqrt(5.0) - 1) / 2;
    auto red = [&](double uc) {
      double d;
      return prof.reduction(uc, &d);
    };
    double c = b - g * (b - a), e = a + g * (b - a), fc = red(c), fe = red(e);
    for (int it = 0; it < 40; ++it) {
      if (fc > fe) {
        b = e;
        e = c;
        fe = fc;
        c = b - g * (b - a);
        fc = red(c);
      } else {
        a = c;
        c = e;
        fc = fe;
        e = a + g * (b - a);
        fe = red(e);
      }
    }
    double m = (a + b) / 2, dm = 0, rm = prof.reduction(m, &dm);
    if (rm > best) {
      best = rm;
      bestUc = m;
      bestD = dm;
    }
  }
  f.uc = bestUc;
  f.sse = chisq - std::max(best, 0.0);
  // The three coefficients at the breakpoint, by gsl_multifit_wlinear (d = 0: the line).
  if (bestD > 0 && best > 0) {
    gsl_matrix* X = gsl_matrix_alloc(k, 3);
    gsl_vector *yv = gsl_vector_alloc(k), *wv = gsl_vector_alloc(k), *cv = gsl_vector_alloc(3);
    gsl_matrix* cov = gsl_matrix_alloc(3, 3);
    for (std::size_t j = 0; j < k; ++j) {
      gsl_matrix_set(X, j, 0, 1.0);
      gsl_matrix_set(X, j, 1, x[j]);
      gsl_matrix_set(X, j, 2, std::max(f.uc - p.u[j], 0.0));
      gsl_vector_set(yv, j, p.mean[j]);
      gsl_vector_set(wv, j, w[j]);
    }
    gsl_multifit_linear_workspace* ws = gsl_multifit_linear_alloc(k, 3);
    double chi = 0;
    int st = gsl_multifit_wlinear(X, wv, yv, cv, cov, &chi, ws);
    if (st == GSL_SUCCESS) {
      f.a = gsl_vector_get(cv, 0);
      f.b = gsl_vector_get(cv, 1);
      f.d = gsl_vector_get(cv, 2);
    }
    gsl_multifit_linear_free(ws);
    gsl_matrix_free(X);
    gsl_matrix_free(cov);
    gsl_vector_free(yv);
    gsl_vector_free(wv);
    gsl_vector_free(cv);
    if (st != GSL_SUCCESS) {
      f.why = "the onset model could not be fitted at the best breakpoint";
      return f;
    }
  } else {
    f.a = c0;
    f.b = c1;
    f.d = 0;
  }
  f.ok = true;
  return f;
}
}  // namespace

double onsetSseAt(const std::vector<double>& u, const std::vector<double>& z, double prior_df, double uc,
                  double tau2) {
  PointMeans p = pointMeans(u, z, prior_df);
  p.tau2 = tau2;
  const std::size_t k = p.u.size();
  if (k < 3) return kInf;
  double um = gsl_stats_mean(p.u.data(), 1, k);
  std::vector<double> x(k), w(k);
  for (std::size_t j = 0; j < k; ++j) {
    x[j] = p.u[j] - um;
    w[j] = p.weight(j);
  }
  double c0, c1, cov00, cov01, cov11, chisq;
  if (gsl_fit_wlinear(x.data(), 1, w.data(), 1, p.mean.data(), 1, k, &c0, &c1, &cov00, &cov01, &cov11, &chisq) !=
      GSL_SUCCESS)
    return kInf;
  Profiler prof(p, um, c0, c1);
  double d;
  return chisq - prof.reduction(uc, &d);
}

// ---------------------------------------------------------------------------------------------
// Firth logistic regression.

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

json CriticalVelocity::toJson() const {
  json j = {{"method", method},
            {"supported", supported},
            {"decision", decision},
            {"estimate", optNum(estimate)},
            {"ci", (ci_lo || ci_hi || (supported && !bracket_lo)) ? json::array({optNum(ci_lo), optNum(ci_hi)})
                                                                : json(nullptr)},
            {"ci_method", ci_method},
            {"bracket", bracket_lo ? json::array({optNum(bracket_lo), optNum(bracket_hi)}) : json(nullptr)},
            {"breakpoint", optNum(breakpoint)},
            {"validity", validity},
            {"fit", fit}};
  return j;
}

json CriticalVelocity::brief() const {
  json j = {{"method", method}, {"supported", supported}, {"estimate", optNum(estimate)}, {"breakpoint", optNum(breakpoint)}};
  auto rg = range();
  j["range"] = rg ? json::array({finiteOrNull(rg->lo), finiteOrNull(rg->hi)}) : json(nullptr);
  j["range_kind"] = method == "level" && supported ? "set" : bracket_lo ? "bracket" : (supported ? "ci" : "none");
  return j;
}

std::optional<Interval> CriticalVelocity::range() const {
  if (!supported) return std::nullopt;
  if (bracket_lo && bracket_hi) return Interval{*bracket_lo, *bracket_hi};
  return Interval{ci_lo ? *ci_lo : -kInf, ci_hi ? *ci_hi : kInf};
}

namespace {

//! What the coverage of a method's range rests on, for this design's seeds per velocity;
//! `validated` the fewest seeds per velocity of the calibrated designs.
std::string designNote(const std::vector<int>& stratum, const char* method, double validated) {
  auto strata = strataMembers(stratum);
  std::vector<double> sizes;
  for (const auto& s : strata) sizes.push_back(static_cast<double>(s.size()));
  if (sizes.empty()) return "";
  std::sort(sizes.begin(), sizes.end());
  const double median = gsl_stats_median_from_sorted_data(sizes.data(), 1, sizes.size());
  const std::string counts = "a median of " + fmt("%g", median) + " seeds per velocity (fewest " + fmt("%g", sizes.front()) +
                             ")";
  if (median < validated)
    return std::string(method) + ": " + counts +
           "; the range's coverage was validated from " + fmt("%g", validated) + " seeds per velocity up (docs/results/calibration.md): read "
           "it as indicative";
  return std::string(method) + ": " + counts + "; coverage measured for such designs in docs/results/calibration.md";
}

}  // namespace

CriticalVelocity onsetCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& /*stratum*/, const UcOptions& opt) {
  // Descriptive only: the breakpoint of a broken-stick fit on this design. Its noise-free limit is
  // where secants of the sampled means meet, which moves with the sampled velocities (on 4
  // velocities the 4-parameter model passes through the means), and its curvature test rejects on
  // smooth convex truths without a kink (docs/results/calibration.md). It claims nothing.
  CriticalVelocity r;
  r.method = "onset";
  r.ci_method = "none (descriptive)";
  std::vector<double> z(y.size());
  std::size_t clamped = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    clamped += y[i] < opt.floor ? 1 : 0;
    z[i] = std::log(std::max(y[i], opt.floor));
  }
  OnsetFit f = fitOnset(u, z, opt.prior_df);
  const long residualDf = static_cast<long>(f.distinct) - 4;
  r.fit = {{"ok", f.ok},
           {"model", "log y = a + b (U - u_mean) + d (U_c - U)_+, d >= 0"},
           {"n", f.n},
           {"distinct_u", f.distinct},
           {"residual_df", residualDf},
           {"u_mean", f.u_mean},
           {"a", f.a},
           {"b", f.b},
           {"d", f.d},
           {"uc", f.uc},
           {"sse", f.sse},
           {"null_a", f.null_a},
           {"null_b", f.null_b},
           {"sse_null", f.sse_null},
           {"tau2", f.tau2},
           {"floor", opt.floor},
           {"clamped_at_floor", clamped}};
  if (!f.ok) {
    r.decision = "no broken-stick fit: " + f.why;
    return r;
  }
  r.breakpoint = f.uc;
  r.decision = "descriptive: the breakpoint of a broken-stick fit on this design is U = " + fmt("%.4g", f.uc) + " m/s (" +
               std::to_string(f.distinct) + " velocities, residual df " + std::to_string(residualDf) + ", tau^2 " +
               fmt("%.3g", f.tau2) + ")" +
               (residualDf < 2 ? "; with fewer than 2 residual df the fit interpolates the means"
                               : "; it moves with the sampled velocities and is not an estimate of a threshold");
  r.validity = "no interval: the breakpoint's noise-free limit depends on the design (docs/ANALYSIS.md)";
  return r;
}

CriticalVelocity levelCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& stratum, const UcOptions& opt) {
  CriticalVelocity r;
  r.method = "level";
  r.ci_method = "test inversion (union of grid gaps)";
  LevelCrossing c = levelCrossing(u, y, {opt.level, opt.confidence, opt.floor});
  r.fit = toJson(c);
  r.crossing = c;
  const std::string lv = fmt("%g", opt.level);
  const std::string each = "one-sided bounds at " + fmt("%.3g", c.alpha_each) + " each, Bonferroni over " +
                           std::to_string(c.tested) + " velocities";
  std::vector<std::string> ambiguous;
  for (const auto& p : c.points)
    if (p.tested && p.cls == LevelClass::Ambiguous) ambiguous.push_back(fmt("%g", p.u));
  std::string amb;
  if (!ambiguous.empty()) {
    amb = "; class ambiguous at U = ";
    for (std::size_t i = 0; i < ambiguous.size(); ++i) amb += (i ? ", " : "") + ambiguous[i];
    amb += " m/s";
  }
  if (c.tested == 0 || (!std::isfinite(c.lo) && !std::isfinite(c.hi))) {
    r.decision = c.tested == 0 ? "no crossing located: no velocity has a variance estimate (every point has one seed)"
                               : "no crossing located: no velocity's median order parameter is significantly above or "
                                 "below the level " + lv + " (" + each + ")" + amb;
    return r;
  }
  r.supported = true;
  if (std::isfinite(c.lo)) r.ci_lo = c.lo;
  if (std::isfinite(c.hi)) r.ci_hi = c.hi;
  if (c.closed()) {
    r.estimate = c.interpolated;
    r.decision = "U_L between " + fmt("%g", c.lo) + " and " + fmt("%g", c.hi) + " m/s (whole grid gaps; " +
                 fmt("%.4g", *c.interpolated) + " m/s interpolated): the median order parameter is above " + lv +
                 " at " + fmt("%g", c.lo) + " m/s and below it at " + fmt("%g", c.hi) + " m/s (" + each + ")" + amb;
  } else if (std::isfinite(c.hi)) {
    r.decision = "U_L at or below " + fmt("%g", c.hi) + " m/s, possibly below the sampled range: no velocity's median is "
                 "significantly above " + lv + " (" + each + ")" + amb;
  } else {
    r.decision = "U_L at or above " + fmt("%g", c.lo) + " m/s, possibly above the sampled range: no velocity above it is "
                 "significantly below " + lv + " (" + each + ")" + amb;
  }
  for (const auto& n : c.violations) r.decision += "; " + n;
  r.validity = designNote(stratum, "level", 2);
  return r;
}

CriticalVelocity logisticCriticalVelocity(const std::vector<double>& u, const std::vector<int>& unstable,
                                          const std::vector<int>& stratum, const UcOptions& opt) {
  CriticalVelocity r;
  r.method = "logistic";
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
