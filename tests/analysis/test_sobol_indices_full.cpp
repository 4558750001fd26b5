// Coverage of the Sobol' indices' bootstrap intervals, full version (ctest label `slow`): the
// Ishigami and g functions plus Gaussian noise (seed share 20 %, r = 2 seeds), 1000 bootstrap
// resamples. Measured: the bootstrap-t (default), percentile and BCa intervals on a Monte Carlo base
// at N = 256 over 1000 replicates. Asserted: the bootstrap-t on a Monte Carlo base at N = 1024 and
// on a digitally shifted Sobol' base at N = 512, 200 replicates each, every statistic >= 0.95 - 3 SE
// and their mean >= 0.95 - 2 SE (the multiplicity argument of test_sobol_indices.cpp). At N = 256
// the Ishigami S1 interval undercovers (0.93, its per-row terms carry x3^8): docs/SENSITIVITY.md.
// The table it prints is that document's. The fast version is test_sobol_indices.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "sobol_common.hpp"

using namespace riser::analysis;
using namespace riser::sampling;
using namespace sobtest;

namespace {

struct Cell {
  DesignKind kind;
  std::size_t rows;
  int replicates;
  BootstrapMethod method;
  bool asserted;
};

const char* methodName(BootstrapMethod m) {
  switch (m) {
    case BootstrapMethod::Percentile: return "percentile";
    case BootstrapMethod::BCa: return "BCa";
    case BootstrapMethod::Studentized: return "bootstrap-t";
  }
  return "?";
}

}  // namespace

TEST(SobolIndicesFull, CoverageTable) {
  const std::vector<Cell> cells = {
      {DesignKind::MonteCarlo, 256, 1000, BootstrapMethod::Studentized, false},
      {DesignKind::MonteCarlo, 1024, 200, BootstrapMethod::Studentized, true},
      {DesignKind::Sobol, 512, 200, BootstrapMethod::Studentized, true},
      {DesignKind::MonteCarlo, 256, 1000, BootstrapMethod::Percentile, false},
      {DesignKind::MonteCarlo, 256, 1000, BootstrapMethod::BCa, false},
  };
  for (const Problem& p : {ishigami(), gFunction()}) {
    for (const Cell& cell : cells) {
      const auto t0 = std::chrono::steady_clock::now();
      SobolSettings s;
      s.resamples = 1000;
      s.method = cell.method;
      const CoverageCell c = coverage(p, cell.kind, cell.rows, 2, cell.replicates, s);
      const double se = std::sqrt(0.95 * 0.05 / cell.replicates);
      const double bound = 0.95 - 3 * se;
      double lowest = 1;
      for (std::size_t q = 0; q < c.stats.size(); ++q) lowest = std::min(lowest, c.share(q));
      char head[160];
      std::snprintf(head, sizeof head, "| %s | %s | %zu | %s | %d | %.3f | %.3f |", p.name.c_str(),
                    designKindName(cell.kind), cell.rows, methodName(cell.method), cell.replicates, bound, lowest);
      std::printf("%s%s  (%.0f s)\n", head, coverageLine("", c).c_str(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      // Interval width against the spread of the estimates: mean width / (2 x 1.96 x sd).
      std::string widths = "    width/(3.92 sd):";
      for (std::size_t q = 0; q < c.stats.size(); ++q) {
        char b[48];
        std::snprintf(b, sizeof b, " %s=%.2f", c.stats[q].name.c_str(), c.width[q] / (3.92 * c.sd[q]));
        widths += b;
      }
      std::printf("%s\n", widths.c_str());
      double sum = 0;
      int m = 0;
      for (std::size_t q = 0; q < c.stats.size(); ++q)
        if (c.stats[q].name.find('|') == std::string::npos) sum += c.share(q), ++m;  // the Var(Y) ones
      std::printf("    mean coverage %.3f\n", sum / m);
      if (!cell.asserted) continue;
      for (std::size_t q = 0; q < c.stats.size(); ++q)
        EXPECT_GE(c.share(q), bound) << head << " " << c.stats[q].name << " truth " << c.stats[q].truth << " bias "
                                     << c.bias[q] << " sd " << c.sd[q];
      EXPECT_GE(sum / m, 0.95 - 2 * se) << head;
    }
  }
}
