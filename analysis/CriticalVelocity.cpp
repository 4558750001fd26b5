#include "analysis/CriticalVelocity.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace riser::analysis {

using nlohmann::json;

namespace {

//! Realizations aggregated per distinct U: counts, means and the within-U sum of squares.
struct Aggregate {
  std::vector<double> u, n, ybar;
  double within = 0;  // sum over realizations of (y - ybar_U)^2
  double total = 0;
};

Aggregate aggregate(const std::vector<double>& u, const std::vector<double>& y) {
  std::map<double, std::pair<double, std::vector<double>>> by;
  for (std::size_t i = 0; i < u.size(); ++i) by[u[i]].second.push_back(y[i]);
  Aggregate a;
  for (auto& [uu, e] : by) {
    double m = mean(e.second);
    a.u.push_back(uu);
    a.n.push_back(static_cast<double>(e.second.size()));
    a.ybar.push_back(m);
    for (double v : e.second) a.within += (v - m) * (v - m);
    a.total += static_cast<double>(e.second.size());
  }
  return a;
}

//! Solves the k x k system m x = r (k <= 4) by Gaussian elimination with partial pivoting.
bool solveSmall(int k, double m[4][4], double r[4], double x[4]) {
  for (int i = 0; i < 4; ++i) x[i] = 0.0;
  for (int c = 0; c < k; ++c) {
    int p = c;
    for (int i = c + 1; i < k; ++i)
      if (std::fabs(m[i][c]) > std::fabs(m[p][c])) p = i;
    if (!(std::fabs(m[p][c]) > 1e-300)) return false;
    if (p != c) {
      for (int j = 0; j < k; ++j) std::swap(m[c][j], m[p][j]);
      std::swap(r[c], r[p]);
    }
    for (int i = c + 1; i < k; ++i) {
      double f = m[i][c] / m[c][c];
      for (int j = c; j < k; ++j) m[i][j] -= f * m[c][j];
      r[i] -= f * r[c];
    }
  }
  for (int i = k - 1; i >= 0; --i) {
    double s = r[i];
    for (int j = i + 1; j < k; ++j) s -= m[i][j] * x[j];
    x[i] = s / m[i][i];
  }
  return true;
}

//! Weighted least squares of ybar on basis(u) with weights n; returns the SSE of the means part.
template <typename Basis>
double weightedFit(const Aggregate& a, int k, Basis basis, double coef[4], bool* ok) {
  double m[4][4] = {}, r[4] = {};
  for (std::size_t j = 0; j < a.u.size(); ++j) {
    double f[4];
    basis(a.u[j], f);
    for (int p = 0; p < k; ++p) {
      r[p] += a.n[j] * f[p] * a.ybar[j];
      for (int q = 0; q < k; ++q) m[p][q] += a.n[j] * f[p] * f[q];
    }
  }
  *ok = solveSmall(k, m, r, coef);
  double sse = 0;
  for (std::size_t j = 0; j < a.u.size(); ++j) {
    double f[4];
    basis(a.u[j], f);
    double fit = 0;
    for (int p = 0; p < k; ++p) fit += coef[p] * f[p];
    sse += a.n[j] * (a.ybar[j] - fit) * (a.ybar[j] - fit);
  }
  return sse;
}

double hingeValue(const double x[4], double u) {
  return x[0] + x[1] * std::min(u - x[3], 0.0) + x[2] * std::max(u - x[3], 0.0);
}

int hingeF(const gsl_vector* x, void* data, gsl_vector* f) {
  const auto* a = static_cast<const Aggregate*>(data);
  double p[4] = {gsl_vector_get(x, 0), gsl_vector_get(x, 1), gsl_vector_get(x, 2), gsl_vector_get(x, 3)};
  for (std::size_t j = 0; j < a->u.size(); ++j)
    gsl_vector_set(f, j, std::sqrt(a->n[j]) * (a->ybar[j] - hingeValue(p, a->u[j])));
  return GSL_SUCCESS;
}

int hingeDf(const gsl_vector* x, void* data, gsl_matrix* jac) {
  const auto* a = static_cast<const Aggregate*>(data);
  double c = gsl_vector_get(x, 3), b1 = gsl_vector_get(x, 1), b2 = gsl_vector_get(x, 2);
  for (std::size_t j = 0; j < a->u.size(); ++j) {
    double w = -std::sqrt(a->n[j]), d = a->u[j] - c;
    gsl_matrix_set(jac, j, 0, w);
    gsl_matrix_set(jac, j, 1, w * std::min(d, 0.0));
    gsl_matrix_set(jac, j, 2, w * std::max(d, 0.0));
    double dfdc = d < 0 ? -b1 : (d > 0 ? -b2 : -(b1 + b2) / 2);
    gsl_matrix_set(jac, j, 3, w * dfdc);
  }
  return GSL_SUCCESS;
}

struct GslQuiet {
  GslQuiet() { gsl_set_error_handler_off(); }
};
const GslQuiet kQuiet;

HingeFit fitHingeAggregate(const Aggregate& a) {
  HingeFit h;
  h.n = static_cast<std::size_t>(a.total);
  h.distinct = a.u.size();
  if (h.distinct < 4) {
    h.why = "fewer than 4 distinct velocities (" + std::to_string(h.distinct) + ")";
    return h;
  }
  if (h.n < 6) {
    h.why = "fewer than 6 realizations";
    return h;
  }
  bool ok = false;
  double line[4] = {};
  h.sse_line = a.within + weightedFit(a, 2, [](double u, double* f) { f[0] = 1; f[1] = u; }, line, &ok);
  if (!ok) {
    h.why = "degenerate design";
    return h;
  }
  h.line_a = line[0];
  h.line_b = line[1];
  // Profile over the breakpoint: at least two distinct velocities on each side (counting U = uc).
  const double lo = a.u[1], hi = a.u[a.u.size() - 2];
  std::vector<double> cand;
  const int grid = 200;
  for (int i = 0; i <= grid; ++i) cand.push_back(lo + (hi - lo) * i / grid);
  double best = std::numeric_limits<double>::infinity(), bx[4] = {};
  for (double c : cand) {
    double coef[4] = {};
    double sse = weightedFit(
        a, 3, [c](double u, double* f) { f[0] = 1; f[1] = std::min(u - c, 0.0); f[2] = std::max(u - c, 0.0); }, coef,
        &ok);
    if (ok && sse < best) {
      best = sse;
      bx[0] = coef[0];
      bx[1] = coef[1];
      bx[2] = coef[2];
      bx[3] = c;
    }
  }
  if (!std::isfinite(best)) {
    h.why = "no breakpoint could be fitted";
    return h;
  }
  // Refine jointly with gsl_multifit_nlinear (trust region, Levenberg-Marquardt).
  {
    Aggregate data = a;
    gsl_multifit_nlinear_fdf fdf;
    fdf.f = hingeF;
    fdf.df = hingeDf;
    fdf.fvv = nullptr;
    fdf.n = data.u.size();
    fdf.p = 4;
    fdf.params = &data;
    gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, fdf.n, 4);
    if (w) {
      gsl_vector* x0 = gsl_vector_alloc(4);
      for (int i = 0; i < 4; ++i) gsl_vector_set(x0, i, bx[i]);
      int info = 0;
      if (gsl_multifit_nlinear_init(x0, &fdf, w) == GSL_SUCCESS) {
        int status = gsl_multifit_nlinear_driver(100, 1e-10, 1e-10, 1e-10, nullptr, nullptr, &info, w);
        const gsl_vector* xs = gsl_multifit_nlinear_position(w);
        double x[4] = {gsl_vector_get(xs, 0), gsl_vector_get(xs, 1), gsl_vector_get(xs, 2), gsl_vector_get(xs, 3)};
        double sse = 0;
        for (std::size_t j = 0; j < a.u.size(); ++j) {
          double r = a.ybar[j] - hingeValue(x, a.u[j]);
          sse += a.n[j] * r * r;
        }
        (void)status;
        if (std::isfinite(sse) && sse <= best && x[3] >= lo && x[3] <= hi) {
          best = sse;
          for (int i = 0; i < 4; ++i) bx[i] = x[i];
          h.used_nlinear = true;
        }
      }
      gsl_vector_free(x0);
      gsl_multifit_nlinear_free(w);
    }
  }
  h.a = bx[0];
  h.b_left = bx[1];
  h.b_right = bx[2];
  h.uc = bx[3];
  h.sse = a.within + best;
  const double df2 = static_cast<double>(h.n) - 4.0;
  if (h.sse <= 0) {
    h.f_stat = std::numeric_limits<double>::infinity();
    h.p_value = h.sse_line > 0 ? 0.0 : 1.0;
  } else {
    h.f_stat = std::max(0.0, (h.sse_line - h.sse) / 2.0) / (h.sse / df2);
    h.p_value = gsl_cdf_fdist_Q(h.f_stat, 2.0, df2);
  }
  h.ok = true;
  return h;
}

