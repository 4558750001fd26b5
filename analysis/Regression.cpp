#include "analysis/Regression.hpp"

#include <cmath>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_multifit.h>

namespace riser::analysis {

LinearEffects standardizedEffects(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                                  double confidence) {
  LinearEffects out;
  const std::size_t n = y.size(), d = x.empty() ? 0 : x.front().size();
  out.n = n;
  if (n == 0) {
    out.why_not = "no observations";
    return out;
  }
  if (n < d + 3) {
    out.why_not = std::to_string(n) + " observations; a regression on " + std::to_string(d) +
                  " inputs needs at least " + std::to_string(d + 3);
    return out;
  }
  std::vector<double> mean(d, 0.0), sd(d, 0.0);
  for (std::size_t k = 0; k < d; ++k) {
    for (std::size_t i = 0; i < n; ++i) mean[k] += x[i][k] / n;
    for (std::size_t i = 0; i < n; ++i) sd[k] += (x[i][k] - mean[k]) * (x[i][k] - mean[k]) / (n - 1);
    sd[k] = std::sqrt(sd[k]);
    if (!(sd[k] > 0)) {
      out.why_not = "input " + std::to_string(k) + " takes one value over the observations";
      return out;
    }
  }
  double ybar = 0, tss = 0;
  for (double v : y) ybar += v / n;
  for (double v : y) tss += (v - ybar) * (v - ybar);
  out.sd_y = std::sqrt(tss / (n - 1));
  if (!(tss > 0)) {
    out.why_not = "the output takes one value over the observations";
    return out;
  }
  gsl_matrix* X = gsl_matrix_alloc(n, d + 1);
  gsl_vector* Y = gsl_vector_alloc(n);
  gsl_vector* c = gsl_vector_alloc(d + 1);
  gsl_matrix* cov = gsl_matrix_alloc(d + 1, d + 1);
  gsl_multifit_linear_workspace* w = gsl_multifit_linear_alloc(n, d + 1);
  for (std::size_t i = 0; i < n; ++i) {
    gsl_matrix_set(X, i, 0, 1.0);
    for (std::size_t k = 0; k < d; ++k) gsl_matrix_set(X, i, k + 1, (x[i][k] - mean[k]) / sd[k]);
    gsl_vector_set(Y, i, y[i]);
  }
  double chisq = 0;
  gsl_multifit_linear(X, Y, c, cov, &chisq, w);
  out.df = n - d - 1;
  out.r2 = 1.0 - chisq / tss;
  // gsl_multifit_linear's cov is s^2 (X'X)^-1 with s^2 = chisq / (n - p): the OLS covariance.
  const double t = gsl_cdf_tdist_Pinv(0.5 + confidence / 2, static_cast<double>(out.df));
  for (std::size_t k = 0; k < d; ++k) {
    LinearEffect e;
    e.sd = sd[k];
    e.per_sd = gsl_vector_get(c, k + 1);
    e.se = std::sqrt(gsl_matrix_get(cov, k + 1, k + 1));
    e.ci = {e.per_sd - t * e.se, e.per_sd + t * e.se};
    e.src = e.per_sd / out.sd_y;
    e.src_ci = {e.ci.lo / out.sd_y, e.ci.hi / out.sd_y};
    out.effects.push_back(e);
  }
  gsl_multifit_linear_free(w);
  gsl_matrix_free(cov);
  gsl_vector_free(c);
  gsl_vector_free(Y);
  gsl_matrix_free(X);
  return out;
}

}  // namespace riser::analysis
