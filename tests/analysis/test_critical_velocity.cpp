// Critical velocity methods: recovery of known breakpoints and the coverage of their 95 %
// bootstrap intervals over 100 synthetic replicates (fixed gsl_rng seeds: deterministic).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/Stats.hpp"

using namespace riser::analysis;

namespace {

// Synthetic Fig. 4: RMS falls steeply as U rises to uc, then is nearly flat.
double hingeTruth(double u, double uc) { return 0.05 + (u < uc ? -0.08 * (u - uc) : -0.004 * (u - uc)); }

struct Design {
  std::vector<double> u, y;
  std::vector<int> stratum, unstable;
};

Design hingeData(const Rng& rng, double uc, double sigma, int seeds) {
  Design d;
  int k = 0;
  for (double u = 3.0; u <= 10.0 + 1e-9; u += 1.0, ++k)
    for (int s = 0; s < seeds; ++s) {
      d.u.push_back(u);
      d.y.push_back(hingeTruth(u, uc) + rng.gaussian(sigma));
      d.stratum.push_back(k);
    }
  return d;
}

Design logisticData(const Rng& rng, double u50, double slope, int seeds) {
  Design d;
  int k = 0;
  for (double u = 3.0; u <= 8.0 + 1e-9; u += 0.5, ++k)
    for (int s = 0; s < seeds; ++s) {
      double p = 1.0 / (1.0 + std::exp(slope * (u - u50)));
      d.u.push_back(u);
      d.unstable.push_back(rng.uniform() < p ? 1 : 0);
      d.stratum.push_back(k);
    }
  return d;
}

}  // namespace

TEST(Hinge, RecoversNoiselessBreakpoint) {
  std::vector<double> u, y;
  for (double v = 3; v <= 10; v += 0.5) {
    u.push_back(v);
    y.push_back(hingeTruth(v, 5.3));
  }
  // Exact data has SSE 0: a straight line is strictly worse, the breakpoint is exact.
  HingeFit h = fitHinge(u, y);
  ASSERT_TRUE(h.ok) << h.why;
  EXPECT_NEAR(h.uc, 5.3, 1e-6);
  EXPECT_NEAR(h.b_left, -0.08, 1e-6);
  EXPECT_NEAR(h.b_right, -0.004, 1e-6);
  EXPECT_LT(h.p_value, 1e-6);
}

TEST(Hinge, StraightLineIsNotATransition) {
  Rng rng(7);
  std::vector<double> u, y;
  std::vector<int> st;
  for (int k = 0; k < 8; ++k)
    for (int s = 0; s < 6; ++s) {
      u.push_back(3.0 + k);
      y.push_back(0.1 - 0.01 * (3.0 + k) + rng.gaussian(0.01));
      st.push_back(k);
    }
  CriticalVelocity r = hingeCriticalVelocity(u, y, st, {0.95, 0.05, 200, 11});
  EXPECT_FALSE(r.supported) << r.decision;
  EXPECT_FALSE(r.estimate.has_value());
  EXPECT_NE(r.decision.find("not significantly better than a straight line"), std::string::npos) << r.decision;
}

TEST(Hinge, TooFewVelocities) {
  std::vector<double> u = {4, 4, 5, 5, 6, 6}, y = {1, 1.1, 0.5, 0.4, 0.1, 0.12};
  CriticalVelocity r = hingeCriticalVelocity(u, y, {0, 0, 1, 1, 2, 2}, {});
  EXPECT_FALSE(r.supported);
  EXPECT_NE(r.decision.find("fewer than 4 distinct"), std::string::npos) << r.decision;
}

TEST(Hinge, CoverageOfBootstrapInterval) {
  const double uc = 5.4;
  int covered = 0, supported = 0;
  for (int rep = 0; rep < 100; ++rep) {
    Rng rng(1000 + rep);
    Design d = hingeData(rng, uc, 0.02, 8);
    CriticalVelocity r = hingeCriticalVelocity(d.u, d.y, d.stratum, {0.95, 0.05, 500, 5000u + rep});
    if (!r.supported) continue;
    ++supported;
    if (r.ci_lo && r.ci_hi && *r.ci_lo <= uc && uc <= *r.ci_hi) ++covered;
  }
  std::printf("hinge: %d of 100 supported, true uc inside the 95%% interval in %d of 100\n", supported, covered);
  RecordProperty("hinge_coverage", covered);
  EXPECT_EQ(supported, 100);
  EXPECT_GE(covered, 90);
}

TEST(Logistic, FirthFiniteUnderSeparation) {
  std::vector<double> u = {3, 3, 4, 4, 5, 5, 6, 6, 7, 7};
  std::vector<int> y = {1, 1, 1, 1, 1, 0, 0, 0, 0, 0};
  LogisticFit l = fitLogistic(u, y);
  ASSERT_TRUE(l.ok) << l.why;
  EXPECT_LT(l.b1, 0);
  EXPECT_TRUE(std::isfinite(l.b1));
  EXPECT_NEAR(l.u50, 5.0, 0.3);
}

TEST(Logistic, AllStableIsNoTransition) {
  std::vector<double> u = {3, 4, 5, 6};
  CriticalVelocity r = logisticCriticalVelocity(u, {0, 0, 0, 0}, {0, 1, 2, 3}, {});
  EXPECT_FALSE(r.supported);
  EXPECT_FALSE(r.estimate.has_value());
  EXPECT_NE(r.decision.find("all 4 realizations are stable"), std::string::npos) << r.decision;
}

TEST(Logistic, CoverageOfBootstrapInterval) {
  const double u50 = 5.4;
  int covered = 0, supported = 0;
  for (int rep = 0; rep < 100; ++rep) {
    Rng rng(2000 + rep);
    Design d = logisticData(rng, u50, 2.0, 8);
    CriticalVelocity r = logisticCriticalVelocity(d.u, d.unstable, d.stratum, {0.95, 0.05, 500, 7000u + rep});
    if (!r.supported) continue;
    ++supported;
    // An unbounded side (nullopt) covers everything on that side.
    bool lo = !r.ci_lo || *r.ci_lo <= u50, hi = !r.ci_hi || u50 <= *r.ci_hi;
    if (lo && hi) ++covered;
  }
  std::printf("logistic: %d of 100 supported, true u50 inside the 95%% interval in %d of 100\n", supported, covered);
  RecordProperty("logistic_coverage", covered);
  EXPECT_EQ(supported, 100);
  EXPECT_GE(covered, 90);
}