//! Firth-penalised logistic regression on columns X (k = 1: intercept; k = 2: intercept, u).
struct FirthResult {
  bool ok = false;
  double beta[2] = {0, 0};
  double penalisedLogLik = 0;
};

FirthResult firth(const std::vector<double>& x, const std::vector<int>& y, int k) {
  const std::size_t n = y.size();
  FirthResult res;
  double beta[2] = {0, 0};
  auto evaluate = [&](const double b[2], double info[4][4], double* pll, std::vector<double>* p) {
    double ll = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) info[i][j] = 0;
    p->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      double eta = b[0] + (k > 1 ? b[1] * x[i] : 0.0);
      double pi = 1.0 / (1.0 + std::exp(-eta));
      pi = std::min(std::max(pi, 1e-15), 1 - 1e-15);
      (*p)[i] = pi;
      ll += y[i] ? std::log(pi) : std::log(1 - pi);
      double w = pi * (1 - pi), f[2] = {1.0, x[i]};
      for (int a = 0; a < k; ++a)
        for (int c = 0; c < k; ++c) info[a][c] += w * f[a] * f[c];
    }
    double det = k == 1 ? info[0][0] : info[0][0] * info[1][1] - info[0][1] * info[1][0];
    if (!(det > 0)) return false;
    *pll = ll + 0.5 * std::log(det);
    return true;
  };
  double info[4][4], pll = 0;
  std::vector<double> p;
  if (!evaluate(beta, info, &pll, &p)) return res;
  for (int it = 0; it < 200; ++it) {
    // Inverse of the Fisher information (1x1 or 2x2).
    double inv[2][2];
    if (k == 1) {
      inv[0][0] = 1.0 / info[0][0];
    } else {
      double det = info[0][0] * info[1][1] - info[0][1] * info[1][0];
      inv[0][0] = info[1][1] / det;
      inv[1][1] = info[0][0] / det;
      inv[0][1] = inv[1][0] = -info[0][1] / det;
    }
    double score[2] = {0, 0};
    for (std::size_t i = 0; i < n; ++i) {
      double f[2] = {1.0, x[i]}, w = p[i] * (1 - p[i]);
      double q = 0;  // x_i' I^-1 x_i
      for (int a = 0; a < k; ++a)
        for (int c = 0; c < k; ++c) q += f[a] * inv[a][c] * f[c];
      double hdiag = w * q;
      double resid = y[i] - p[i] + hdiag * (0.5 - p[i]);
      for (int a = 0; a < k; ++a) score[a] += resid * f[a];
    }
    double step[2] = {0, 0};
    for (int a = 0; a < k; ++a)
      for (int c = 0; c < k; ++c) step[a] += inv[a][c] * score[c];
    // Step halving on the penalised log-likelihood.
    double t = 1.0, nb[2], ninfo[4][4], npll = 0;
    std::vector<double> np;
    bool accepted = false;
    for (int h = 0; h < 30; ++h, t /= 2) {
      nb[0] = beta[0] + t * step[0];
      nb[1] = beta[1] + (k > 1 ? t * step[1] : 0.0);
      if (evaluate(nb, ninfo, &npll, &np) && npll >= pll - 1e-12) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    double change = std::fabs(nb[0] - beta[0]) + std::fabs(nb[1] - beta[1]);
    beta[0] = nb[0];
    beta[1] = nb[1];
    pll = npll;
    p = np;
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 4; ++c) info[a][c] = ninfo[a][c];
    if (change < 1e-10) break;
  }
  res.ok = std::isfinite(beta[0]) && std::isfinite(beta[1]);
  res.beta[0] = beta[0];
  res.beta[1] = beta[1];
  res.penalisedLogLik = pll;
  return res;
}

