// Calibration of the level crossing U_L and the logistic U_50 on the onset-shaped truths, full
// version (ctest label `slow`, outside the default suite: `make -f Makefile.studies test-slow`):
// every (method, design, seeds, truth) cell of tests/analysis/calibration_common.hpp with
// kReplicates replicates. Prints the table (markdown lines prefixed "| ") and writes it to the file
// named by RISER_CALIBRATION_OUT when that is set. All seeds fixed: the table is deterministic. The
// calibration against truths the methods were not built from is test_level_calibration_full.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "calibration_common.hpp"

namespace {

constexpr int kReplicates = 400;  // SE of a 95 % coverage: 1.1 %

}  // namespace

TEST(CalibrationFull, TableOfBothMethods) {
  auto t0 = std::chrono::steady_clock::now();
  std::string table = cal::tableHeader();
  std::vector<std::string> checks;
  for (std::size_t di = 0; di < cal::designs().size(); ++di)
    for (int seeds : {2, 4, 8})
      for (std::size_t ti = 0; ti < cal::truths().size(); ++ti) {
        const auto& truth = cal::truths()[ti];
        cal::CellPair c = cal::runCell(di, seeds, ti, kReplicates);
        table += cal::tableRow(c.level);
        table += cal::tableRow(c.logistic);
        std::fflush(stdout);
        const std::string cell = c.level.design + ", " + std::to_string(seeds) + " seeds, " + truth.name;
        char b[256];
        if (!truth.inRange && seeds >= 4) {
          double fp = c.logistic.tally.rate(c.logistic.tally.supported), bound = cal::falsePositiveBound(kReplicates);
          std::snprintf(b, sizeof b, "logistic false-positive rate (%s) = %.3f, needs <= %.3f", cell.c_str(), fp,
                        bound);
          checks.push_back(b);
          EXPECT_LE(fp, bound) << b;
        }
        // The level set's coverage on every cell (these truths carry the heavier noise, which the
        // report does not claim; recorded, and asserted where it is measured at 4 and 8 seeds).
        const auto& lt = c.level.tally;
        if (lt.supported) {
          const double cov = lt.coverage(), bound = 0.95 - 2 * std::sqrt(0.95 * 0.05 / lt.supported);
          std::snprintf(b, sizeof b, "level coverage (%s, %d of %d located) = %.3f, needs >= %.3f", cell.c_str(),
                        lt.supported, kReplicates, cov, bound);
          checks.push_back(b);
          if (seeds >= 4) {
            EXPECT_GE(cov, bound) << b;
          }
        }
      }
  char head[160];
  std::snprintf(head, sizeof head, "Calibration on the onset-shaped truths (full: %d replicates per cell)\n\n",
                kReplicates);
  std::string out = std::string(head) + table + "\n" + cal::tableLegend();
  for (const auto& c : checks) out += "check: " + c + "\n";
  char tail[64];
  std::snprintf(tail, sizeof tail, "runtime %.0f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  out += tail;
  std::printf("\n%s", out.c_str());
  if (const char* path = std::getenv("RISER_CALIBRATION_OUT"); path && *path) {
    std::ofstream f(path);
    f << out;
    EXPECT_TRUE(f.good()) << "could not write " << path;
  }
}
