// The adaptive design against the fixed 8 x 8 grid on the synthetic riser, 400 replicates (label
// `slow`: `make -f Makefile.studies test-slow`). The targets of docs/ADAPTIVE.md, as measured:
// final-interval coverage >= 0.92 at nominal 0.95, and >= 3x fewer core-hours than the grid for
// the same width (the design's target width is the grid's median width).
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/adaptive/synthetic_common.hpp"

TEST(AdaptiveSyntheticFull, CoverageAndCostRatioMeetTheTargets) {
  auto c = syn::benchmarkCase(400);
  std::printf("%s\n", c.toJson().dump(1).c_str());
  EXPECT_GE(c.adaptive_coverage, 0.92);
  EXPECT_GE(c.adaptive_reached, 0.95);
  EXPECT_LE(c.adaptive_width, c.grid_width);
  EXPECT_GE(c.cost_ratio, 3.0);
}
