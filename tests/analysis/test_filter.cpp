// The order parameter at a declared filter box (docs/ANALYSIS.md, "Filter"). Reference: the
// definition itself, applied independently here to the HDF5 fields of a real 40 x 200 run of the
// paper riser (`riser run`, the real step loop): solid fraction averaged and simulated-particle
// counts summed over 2 x 2 solver cells give the paper's 4 mm x 20 mm cells, on which the relative
// excess RMS is sqrt(max(mean_t(s_t - kappa m_t), 0)) / mean c with kappa = sum c / sum N.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/Filter.hpp"
#include "analysis/Metrics.hpp"
#include "core/io/DatasetNames.hpp"
#include "core/io/H5.hpp"
#include "core/util/Errors.hpp"

using namespace riser::analysis;
namespace names = riser::io::names;

namespace {

AnalysisSettings windowSettings() {
  AnalysisSettings s;
  s.developed.given = true;
  s.developed.t_discard = 0.5;
  s.developed.z_min = 0.2;
  s.developed.z_max = 1.0;
  return s;
}

//! A directory removed when the test program ends.
struct ScratchDir {
  std::string path = (std::filesystem::temp_directory_path() / ("riser_filter_" + std::to_string(::getpid()))).string();
  ScratchDir() { std::filesystem::create_directories(path); }
  ~ScratchDir() { std::filesystem::remove_all(path); }
};

//! A 1 s run of the paper riser on 40 x 200 cells (2 x 10 mm), made once for the tests below.
const std::string& fineRun() {
  static const ScratchDir scratch;
  static const std::string path = [] {
    const std::string& dir = scratch.path;
    const std::string out = dir + "/fine.h5";
    const std::string cmd = std::string(RISER_BIN) +
                            " run paper --seed 11 --set geometry.cells=[40,200] --set run.t_end=1.0"
                            " --set output.field_interval=0.05 --quiet --out " + out;
    if (std::system(cmd.c_str()) != 0) return std::string();
    return out;
  }();
  return path;
}

//! The relative excess RMS on boxes of by x bz cells, from the file's fields, written out here.
double excessOnBoxes(const std::string& file, int by, int bz, const AnalysisSettings& s) {
  const riser::h5::File f = riser::h5::File::openRead(file);
  const auto dims = f.shape(names::kSolidFraction);
  const int nz = static_cast<int>(dims[1]), ny = static_cast<int>(dims[2]);
  const double height = f.readDoubleAttribute(names::kFields, "height");
  const int my = ny / by, mz = nz / bz;
  const double boxDz = height / mz;
  const std::vector<double> times = f.readDoubles(names::kFieldTime);
  std::vector<std::vector<double>> c, n;  // per developed frame, the developed boxes
  for (std::size_t t = 0; t < times.size(); ++t) {
    if (times[t] + 1e-12 < s.developed.t_discard) continue;
    const auto sf = f.readFrame(names::kSolidFraction, t), pc = f.readFrame(names::kParticleCount, t);
    std::vector<double> ct, nt;
    for (int kz = 0; kz < mz; ++kz) {
      const double zc = (kz + 0.5) * boxDz;
      if (zc < s.developed.z_min || zc > s.developed.z_max) continue;
      for (int ky = 0; ky < my; ++ky) {
        double sc = 0, sn = 0;
        for (int iz = kz * bz; iz < (kz + 1) * bz; ++iz)
          for (int iy = ky * by; iy < (ky + 1) * by; ++iy) sc += sf[iz * ny + iy], sn += pc[iz * ny + iy];
        ct.push_back(sc / (by * bz));
        nt.push_back(sn);
      }
    }
    c.push_back(ct);
    n.push_back(nt);
  }
  double sumC = 0, sumN = 0, count = 0;
  for (std::size_t t = 0; t < c.size(); ++t)
    for (std::size_t k = 0; k < c[t].size(); ++k) sumC += c[t][k], sumN += n[t][k], ++count;
  const double meanC = sumC / count, kappa = sumC / sumN;
  double excess = 0;
  for (const auto& ct : c) {
    double st = 0, mt = 0;
    for (double v : ct) st += (v - meanC) * (v - meanC), mt += v;
    excess += st / ct.size() - kappa * mt / ct.size();
  }
  excess /= c.size();
  return std::sqrt(std::max(excess, 0.0)) / meanC;
}

}  // namespace

// The acceptance case: the 40 x 200 run at the default filter (the paper's 4 x 20 mm cell) gives
// the order parameter of its 2 x 2 blocks; with the solver's own cell as the filter, that of the
// cells; and the two differ (the box is really applied).
TEST(Filter, FineRunAtThePapersCellEqualsItsTwoByTwoBlocks) {
  const std::string& file = fineRun();
  ASSERT_FALSE(file.empty()) << "riser run failed";
  AnalysisSettings s = windowSettings();
  const RealizationMetrics boxed = computeMetrics(file, s);
  const double want = excessOnBoxes(file, 2, 2, s);
  ASSERT_GT(want, 0.0);
  EXPECT_NEAR(boxed.rms_excess_rel, want, 1e-9 * want);
  // kappa per box is four cells' worth of the particles: the floor is per box, as is the developed
  // check's particle count.
  s.filter = {0.002, 0.010, true};
  const RealizationMetrics cells = computeMetrics(file, s);
  const double wantCells = excessOnBoxes(file, 1, 1, s);
  EXPECT_NEAR(cells.rms_excess_rel, wantCells, 1e-9 * wantCells);
  EXPECT_GT(std::fabs(cells.rms_excess_rel - boxed.rms_excess_rel), 1e-3 * want);
  EXPECT_NEAR(boxed.developed.particles_per_cell, 4 * cells.developed.particles_per_cell,
              1e-9 * boxed.developed.particles_per_cell);
  // 4 x 4 cells = 8 x 40 mm: the next filter of the spectrum.
  s.filter = {0.008, 0.040, true};
  EXPECT_NEAR(computeMetrics(file, s).rms_excess_rel, excessOnBoxes(file, 4, 4, s), 1e-9);
}

