// Calibration of the U_c estimators, full version (ctest label `slow`, outside the default suite:
// `make -f Makefile.studies test-slow`): every (method, design, seeds, truth) cell of
// tests/analysis/calibration_common.hpp with kReplicates replicates and the default 199 null
// resamples. Prints the table (markdown lines prefixed "| ") and writes it to the file named by
// RISER_CALIBRATION_OUT when that is set. All seeds fixed: the table is deterministic.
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
  const int nullResamples = riser::analysis::UcOptions{}.null_resamples;
  std::string table = cal::tableHeader();
  std::vector<std::string> checks;
  for (std::size_t di = 0; di < cal::designs().size(); ++di)
    for (int seeds : {2, 4, 8})
      for (std::size_t ti = 0; ti < cal::truths().size(); ++ti) {
        const auto& truth = cal::truths()[ti];
        cal::CellPair c = cal::runCell(di, seeds, ti, kReplicates, nullResamples);
        table += cal::tableRow(c.onset);
        table += cal::tableRow(c.logistic);
        std::fflush(stdout);
        const std::string cell = c.onset.design + ", " + std::to_string(seeds) + " seeds, " + truth.name;
        char b[256];
        if (!truth.kink && seeds >= 4) {
          double fp = c.onset.tally.rate(c.onset.tally.supported), bound = cal::falsePositiveBound(kReplicates);
          std::snprintf(b, sizeof b, "onset false-positive rate (%s) = %.3f, needs <= %.3f", cell.c_str(), fp, bound);
          checks.push_back(b);
          EXPECT_LE(fp, bound) << b;
        }
        if (c.onset.design == "dense" && truth.kink && truth.uc == 5.5 && seeds >= 4) {
          double cov = c.onset.tally.supported ? c.onset.tally.coverage() : 0.0;
          std::snprintf(b, sizeof b, "onset coverage (%s, %d of %d supported) = %.3f, needs >= 0.92", cell.c_str(),
                        c.onset.tally.supported, kReplicates, cov);
          checks.push_back(b);
          EXPECT_GE(cov, 0.92) << b;
        }
      }
  char head[160];
  std::snprintf(head, sizeof head, "Calibration (full: %d replicates per cell, null_resamples %d)\n\n", kReplicates,
                nullResamples);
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
