// Calibration of the level crossing U_L and the logistic U_50 against truths they were not built
// from (tests/analysis/level_calibration_common.hpp), fast version (default suite): the targets,
// the exclusion rule, design invariance on every noise-free truth and design, and the coverage of
// U_L (asserted) and U_50 (printed) at the real noise size with R = 200 on every (design, truth)
// (the full set with R = 2000 on every cell and both noise sizes is test_level_calibration_full.cpp,
// ctest label `slow`). All seeds fixed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "level_calibration_common.hpp"

using lcal::num;

namespace {

constexpr int kReplicates = 200;

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(LevelCalibration, TargetsOfEveryTruth) {
  lcal::Table t{{"truth", "m(4.75)", "m(5)", "m(5.25)", "m(5.5)", "m(6)", "m(7)", "m(8)", "m(10)", "U_L",
                 "U_50 real", "U_50 heavy"},
                std::vector<bool>(12, true),
                {}};
  t.right[0] = false;
  for (const auto& truth : lcal::truths()) {
    SCOPED_TRACE(truth.key);
    // Non-increasing on [3, 12] (the estimand assumes it), crossing L once.
    double prev = truth.m(3.0);
    for (int i = 1; i <= 9000; ++i) {
      const double v = truth.m(3.0 + 0.001 * i);
      EXPECT_LE(v, prev * (1 + 1e-12)) << "U = " << 3.0 + 0.001 * i;
      prev = v;
    }
    const double ul = lcal::levelTruth(truth);
    EXPECT_GT(truth.m(ul - 1e-6), lcal::kLevel);
    EXPECT_LE(truth.m(ul + 1e-6), lcal::kLevel);
    EXPECT_GT(ul, 5.0);
    EXPECT_LT(ul, 5.6);
    // For log-symmetric noise P(y > L) = 1/2 exactly where the median crosses L.
    const double real = lcal::fiftyTruth(truth, lcal::Noise::Real), heavy = lcal::fiftyTruth(truth, lcal::Noise::Heavy);
    EXPECT_NEAR(real, ul, 1e-9);
    EXPECT_NEAR(heavy, ul, 1e-9);
    std::vector<std::string> row = {truth.key};
    for (double u : {4.75, 5.0, 5.25, 5.5, 6.0, 7.0, 8.0, 10.0}) row.push_back(num(truth.m(u), "%.3f"));
    row.push_back(num(ul, "%.4f"));
    row.push_back(num(real, "%.4f"));
    row.push_back(num(heavy, "%.4f"));
    t.rows.push_back(row);
  }
  EXPECT_NEAR(lcal::levelTruth(lcal::truths()[3]), 5.375, 1e-9);  // cliff inside the 5.25-5.5 gap
  EXPECT_NEAR(lcal::levelTruth(lcal::truths()[4]), 5.5, 1e-9);    // cliff at a design point
  // The real noise at the sizes of fig4 for a truth crossing at 5.25.
  EXPECT_NEAR(lcal::sdLog(lcal::Noise::Real, 5.25, 5.25), 0.066, 1e-9);
  EXPECT_NEAR(lcal::sdLog(lcal::Noise::Real, 5.0, 5.25), 0.05, 0.002);
  EXPECT_NEAR(lcal::sdLog(lcal::Noise::Real, 4.75, 5.25), 0.027, 0.002);
  EXPECT_NEAR(lcal::sdLog(lcal::Noise::Real, 6.0, 5.25), 0.017, 0.001);
  EXPECT_NEAR(lcal::sdLog(lcal::Noise::Real, 10.0, 5.25), 0.010, 1e-4);
  EXPECT_NEAR(lcal::sdLog(lcal::Noise::Heavy, 10.0, 5.25), 0.05, 1e-4);
  EXPECT_GT(lcal::sdLog(lcal::Noise::Heavy, 5.25, 5.25), 0.25);
  std::printf("\n%s\n", t.str().c_str());
}

TEST(LevelCalibration, ExclusionAtFig4Rates) {
  EXPECT_EQ(lcal::excludedCount(4.75, 6), 4);
  EXPECT_EQ(lcal::excludedCount(5.0, 6), 1);
  EXPECT_EQ(lcal::excludedCount(4.75, 4), 3);
  EXPECT_EQ(lcal::excludedCount(5.0, 4), 1);
  EXPECT_EQ(lcal::excludedCount(5.0, 2), 0);
  EXPECT_EQ(lcal::excludedCount(4.9, 2), 1);
  EXPECT_EQ(lcal::excludedCount(5.5, 6), 0);
  // The highest are dropped: at 4.75 m/s of fig4 the 2 kept are the 2 lowest of the 6 drawn.
  const auto& fig4 = lcal::designs()[3];
  const auto& truth = lcal::truths()[2];
  const double ul = lcal::levelTruth(truth);
  lcal::Rng a(7), b(7);
  lcal::Data all = lcal::simulate(fig4, truth, lcal::Noise::Heavy, ul, a, /*exclude=*/false);
  lcal::Data kept = lcal::simulate(fig4, truth, lcal::Noise::Heavy, ul, b);
  std::vector<double> at475, kept475;
  for (std::size_t i = 0; i < all.u.size(); ++i)
    if (all.u[i] == 4.75) at475.push_back(all.y[i]);
  for (std::size_t i = 0; i < kept.u.size(); ++i)
    if (kept.u[i] == 4.75) kept475.push_back(kept.y[i]);
  ASSERT_EQ(at475.size(), 6u);
  ASSERT_EQ(kept475.size(), 2u);
  std::sort(at475.begin(), at475.end());
  EXPECT_EQ(kept475[0], at475[0]);
  EXPECT_EQ(kept475[1], at475[1]);
  EXPECT_EQ(kept.u.size(), all.u.size() - 5);
}

TEST(LevelCalibration, NoiseFreeSetsFromEveryDesignContainTheTruth) {
  lcal::Table t = lcal::noiseFreeTable();
  for (std::size_t ti = 0; ti < lcal::truths().size(); ++ti)
    for (std::size_t di = 0; di < lcal::designs().size(); ++di) {
      lcal::NoiseFree r = lcal::noiseFree(di, ti);
      SCOPED_TRACE(lcal::truths()[ti].key + " on " + lcal::designs()[di].key);
      // Sample variances 0 are floored at 1e-30: every velocity is still tested and classed on the
      // side of L its exact median lies on, and the set holds U_L.
      EXPECT_EQ(r.untested, 0);
      EXPECT_EQ(r.misclassified, 0);
      EXPECT_TRUE(r.contains()) << lcal::setText(r.lo, r.hi) << " against U_L = " << r.ul;
      EXPECT_TRUE(std::isfinite(r.lo) && std::isfinite(r.hi)) << "every design samples both sides";
      // The headline (sign tests) holds it too, closed or not.
      EXPECT_TRUE(r.headLo <= r.ul && r.ul <= r.headHi) << lcal::setText(r.headLo, r.headHi);
      ASSERT_TRUE(r.interpolated.has_value());
      EXPECT_GE(*r.interpolated, r.lo);
      EXPECT_LE(*r.interpolated, r.hi);
      t.rows.push_back(lcal::noiseFreeRow(r));
    }
  std::printf("\n%s\n", t.str().c_str());
}

TEST(LevelCalibration, CoverageAtTheRealNoise) {
  auto t0 = std::chrono::steady_clock::now();
  lcal::Table lt = lcal::levelTable(), gt = lcal::logisticTable();
  struct Check {
    std::string what;
    double value, bound;
  };
  std::vector<Check> checks;
  // Every (design, truth) at the real noise size, where the report claims the set's coverage.
  for (std::size_t ti = 0; ti < lcal::truths().size(); ++ti)
    for (std::size_t di = 0; di < lcal::designs().size(); ++di) {
      lcal::Cell c = lcal::runCell(di, ti, lcal::Noise::Real, kReplicates);
      lt.rows.push_back(lcal::levelRow(c));
      gt.rows.push_back(lcal::logisticRow(c));
      if (lcal::claimed(c))
        checks.push_back({"U_L coverage (" + lcal::designs()[di].key + ", " + lcal::truths()[ti].key + ")",
                          c.level.coverage(), lcal::coverageBound(c)});
    }
  std::printf("\nU_L at the real noise (R = %d)\n\n%s\nU_50 (logistic)\n\n%s\n", kReplicates, lt.str().c_str(),
              gt.str().c_str());
  // Every design has >= 2 seeds a velocity: every (design, truth) cell is claimed and checked. An
  // empty list would pass silently.
  ASSERT_EQ(checks.size(), lcal::designs().size() * lcal::truths().size());
  for (const auto& c : checks) {
    std::printf("check: %s = %.3f, needs >= %.3f\n", c.what.c_str(), c.value, c.bound);
    EXPECT_GE(c.value, c.bound) << c.what;
  }
  std::printf("runtime %.1f s\n", seconds(t0));
}
