// The onset description (docs/ANALYSIS.md, "Critical velocity"): per-velocity means with moderated
// variances, the broken-stick fit of log y and its profile, and onsetCriticalVelocity.
#include "analysis/CriticalVelocity.hpp"

#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_sf_psi.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "analysis/UcDetail.hpp"

namespace riser::analysis {

using nlohmann::json;
using uc_detail::finiteOrNull;
using uc_detail::fmt;
using uc_detail::kInf;

namespace {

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

CriticalVelocity onsetCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& /*stratum*/, const UcOptions& opt) {
  // Descriptive only: the breakpoint of a broken-stick fit on this design. Its noise-free limit is
  // where secants of the sampled means meet, which moves with the sampled velocities (on 4
  // velocities the 4-parameter model passes through the means), and its curvature test rejects on
  // smooth convex truths without a kink (docs/results/calibration.md). It claims nothing.
  CriticalVelocity r;
  r.method = Estimator::Onset;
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

}  // namespace riser::analysis
