// Critical velocity methods on constructed data: the onset fit recovers a known breakpoint and is
// descriptive only (on 4 velocities it is the secants' crossing); the Firth
// logistic test does not depend on the units of U, and separated data give a bracket, not an
// estimate. Coverage and false-positive rates over realistic designs: test_calibration.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/Stats.hpp"

using namespace riser::analysis;

namespace {

// The real riser's shape (docs/ANALYSIS.md): relative excess RMS 0.15 at U = 10 rising slowly to
// 0.34 at 6, then steeply below U_c.
double onsetTruth(double u, double uc) { return 0.15 * std::exp(0.1 * (10 - u) + 2.5 * std::max(uc - u, 0.0)); }

struct Design {
  std::vector<double> u, y;
  std::vector<int> stratum, unstable;
};

Design onsetData(const Rng& rng, const std::vector<double>& grid, int seeds, double uc, double sdLog) {
  Design d;
  for (std::size_t k = 0; k < grid.size(); ++k)
    for (int s = 0; s < seeds; ++s) {
      double y = onsetTruth(grid[k], uc) * std::exp(rng.gaussian(sdLog));
      d.u.push_back(grid[k]);
      d.y.push_back(y);
      d.stratum.push_back(static_cast<int>(k));
      d.unstable.push_back(y > 0.6 ? 1 : 0);
    }
  return d;
}

const std::vector<double> kDense = {4.5, 4.75, 5.0, 5.25, 5.5, 5.75, 6.0, 6.25, 6.5, 7.0, 8.0, 10.0};

UcOptions options(std::uint64_t seed) {
  UcOptions o;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(Onset, RecoversBreakpointOfNoiselessShape) {
  std::vector<double> u, z;
  for (double v : kDense)
    for (int s = 0; s < 2; ++s) {
      u.push_back(v);
      z.push_back(std::log(onsetTruth(v, 5.6)));
    }
  OnsetFit f = fitOnset(u, z, 2.0);
  ASSERT_TRUE(f.ok) << f.why;
  EXPECT_NEAR(f.uc, 5.6, 1e-3);
  EXPECT_NEAR(f.d, 2.5, 1e-3);
  EXPECT_NEAR(f.b, -0.1, 1e-3);
}

TEST(Onset, DescriptiveOnly) {
  // The breakpoint is reported with its residual df and tau^2, never as a supported estimate with
  // an interval: its noise-free limit moves with the design (docs/ANALYSIS.md).
  Rng rng(11);
  Design d = onsetData(rng, kDense, 6, 5.6, 0.15);
  CriticalVelocity r = onsetCriticalVelocity(d.u, d.y, d.stratum, options(3));
  EXPECT_FALSE(r.supported) << r.decision;
  EXPECT_FALSE(r.estimate || r.ci_lo || r.ci_hi);
  ASSERT_TRUE(r.breakpoint.has_value()) << r.decision;
  EXPECT_NEAR(*r.breakpoint, 5.6, 0.3);
  EXPECT_EQ(r.fit["residual_df"].get<long>(), static_cast<long>(kDense.size()) - 4);
  EXPECT_NE(r.decision.find("descriptive"), std::string::npos) << r.decision;
}

TEST(Onset, FourVelocitiesInterpolateTheMeans) {
  // Why the onset is only a description: on 4 velocities the 4-parameter model passes through the means, and the
  // breakpoint is where the secant through the first two meets the secant through the last two.
  std::vector<double> grid = {5, 5.5, 6, 7}, m = {1.4, 0.46, 0.34, 0.25}, u, y;
  for (std::size_t k = 0; k < grid.size(); ++k)
    for (int s = 0; s < 2; ++s) u.push_back(grid[k]), y.push_back(m[k] * (s ? 1.01 : 0.99));
  CriticalVelocity r = onsetCriticalVelocity(u, y, {0, 0, 1, 1, 2, 2, 3, 3}, {});
  ASSERT_TRUE(r.breakpoint.has_value()) << r.decision;
  EXPECT_LT(r.fit["sse"].get<double>(), 1e-9);
  EXPECT_EQ(r.fit["residual_df"].get<long>(), 0);
  const double s1 = (std::log(m[1]) - std::log(m[0])) / 0.5, s2 = (std::log(m[3]) - std::log(m[2])) / 1.0;
  // z0 + s1 (U - 5) = z2 + s2 (U - 6)
  const double secants = (std::log(m[2]) - std::log(m[0]) - 6.0 * s2 + 5.0 * s1) / (s1 - s2);
  EXPECT_NEAR(*r.breakpoint, secants, 1e-3);
  EXPECT_NE(r.decision.find("interpolates"), std::string::npos) << r.decision;
}

TEST(Onset, TooFewVelocities) {
  std::vector<double> u = {4, 4, 5, 5, 6, 6}, y = {1, 1.1, 0.5, 0.4, 0.1, 0.12};
  CriticalVelocity r = onsetCriticalVelocity(u, y, {0, 0, 1, 1, 2, 2}, {});
  EXPECT_FALSE(r.supported);
  EXPECT_FALSE(r.breakpoint.has_value());
  EXPECT_NE(r.decision.find("fewer than 4 distinct"), std::string::npos) << r.decision;
}

TEST(Logistic, TestDoesNotDependOnTheUnitsOfU) {
  Rng rng(2);
  Design d = onsetData(rng, kDense, 3, 5.5, 0.3);
  LogisticFit ms = fitLogistic(d.u, d.unstable);
  ASSERT_TRUE(ms.ok) << ms.why;
  for (double scale : {0.01, 100.0}) {
    std::vector<double> us;
    for (double v : d.u) us.push_back(v * scale);
    LogisticFit l = fitLogistic(us, d.unstable);
    ASSERT_TRUE(l.ok) << l.why;
    EXPECT_NEAR(l.p_value, ms.p_value, 1e-6 * ms.p_value + 1e-12) << "scale " << scale;
    EXPECT_NEAR(l.lr_stat, ms.lr_stat, 1e-6 * ms.lr_stat) << "scale " << scale;
    EXPECT_NEAR(l.u50 / scale, ms.u50, 1e-6 * ms.u50) << "scale " << scale;
  }
}

TEST(Logistic, CompleteSeparationGivesTheGridGapNotAnEstimate) {
  std::vector<double> u = {4, 4, 5, 5, 6, 6, 7, 7, 8, 8};
  std::vector<int> y = {1, 1, 1, 1, 0, 0, 0, 0, 0, 0};
  CriticalVelocity r = logisticCriticalVelocity(u, y, {0, 0, 1, 1, 2, 2, 3, 3, 4, 4}, {});
  ASSERT_TRUE(r.supported) << r.decision;
  EXPECT_FALSE(r.estimate.has_value());
  ASSERT_TRUE(r.bracket_lo && r.bracket_hi);
  EXPECT_EQ(*r.bracket_lo, 5.0);
  EXPECT_EQ(*r.bracket_hi, 6.0);
  EXPECT_NE(r.decision.find("complete separation"), std::string::npos) << r.decision;
}

TEST(Logistic, QuasiCompleteSeparationBracketsTheMixedVelocity) {
  std::vector<double> u = {4, 4, 5, 5, 6, 6, 7, 7, 8, 8};
  std::vector<int> y = {1, 1, 1, 0, 0, 0, 0, 0, 0, 0};
  CriticalVelocity r = logisticCriticalVelocity(u, y, {0, 0, 1, 1, 2, 2, 3, 3, 4, 4}, {});
  ASSERT_TRUE(r.supported) << r.decision;
  EXPECT_FALSE(r.estimate.has_value());
  EXPECT_EQ(*r.bracket_lo, 4.0);
  EXPECT_EQ(*r.bracket_hi, 6.0);
  EXPECT_NE(r.decision.find("quasi-complete"), std::string::npos) << r.decision;
}

TEST(Logistic, OverlapGivesAnEstimateWithAProfileInterval) {
  // Outcomes mix over three velocities (5, 5.5, 6): no separation, a finite U_1/2 near 5.5.
  std::vector<double> u;
  std::vector<int> y, st;
  const std::vector<std::vector<int>> outcomes = {{1, 1, 1, 1}, {1, 1, 1, 0}, {1, 1, 0, 0}, {1, 0, 0, 0}, {0, 0, 0, 0}};
  for (std::size_t k = 0; k < outcomes.size(); ++k)
    for (int v : outcomes[k]) {
      u.push_back(4.5 + 0.5 * k);
      y.push_back(v);
      st.push_back(static_cast<int>(k));
    }
  ASSERT_FALSE(separation(u, y).separated);
  CriticalVelocity r = logisticCriticalVelocity(u, y, st, {});
  ASSERT_TRUE(r.supported) << r.decision;
  ASSERT_TRUE(r.estimate && r.ci_lo && r.ci_hi);
  EXPECT_NEAR(*r.estimate, 5.5, 0.05);  // symmetric outcomes about 5.5
  EXPECT_LT(*r.ci_lo, 5.3);
  EXPECT_GT(*r.ci_hi, 5.7);
  EXPECT_LT(*r.ci_hi - *r.ci_lo, 2.5);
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
