// Calibration of U_L's headline set (sign tests in fixed sequence) on truths it was not built from:
// bimodal seeds straddling L, heavy tails, lone seeds beside U_L, dense runs that end undeveloped
// (tests/analysis/median_calibration_common.hpp). Every (design, truth) cell with R = 400; the
// magnitude set (the log-mean method) on the same tables beside it. The slow version with R = 2000
// and the minimum-seeds sweep writes docs/results/calibration.md's section.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "median_calibration_common.hpp"

namespace {

constexpr int kReplicates = 400;

}  // namespace

TEST(MedianCalibration, TargetsAreTheMedianCrossing) {
  for (const auto& t : mcal::truths()) {
    SCOPED_TRACE(t.key);
    const double ul = mcal::target(t);
    EXPECT_NEAR(t.probAbove(ul), 0.5, 1e-9);
    EXPECT_GT(ul, 4.9);
    EXPECT_LT(ul, 5.6);
    // Non-increasing in U (the estimand assumes a monotone median).
    for (double u = 4.0; u < 8.0; u += 0.01) EXPECT_GE(t.probAbove(u) + 1e-12, t.probAbove(u + 0.01)) << u;
    // The simulated share above L at U_L is 1/2 (the sampler and the formula agree).
    mcal::Rng rng(7);
    int above = 0, counted = 0;
    for (int i = 0; i < 20000; ++i) {
      mcal::Draw d = t.draw(ul, rng, ul);
      if (d.outcome == mcal::Outcome::Unresolved) continue;
      ++counted;
      above += d.outcome == mcal::Outcome::Dense || d.y > mcal::kLevel;
    }
    EXPECT_NEAR(static_cast<double>(above) / counted, 0.5, 0.015);
  }
  // The mixture's log-mean crossing is not its median's: the magnitude set targets another number.
  const auto& mix = mcal::truths()[0];
  auto meanLog = [&](double u) {
    const double q = 1.0 / (1.0 + std::exp((u - 5.2) / 0.12));
    return q * std::log(1.25) + (1 - q) * std::log(mcal::baseline(u));
  };
  double lo = 4, hi = 7;
  for (int i = 0; i < 100; ++i) ((meanLog(0.5 * (lo + hi)) > std::log(mcal::kLevel)) ? lo : hi) = 0.5 * (lo + hi);
  EXPECT_GT(std::fabs(0.5 * (lo + hi) - mcal::target(mix)), 0.04);
}

TEST(MedianCalibration, HeadlineCoversOnEveryCell) {
  std::string table = mcal::tableHead();
  int checks = 0;
  for (std::size_t di = 0; di < mcal::designs().size(); ++di)
    for (std::size_t ti = 0; ti < mcal::truths().size(); ++ti) {
      const mcal::Cell c = mcal::runCell(di, ti, kReplicates);
      table += mcal::tableRow(c);
      const std::string what = mcal::designs()[di].key + ", " + mcal::truths()[ti].key;
      EXPECT_GE(c.headline.coverage(), mcal::bound(c.headline)) << what;
      ++checks;
      if (mcal::designs()[di].key == "demo 4x2") {
        // Two seeds per velocity never decide a side: the set stays open, by construction.
        EXPECT_EQ(c.headline.closed, 0) << what;
      }
      if (mcal::designs()[di].key == "0.1 grid x60") {
        // Where the seeds suffice it still closes: closed in >= 80 % of tables, mean width <= 0.6 m/s.
        EXPECT_GE(c.headline.closedShare(), 0.80) << what;
        EXPECT_LE(c.headline.meanWidth(), 0.6) << what;
        checks += 2;
      }
    }
  std::printf("\nU_L headline and magnitude sets, R = %d\n\n%s\n", kReplicates, table.c_str());
  EXPECT_EQ(checks, static_cast<int>((mcal::designs().size() + 2) * mcal::truths().size()));
}
