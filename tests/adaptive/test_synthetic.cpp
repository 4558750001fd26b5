// The adaptive design against the fixed 8 x 8 grid on the synthetic riser (kinked truth, fig4's
// noise), 100 replicates (the 400-replicate set over three shapes and two noise sizes is
// test_synthetic_full.cpp, label `slow`, which asserts the cost ratio at fig4's noise as this does).
// Measured there for this case (docs/ADAPTIVE.md, with the sign-test U_L set: six seeds per new
// velocity): the U_L set covers 1.0 for both designs, and the adaptive design needs 1.70x fewer
// core-hours for a narrower median set (0.55 against 0.64 m/s). With 100 replicates the coverage is
// known to about +-0.022 (one binomial SE at 0.95), so this fast check asks for 0.95 less two SEs,
// and a cost ratio of at least 1.5.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/adaptive/synthetic_common.hpp"

TEST(AdaptiveSynthetic, FewerCoreHoursThanTheGridForTheSameWidthWithCoverage) {
  const int R = 100;
  auto c = syn::benchmarkCase(R, riser::adaptive::SyntheticRiser::Shape::Kinked, /*realNoise=*/true);
  std::printf("%s\n", c.toJson().dump(1).c_str());
  const double se = std::sqrt(0.95 * 0.05 / R);
  EXPECT_GE(c.adaptive_coverage, 0.95 - 2 * se);
  EXPECT_GE(c.adaptive_reached, 0.9);  // the width target is reached, not the budget
  EXPECT_LE(c.adaptive_width, c.grid_width);
  EXPECT_GE(c.cost_ratio, 1.5);
}