json optNum(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }

//! Percentile interval of bootstrap estimates; infinite values (resamples with no crossing
//! inside any finite U) make that side unbounded.
std::pair<std::optional<double>, std::optional<double>> percentile(std::vector<double> v, double conf) {
  if (v.empty()) return {std::nullopt, std::nullopt};
  double a = (1 - conf) / 2;
  std::sort(v.begin(), v.end());
  double lo = quantile(v, a), hi = quantile(v, 1 - a);
  return {std::isfinite(lo) ? std::optional<double>(lo) : std::nullopt,
          std::isfinite(hi) ? std::optional<double>(hi) : std::nullopt};
}

std::vector<std::vector<std::size_t>> strataMembers(const std::vector<int>& stratum) {
  std::map<int, std::vector<std::size_t>> m;
  for (std::size_t i = 0; i < stratum.size(); ++i) m[stratum[i]].push_back(i);
  std::vector<std::vector<std::size_t>> out;
  for (auto& [k, v] : m) out.push_back(v);
  return out;
}

}  // namespace

HingeFit fitHinge(const std::vector<double>& u, const std::vector<double>& y) { return fitHingeAggregate(aggregate(u, y)); }

LogisticFit fitLogistic(const std::vector<double>& u, const std::vector<int>& unstable) {
  LogisticFit l;
  l.n = u.size();
  for (int v : unstable) l.unstable += v ? 1 : 0;
  if (l.n < 2) {
    l.why = "fewer than 2 realizations";
    return l;
  }
  l.u_mean = mean(u);
  std::vector<double> xc(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) xc[i] = u[i] - l.u_mean;
  double spread = 0;
  for (double v : xc) spread = std::max(spread, std::fabs(v));
  if (spread == 0) {
    l.why = "a single velocity";
    return l;
  }
  FirthResult full = firth(xc, unstable, 2), null = firth(xc, unstable, 1);
  if (!full.ok || !null.ok) {
    l.why = "logistic fit did not converge";
    return l;
  }
  l.b0 = full.beta[0];
  l.b1 = full.beta[1];
  l.u50 = l.b1 != 0 ? l.u_mean - l.b0 / l.b1 : std::numeric_limits<double>::quiet_NaN();
  l.lr_stat = std::max(0.0, 2 * (full.penalisedLogLik - null.penalisedLogLik));
  l.p_value = gsl_cdf_chisq_Q(l.lr_stat, 1.0);
  l.ok = true;
  return l;
}

