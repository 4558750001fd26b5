// The adaptive design against fixed grids on the synthetic riser, 400 replicates per case (label
// `slow`: `make -f Makefile.studies test-slow`), on three shapes of the median curve (kinked,
// saturating like the real order parameter, smooth convex without a kink) and two noise sizes
// (fig4's and a heavier one). Two comparisons (docs/ADAPTIVE.md, "Benchmark"): against the 8 x 8 grid
// with the adaptive target set to the grid's median width, and against a 0.25 m/s grid (19
// velocities x 6 seeds) for a 0.25 m/s target. Asserted: the U_L set covers the truth at
// >= 0.95 - 2 SE for both designs; at fig4's noise the adaptive design spends at least 1.5x fewer
// core-hours for a set no wider than the grid's (measured 1.7-2.3x with the sign-test set).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/adaptive/synthetic_common.hpp"

using Shape = riser::adaptive::SyntheticRiser::Shape;

TEST(AdaptiveSyntheticFull, CoverageAndCostOnEveryShape) {
  const int R = 400;
  const double se = std::sqrt(0.95 * 0.05 / R);
  std::string table =
      "| shape | noise | grid | target [m/s] | grid core-h | grid width | grid coverage | adaptive core-h | "
      "adaptive width | adaptive coverage | reached target | cost ratio |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const std::pair<Shape, const char*> shapes[] = {
      {Shape::Kinked, "kinked"}, {Shape::Saturating, "saturating"}, {Shape::Smooth, "smooth convex"}};
  for (const auto& [shape, name] : shapes)
    for (bool real : {true, false})
      for (int fine = 0; fine < 2; ++fine) {
        auto c = fine ? syn::benchmarkCase(R, shape, real, 19, 6, 0.25) : syn::benchmarkCase(R, shape, real);
        char row[512];
        std::snprintf(row, sizeof row, "| %s | %s | %s | %s | %.3f | %.3g | %.4f | %.3f | %.3g | %.4f | %.3f | %.2f |\n",
                      name, real ? "fig4's" : "heavy", fine ? "19 x 6" : "8 x 8",
                      fine ? "0.25" : "grid's median", c.grid_core_hours, c.grid_width, c.grid_coverage,
                      c.adaptive_core_hours, c.adaptive_width, c.adaptive_coverage, c.adaptive_reached, c.cost_ratio);
        table += row;
        EXPECT_GE(c.grid_coverage, 0.95 - 2 * se) << name << (real ? " real" : " heavy") << (fine ? " fine" : "");
        EXPECT_GE(c.adaptive_coverage, 0.95 - 2 * se) << name << (real ? " real" : " heavy") << (fine ? " fine" : "");
        // At fig4's noise the design must be cheaper for a set no wider than the grid's; at the
        // heavier noise the cost is reported, not asserted (there the 0.25 m/s grid ends at 0.5 m/s
        // while the design reaches 0.25, so the two are not equally precise).
        if (real) {
          EXPECT_GT(c.cost_ratio, 1.5) << name << (fine ? " fine" : "");
          EXPECT_LE(c.adaptive_width, c.grid_width) << name << (fine ? " fine" : "");
        }
      }
  std::printf("%s", table.c_str());
}
