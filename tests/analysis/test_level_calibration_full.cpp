// Calibration of the level crossing U_L and the logistic U_50, full version (ctest label `slow`,
// outside the default suite: `ctest -L slow -R level`): every (design, truth, noise) cell of
// tests/analysis/level_calibration_common.hpp with kReplicates replicates, the noise-free design
// invariance, and the per-velocity validity of the one-sided bounds on the cells where the set is
// most exposed. Prints Markdown tables (lines starting "| ") and writes them to the file named by
// RISER_CALIBRATION_OUT when that is set. All seeds fixed: the output is deterministic.
// docs/results/calibration.md publishes it.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "level_calibration_common.hpp"

using lcal::num;

namespace {

constexpr int kReplicates = 2000;  // SE of a 95 % coverage: 0.005; bound misses at alpha_each: ~9 expected

//! The cells whose per-velocity bounds are tabulated in full.
bool detailed(const lcal::Cell& c) {
  const std::string& d = lcal::designs()[c.design].key;
  const std::string& t = lcal::truths()[c.truth].key;
  return (t == "edge" && (d == "fig4 11x6" || d == "dense 12x4" || d == "{5,5.25,6,7}x6" || d == "adaptive 6")) ||
         (t == "saturating" && d == "demo 4x2");
}

}  // namespace

