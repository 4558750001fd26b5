// The adaptive design against the fixed 8 x 8 grid on the synthetic riser, 100 replicates (the
// 400-replicate version is test_synthetic_full.cpp, label `slow`). Targets (docs/ADAPTIVE.md):
// coverage of the final interval >= 0.92 at nominal 0.95 and >= 3x fewer core-hours than the grid
// for the same width. With 100 replicates the coverage is known to about +-0.027 (one binomial SE),
// so this fast check asks for the target less two SEs, and the cost ratio less 0.2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/adaptive/synthetic_common.hpp"

TEST(AdaptiveSynthetic, FewerCoreHoursThanTheGridForTheSameWidthWithCoverage) {
  const int R = 100;
  auto c = syn::benchmarkCase(R);
  std::printf("%s\n", c.toJson().dump(1).c_str());
  const double se = std::sqrt(0.92 * 0.08 / R);
  EXPECT_GE(c.adaptive_coverage, 0.92 - 2 * se);
  EXPECT_GE(c.adaptive_reached, 0.9);  // the width target is reached, not the budget
  EXPECT_LE(c.adaptive_width, c.grid_width);
  EXPECT_GE(c.cost_ratio, 2.8);
}
