// The slow calibration of U_L's headline set (label `slow`): every cell at R = 2000, and the sweep of
// `unstable.magnitude_min_seeds` (2-6) that chose its default. With RISER_CALIBRATION_OUT set it
// writes the Markdown tables of docs/results/calibration.md's headline section there.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "median_calibration_common.hpp"

TEST(MedianCalibrationFull, EveryCellAndTheMinimumSeeds) {
  constexpr int R = 2000;
  std::string out = "### Headline set and magnitude set, R = " + std::to_string(R) + "\n\n" + mcal::tableHead();
  for (std::size_t di = 0; di < mcal::designs().size(); ++di)
    for (std::size_t ti = 0; ti < mcal::truths().size(); ++ti) {
      const mcal::Cell c = mcal::runCell(di, ti, R);
      out += mcal::tableRow(c);
      EXPECT_GE(c.headline.coverage(), mcal::bound(c.headline)) << mcal::designs()[di].key << ", " << mcal::truths()[ti].key;
    }
  out += "\n### The minimum seeds for a tested velocity and the magnitude test (R = 1000; default 5)\n\n"
         "| magnitude_min_seeds | design | truth | coverage (SE) | closed | mean width | magnitude sides |\n"
         "|---:|---|---|---|---:|---:|---:|\n";
  for (std::size_t k : {2, 3, 4, 5, 6})
    for (std::size_t di = 0; di < mcal::designs().size(); ++di)
      for (std::size_t ti = 0; ti < mcal::truths().size(); ++ti) {
        const mcal::Cell c = mcal::runCell(di, ti, 1000, k);
        out += "| " + std::to_string(k) + " | " + mcal::designs()[di].key + " | " + mcal::truths()[ti].key + " | " +
               mcal::num(c.headline.coverage()) + " (" + mcal::num(c.headline.se()) + ") | " +
               mcal::num(c.headline.closedShare(), "%.2f") + " | " + mcal::num(c.headline.meanWidth(), "%.3g") + " | " +
               mcal::num(static_cast<double>(c.magnitudeSides) / c.headline.replicates, "%.2f") + " |\n";
      }
  std::printf("%s\n", out.c_str());
  if (const char* path = std::getenv("RISER_CALIBRATION_OUT")) std::ofstream(path) << out;
}