json CriticalVelocity::toJson() const {
  return {{"method", method},
          {"supported", supported},
          {"decision", decision},
          {"estimate", optNum(estimate)},
          {"ci", {optNum(ci_lo), optNum(ci_hi)}},
          {"resamples", resamples},
          {"failed_resamples", failed_resamples},
          {"fit", fit}};
}

CriticalVelocity hingeCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& stratum, const UcOptions& opt) {
  CriticalVelocity r;
  r.method = "hinge";
  HingeFit h = fitHinge(u, y);
  r.fit = {{"ok", h.ok},
           {"n", h.n},
           {"distinct_u", h.distinct},
           {"a", h.a},
           {"b_left", h.b_left},
           {"b_right", h.b_right},
           {"uc", h.uc},
           {"sse", h.sse},
           {"line_a", h.line_a},
           {"line_b", h.line_b},
           {"sse_line", h.sse_line},
           {"f_stat", std::isfinite(h.f_stat) ? json(h.f_stat) : json(nullptr)},
           {"p_value", h.p_value},
           {"used_nlinear", h.used_nlinear}};
  if (!h.ok) {
    r.decision = "no transition can be assessed: " + h.why;
    return r;
  }
  if (!(h.p_value < opt.significance)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "no transition supported: the hinge is not significantly better than a straight line "
                  "(F = %.3g, p = %.3g >= %.3g)",
                  h.f_stat, h.p_value, opt.significance);
    r.decision = buf;
    return r;
  }
  if (!(h.b_left < h.b_right)) {
    r.decision = "no transition supported: the fitted kink has the wrong sense (RMS does not rise faster "
                 "below the breakpoint than above it)";
    return r;
  }
  // Bootstrap over seeds, stratified by grid point; deviations from the point mean are inflated by
  // sqrt(n/(n-1)) so that each stratum's resampled variance is unbiased.
  auto strata = strataMembers(stratum);
  Rng rng(opt.seed);
  std::vector<double> est;
  std::vector<double> ub(u.size()), yb(y.size());
  for (int b = 0; b < opt.resamples; ++b) {
    std::size_t k = 0;
    for (const auto& members : strata) {
      double m = 0;
      for (std::size_t i : members) m += y[i];
      m /= members.size();
      double inflate = members.size() > 1 ? std::sqrt(members.size() / (members.size() - 1.0)) : 0.0;
      for (std::size_t t = 0; t < members.size(); ++t) {
        std::size_t i = members[rng.uniformIndex(members.size())];
        ub[k] = u[i];
        yb[k] = m + inflate * (y[i] - m);
        ++k;
      }
    }
    HingeFit hb = fitHinge(ub, yb);
    if (hb.ok) est.push_back(hb.uc);
    else ++r.failed_resamples;
  }
  r.resamples = opt.resamples;
  auto [lo, hi] = percentile(est, opt.confidence);
  r.supported = true;
  r.estimate = h.uc;
  r.ci_lo = lo;
  r.ci_hi = hi;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "transition supported: the hinge beats a straight line (F = %.3g, p = %.2g < %.3g) and RMS rises "
                "faster below the breakpoint",
                h.f_stat, h.p_value, opt.significance);
  r.decision = buf;
  return r;
}