// The filter spectrum of the same run: boxes of 1, 2, 4 and 8 cells a side (40 and 200 are whole
// multiples of each), each equal to the independent computation, whatever the declared filter.
TEST(Filter, TheSpectrumOfTheFineRunIsTheOrderParameterOnEachBox) {
  const std::string& file = fineRun();
  ASSERT_FALSE(file.empty()) << "riser run failed";
  const AnalysisSettings s = windowSettings();
  const RealizationMetrics m = computeMetrics(file, s);
  ASSERT_EQ(m.spectrum_cells, (std::vector<int>{1, 2, 4, 8}));
  for (std::size_t q = 0; q < m.spectrum_cells.size(); ++q) {
    const int k = m.spectrum_cells[q];
    const double want = excessOnBoxes(file, k, k, s);
    EXPECT_NEAR(m.spectrum_excess_rel[q], want, 1e-9 * std::max(want, 1e-3)) << k << " x " << k << " cells";
    EXPECT_GT(m.spectrum_dispersion[q], 0.0);
  }
  // The spectrum's 2 x 2 entry is the headline at the default (paper) filter.
  EXPECT_NEAR(m.spectrum_excess_rel[1], m.rms_excess_rel, 1e-9 * m.rms_excess_rel);
}

// A grid that does not refine the box: named with the nearest boxes it does refine; refused when
// the box was given, the solver cell when it is the default.
TEST(Filter, AGridThatDoesNotRefineTheBoxIsNamedWithTheNearestBoxes) {
  const FilterBox paper;  // 4 x 20 mm, not given
  const FilterFit fine = fitFilter(paper, 40, 200, 0.08, 2.0);
  EXPECT_TRUE(fine.fits);
  EXPECT_EQ(fine.cells, (BoxCells{2, 2}));
  const FilterFit wide = fitFilter(paper, 20, 100, 0.3, 2.0);  // 15 mm cells
  EXPECT_FALSE(wide.fits);
  EXPECT_NE(wide.problem.find("nearest boxes this grid refines: 15 x 20 mm"), std::string::npos) << wide.problem;
  EXPECT_EQ(analysisBox(paper, 20, 100, 0.3, 2.0, "spec.json"), (BoxCells{1, 1}));
  const FilterBox given{0.003, 0.02, true};
  const FilterFit odd = fitFilter(given, 30, 100, 0.08, 2.0);  // 2.667 mm cells
  EXPECT_FALSE(odd.fits);
  EXPECT_NE(odd.problem.find("2.667 x 20 mm, 5.333 x 20 mm"), std::string::npos) << odd.problem;
  try {
    analysisBox(given, 30, 100, 0.08, 2.0, "spec.json");
    ADD_FAILURE() << "a given box the grid does not refine was accepted";
  } catch (const riser::SceneError& e) {
    EXPECT_EQ(e.pointer(), "/analysis/filter");
    EXPECT_NE(std::string(e.what()).find("spec.json: /analysis/filter: the box 3 x 20 mm"), std::string::npos) << e.what();
  }
  // Whole cells per box but not whole boxes across the channel: 3 of 20 cells.
  EXPECT_FALSE(fitFilter({0.012, 0.02, true}, 20, 100, 0.08, 2.0).fits);
}

// `riser study plan` refuses a spec whose grid does not refine its filter, before anything runs:
// exit 2 naming /analysis/filter.
TEST(Filter, StudyPlanRefusesAFilterTheGridDoesNotRefine) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("riser_filter_plan_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string spec = dir + "/spec.json", err = dir + "/err.txt";
  {
    std::FILE* f = std::fopen(spec.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(R"({"name": "filter_plan", "scene": "paper", "set": {"run.t_end": 1.0},
                   "grid": {"gas.superficial_velocity": [5.0, 6.0]}, "seeds": {"count": 1},
                   "analysis": {"filter": {"width": 0.006, "height": 0.02}}})",
               f);
    std::fclose(f);
  }
  const std::string cmd = std::string(RISER_BIN) + " study plan " + spec + " --results " + dir + "/results >/dev/null 2>" + err;
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::FILE* in = std::fopen(err.c_str(), "r");
  ASSERT_NE(in, nullptr);
  char buf[2048] = {0};
  const std::size_t got = std::fread(buf, 1, sizeof buf - 1, in);
  std::fclose(in);
  const std::string text(buf, got);
  EXPECT_NE(text.find("/analysis/filter: the box 6 x 20 mm is not a whole number of solver cells"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(dir + "/results/filter_plan"));
  std::filesystem::remove_all(dir);
}