TEST(LevelCalibrationFull, TablesOfUlAndU50) {
  auto t0 = std::chrono::steady_clock::now();
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line,
                "Level-crossing calibration (full): R = %d replicates per (design, truth, noise) cell, seeds from "
                "kSeedBase = %llu (splitmix64 of design, truth, noise, replicate); L = %g, confidence 0.95.\n\n",
                kReplicates, static_cast<unsigned long long>(lcal::kSeedBase), lcal::kLevel);
  out += line;
  out += "Designs (exclusion of the highest y at fig4's rates):\n\n" + lcal::designList() + "\nTruths:\n\n";
  for (const auto& t : lcal::truths()) {
    std::snprintf(line, sizeof line, "- %s: %s; U_L = U_50 = %.4f m/s\n", t.key.c_str(), t.formula.c_str(),
                  lcal::levelTruth(t));
    out += line;
  }

  // Design invariance: every noise-free truth on every design.
  lcal::Table nf = lcal::noiseFreeTable();
  int nfFail = 0;
  for (std::size_t ti = 0; ti < lcal::truths().size(); ++ti)
    for (std::size_t di = 0; di < lcal::designs().size(); ++di) {
      lcal::NoiseFree r = lcal::noiseFree(di, ti);
      nf.rows.push_back(lcal::noiseFreeRow(r));
      const bool ok = r.contains() && r.misclassified == 0 && r.untested == 0;
      nfFail += ok ? 0 : 1;
      EXPECT_TRUE(ok) << lcal::truths()[ti].key << " on " << lcal::designs()[di].key << ": set "
                      << lcal::setText(r.lo, r.hi) << ", U_L " << r.ul << ", misclassified " << r.misclassified;
    }
  out += "\n### Noise-free: the U_L set, the interpolated point and the onset breakpoint per design\n\n" + nf.str();

  // Coverage.
  // One U_L and one U_50 table per noise size.
  std::vector<lcal::Table> lts = {lcal::levelTable(), lcal::levelTable()},
                           gts = {lcal::logisticTable(), lcal::logisticTable()};
  lcal::Table bt = lcal::boundTable();
  // Cells below 0.95 - 2 SE (either method) again without the exclusion, same draws.
  lcal::Table xt{{"design", "truth", "noise", "method", "coverage with exclusion (SE)", "without (SE)",
                  "supported with / without"},
                 {false, false, false, false, false, false, false},
                 {}};
  std::vector<std::string> checks;
  double minReal = 1, minHeavy = 1;
  for (lcal::Noise n : {lcal::Noise::Real, lcal::Noise::Heavy})
    for (std::size_t ti = 0; ti < lcal::truths().size(); ++ti)
      for (std::size_t di = 0; di < lcal::designs().size(); ++di) {
        lcal::Cell c = lcal::runCell(di, ti, n, kReplicates);
        const std::size_t ni = n == lcal::Noise::Real ? 0 : 1;
        lts[ni].rows.push_back(lcal::levelRow(c));
        gts[ni].rows.push_back(lcal::logisticRow(c));
        if (detailed(c)) lcal::boundRows(c, bt);
        (n == lcal::Noise::Real ? minReal : minHeavy) = std::min(n == lcal::Noise::Real ? minReal : minHeavy,
                                                                 c.level.coverage());
        if (lcal::claimed(c)) {
          const double bound = lcal::coverageBound(c);
          std::snprintf(line, sizeof line, "U_L coverage (%s, %s, %s) = %.4f, needs >= %.4f%s",
                        lcal::designs()[di].key.c_str(), lcal::truths()[ti].key.c_str(), lcal::noiseName(n),
                        c.level.coverage(), bound, c.level.coverage() >= bound ? "" : "  FAILS");
          checks.push_back(line);
          EXPECT_GE(c.level.coverage(), bound) << line;
        } else if (c.level.coverage() < lcal::coverageBound(c)) {
          std::snprintf(line, sizeof line, "not claimed: U_L coverage (%s, %s, %s) = %.4f < 0.95 - 2 SE = %.4f",
                        lcal::designs()[di].key.c_str(), lcal::truths()[ti].key.c_str(), lcal::noiseName(n),
                        c.level.coverage(), lcal::coverageBound(c));
          checks.push_back(line);
        }
        const bool lowLogistic = c.logistic.supported > 0 && c.logistic.coverage() < 0.95 - 2 * c.logistic.coverageSe();
        if (lowLogistic) {
          std::snprintf(line, sizeof line, "U_50 coverage (%s, %s, %s) = %.4f (%d supported) < 0.95 - 2 SE = %.4f",
                        lcal::designs()[di].key.c_str(), lcal::truths()[ti].key.c_str(), lcal::noiseName(n),
                        c.logistic.coverage(), c.logistic.supported, 0.95 - 2 * c.logistic.coverageSe());
          checks.push_back(line);
        }
        if (lowLogistic || c.level.coverage() < lcal::coverageBound(c)) {
          lcal::Cell w = lcal::runCell(di, ti, n, kReplicates, true, /*exclude=*/false);
          auto cov = [](double p, double se) { return num(p, "%.3f") + " (" + num(se, "%.3f") + ")"; };
          if (c.level.coverage() < lcal::coverageBound(c))
            xt.rows.push_back({lcal::designs()[di].key, lcal::truths()[ti].key, lcal::noiseName(n), "U_L",
                               cov(c.level.coverage(), c.level.coverageSe()),
                               cov(w.level.coverage(), w.level.coverageSe()), "-"});
          if (lowLogistic)
            xt.rows.push_back({lcal::designs()[di].key, lcal::truths()[ti].key, lcal::noiseName(n), "U_50",
                               cov(c.logistic.coverage(), c.logistic.coverageSe()),
                               cov(w.logistic.coverage(), w.logistic.coverageSe()),
                               num(c.logistic.rate(c.logistic.supported), "%.2f") + " / " +
                                   num(w.logistic.rate(w.logistic.supported), "%.2f")});
        }
        std::fflush(stdout);
      }
  for (std::size_t ni = 0; ni < 2; ++ni)
    out += std::string("\n### U_L, ") + (ni ? "heavy" : "real") + " noise: coverage of the true U_L by the set [A, B]\n\n" +
           lts[ni].str();
  for (std::size_t ni = 0; ni < 2; ++ni)
    out += std::string("\n### U_50, ") + (ni ? "heavy" : "real") +
           " noise (Firth logistic, unstable when y > L): coverage of the true U_50 by the interval or bracket\n\n" +
           gts[ni].str();
  out += "\n### Per-velocity one-sided bounds of the most exposed cells\n\n" + bt.str();
  out += "\n### Cells below 0.95 - 2 SE, again without the exclusion (same draws)\n\n" +
         (xt.rows.empty() ? std::string("none\n") : xt.str());
  out += "\n";
  for (const auto& c : checks) out += "check: " + c + "\n";
  std::snprintf(line, sizeof line,
                "lowest U_L coverage: real noise %.4f, heavy noise %.4f; noise-free sets not holding U_L: %d\n",
                minReal, minHeavy, nfFail);
  out += line;
  std::snprintf(line, sizeof line, "runtime %.0f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  out += line;
  std::printf("\n%s", out.c_str());
  if (const char* path = std::getenv("RISER_CALIBRATION_OUT"); path && *path) {
    std::ofstream f(path);
    f << out;
    EXPECT_TRUE(f.good()) << "could not write " << path;
  }
}