CriticalVelocity logisticCriticalVelocity(const std::vector<double>& u, const std::vector<int>& unstable,
                                          const std::vector<int>& stratum, const UcOptions& opt) {
  CriticalVelocity r;
  r.method = "logistic";
  LogisticFit l = fitLogistic(u, unstable);
  r.fit = {{"ok", l.ok},           {"n", l.n},
           {"unstable", l.unstable}, {"b0", l.b0},
           {"b1", l.b1},           {"u_mean", l.u_mean},
           {"u50", std::isfinite(l.u50) ? json(l.u50) : json(nullptr)},
           {"lr_stat", l.lr_stat}, {"p_value", l.p_value}};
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
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "no transition supported: P(unstable) does not depend significantly on U (LR = %.3g, p = %.3g)",
                  l.lr_stat, l.p_value);
    r.decision = buf;
    return r;
  }
  double umin = *std::min_element(u.begin(), u.end()), umax = *std::max_element(u.begin(), u.end());
  if (l.u50 < umin || l.u50 > umax) {
    r.decision = "no transition supported inside the sampled range: the fitted 1/2 crossing lies outside [" +
                 std::to_string(umin) + ", " + std::to_string(umax) + "]";
    return r;
  }
  auto strata = strataMembers(stratum);
  Rng rng(opt.seed + 1);
  std::vector<double> est, ub(u.size());
  std::vector<int> yb(u.size());
  const double inf = std::numeric_limits<double>::infinity();
  for (int b = 0; b < opt.resamples; ++b) {
    std::size_t k = 0, nu = 0;
    for (const auto& members : strata)
      for (std::size_t t = 0; t < members.size(); ++t) {
        std::size_t i = members[rng.uniformIndex(members.size())];
        ub[k] = u[i];
        yb[k] = unstable[i];
        nu += unstable[i] ? 1 : 0;
        ++k;
      }
    // A resample with no unstable realization has its crossing below every sampled U, one with only
    // unstable ones above: they enter the percentiles as -inf / +inf rather than being dropped.
    if (nu == 0) { est.push_back(-inf); continue; }
    if (nu == ub.size()) { est.push_back(inf); continue; }
    LogisticFit lb = fitLogistic(ub, yb);
    if (!lb.ok || !(lb.b1 < 0)) {
      ++r.failed_resamples;
      continue;
    }
    est.push_back(lb.u50);
  }
  r.resamples = opt.resamples;
  auto [lo, hi] = percentile(est, opt.confidence);
  r.supported = true;
  r.estimate = l.u50;
  r.ci_lo = lo;
  r.ci_hi = hi;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "transition supported: P(unstable) falls with U (LR = %.3g, p = %.2g) and crosses 1/2 inside the "
                "sampled range",
                l.lr_stat, l.p_value);
  r.decision = buf;
  // Complete separation: every unstable realization lies below every stable one. Every resample is
  // separated the same way, so the bootstrap collapses; the grid only resolves U_c to the gap.
  double maxUnstable = -inf, minStable = inf;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (unstable[i]) maxUnstable = std::max(maxUnstable, u[i]);
    else minStable = std::min(minStable, u[i]);
  }
  r.fit["separated"] = maxUnstable < minStable;
  if (maxUnstable < minStable) {
    r.ci_lo = maxUnstable;
    r.ci_hi = minStable;
    std::snprintf(buf, sizeof buf,
                  "transition supported (LR = %.3g, p = %.2g), but the data are completely separated: every "
                  "realization at U <= %g is unstable and every one at U >= %g stable, so the grid resolves U_c only "
                  "to that gap, which is reported as the interval",
                  l.lr_stat, l.p_value, maxUnstable, minStable);
    r.decision = buf;
  }
  return r;
}

}  // namespace riser::analysis
