// The order parameter corrected for the finite number of simulated particles, and the
// developed-state check, on realization files whose particle counts are drawn from known laws.
// Reference: a cell's solid fraction is c = kappa N with N Poisson for a homogeneous suspension, so
// var(c) = kappa mean(c) (docs/ANALYSIS.md, "Order parameter"): the dispersion index is 1 and the
// excess RMS 0; a structured field lambda(cell) adds var over cells of kappa lambda exactly.
#include <gtest/gtest.h>
#include <gsl/gsl_randist.h>

#include <cmath>

#include "analysis/Metrics.hpp"
#include "analysis/Stats.hpp"
#include "analysis/Study.hpp"
#include "support_synthetic.hpp"

using namespace riser::analysis;

namespace {

AnalysisSettings developedSettings() {
  AnalysisSettings s;
  s.developed.given = true;
  s.developed.t_discard = 0.0;
  s.developed.z_min = 0.0;
  s.developed.z_max = 2.0;
  return s;
}

//! A realization whose simulated-particle counts are Poisson with mean `lambda(iz, iy)` per cell,
//! N_IN scaling the mean (and kappa shrinking with it, as alpha does), fresh counts per frame.
synth::Run poissonRun(std::function<double(int, int)> lambda, double nInScale, unsigned long seed, int frames = 60) {
  synth::Run r;
  r.ny = 20;
  r.nz = 50;
  for (int t = 0; t < frames; ++t) r.times.push_back(0.05 * t);
  const double kappa = 2e-4 / nInScale;
  auto counts = std::make_shared<std::vector<double>>(static_cast<std::size_t>(frames) * r.nz * r.ny);
  Rng rng(seed);
  for (int t = 0; t < frames; ++t)
    for (int iz = 0; iz < r.nz; ++iz)
      for (int iy = 0; iy < r.ny; ++iy)
        (*counts)[(static_cast<std::size_t>(t) * r.nz + iz) * r.ny + iy] =
            gsl_ran_poisson(rng.get(), lambda(iz, iy) * nInScale);
  const int nz = r.nz, ny = r.ny;
  r.count = [counts, nz, ny](int t, int iz, int iy) { return (*counts)[(static_cast<std::size_t>(t) * nz + iz) * ny + iy]; };
  r.field = [counts, nz, ny, kappa](int t, int iz, int iy) {
    return kappa * (*counts)[(static_cast<std::size_t>(t) * nz + iz) * ny + iy];
  };
  return r;
}

RealizationMetrics metricsOf(const synth::Run& r, const AnalysisSettings& s = developedSettings()) {
  synth::TempDir tmp;
  std::string path = (tmp.path / "r.h5").string();
  synth::writeRealization(path, r);
  return computeMetrics(path, s);
}

}  // namespace

TEST(OrderParameter, HomogeneousSuspensionSitsOnTheSamplingFloor) {
  // 30 simulated particles per cell: the raw relative RMS is the floor 1/sqrt(30) = 0.18, all noise.
  RealizationMetrics m = metricsOf(poissonRun([](int, int) { return 30.0; }, 1.0, 3));
  EXPECT_NEAR(m.rms_rel, 1 / std::sqrt(30.0), 0.01);
  EXPECT_NEAR(m.dispersion_index, 1.0, 0.03);
  EXPECT_LT(m.rms_excess_rel, 0.03);
  EXPECT_NEAR(m.kappa, 2e-4, 1e-12);
  EXPECT_NEAR(m.developed.particles_per_cell, 30.0, 0.2);
  EXPECT_GT(m.dispersion_index_se, 0.0);
}

TEST(OrderParameter, ExcessOfAStructuredFieldDoesNotMoveWithNIn) {
  // A steady wall profile plus a dense band: lambda varies over cells with a known relative spread.
  auto lambda = [](int iz, int iy) { return 20.0 * (1.0 + 0.8 * (iy < 2 || iy > 17) + 1.5 * (iz > 20 && iz < 26)); };
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int iz = 0; iz < 50; ++iz)
    for (int iy = 0; iy < 20; ++iy) {
      sum += lambda(iz, iy);
      sum2 += lambda(iz, iy) * lambda(iz, iy);
      ++n;
    }
  const double mean = sum / n, relSpread = std::sqrt(sum2 / n - mean * mean) / mean;
  double previousD = 0;
  for (double scale : {1.0, 2.0, 4.0}) {  // N_IN 25, 50, 100
    RealizationMetrics m = metricsOf(poissonRun(lambda, scale, 7 + static_cast<unsigned long>(scale)));
    EXPECT_NEAR(m.rms_excess_rel, relSpread, 0.03 * relSpread) << "N_IN scale " << scale;
    EXPECT_NEAR(m.rms_profile_rel, relSpread, 0.05 * relSpread) << "N_IN scale " << scale;
    EXPECT_LT(m.rms_fluct_excess_rel, 0.05) << "no temporal structure beyond Poisson";
    // The raw RMS carries the floor, which shrinks as N_IN grows; D grows in proportion to N_IN.
    EXPECT_GT(m.rms_rel, m.rms_excess_rel);
    EXPECT_GT(m.dispersion_index, previousD * 1.5);
    previousD = m.dispersion_index;
  }
}

TEST(OrderParameter, EmptyRegionIsNotDevelopedNotStable) {
  // Solids below the analysed region (the choked riser): the region holds no particles.
  auto r = poissonRun([](int iz, int) { return iz < 10 ? 40.0 : 0.0; }, 1.0, 5);
  AnalysisSettings s = developedSettings();
  s.developed.z_min = 0.5;
  RealizationMetrics m = metricsOf(r, s);
  EXPECT_EQ(m.developed.particles_per_cell, 0.0);
  const DevelopedVerdict v = developedVerdict(m, s.check);
  std::string why = v.text();
  EXPECT_NE(why.find("simulated particles per developed cell"), std::string::npos) << why;
  EXPECT_TRUE(v.has(DevelopedFailure::TooFewParticles));
  EXPECT_FALSE(v);
}

TEST(DevelopedCheck, FlagsFewParticlesDriftAccumulationAndChoking) {
  AnalysisSettings s = developedSettings();
  // Few particles per cell.
  EXPECT_NE(developedVerdict(metricsOf(poissonRun([](int, int) { return 4.0; }, 1.0, 1)), s.check).text().find("particles per"),
            std::string::npos);
  // A hold-up rising through the window (filling): the second half holds 60 % more.
  {
    auto r = poissonRun([](int, int) { return 30.0; }, 1.0, 2);
    auto base = r.count;
    r.count = [base](int t, int iz, int iy) { return std::round(base(t, iz, iy) * (1.0 + 0.02 * t)); };
    r.field = [base](int t, int iz, int iy) { return 2e-4 * std::round(base(t, iz, iy) * (1.0 + 0.02 * t)); };
    const DevelopedVerdict v = developedVerdict(metricsOf(r), s.check);
    std::string why = v.text();
    EXPECT_NE(why.find("not stationary: hold-up"), std::string::npos) << why;
    EXPECT_TRUE(v.has(DevelopedFailure::NotStationary));
    EXPECT_FALSE(v.has(DevelopedFailure::Choking));
  }
  // Series over the window: the domain keeps 30 % of what enters (accumulating), or 80 % falls out of
  // the bottom (choking).
  for (int kind = 0; kind < 2; ++kind) {
    auto r = poissonRun([](int, int) { return 30.0; }, 1.0, 3);
    for (int k = 0; k <= 10; ++k) {
      long long inj = 1000 * k, dom = kind == 0 ? 300 * k : 100, bot = kind == 0 ? 100 * k : 800 * k;
      if (kind == 1 && k == 0) dom = 0;
      r.series_time.push_back(0.3 * k);
      r.injected.push_back(inj);
      r.in_domain.push_back(dom);
      r.left_bottom.push_back(bot);
      r.left_top.push_back(inj - dom - bot);
    }
    const DevelopedVerdict v = developedVerdict(metricsOf(r), s.check);
    std::string why = v.text();
    EXPECT_NE(why.find(kind == 0 ? "accumulating" : "choking"), std::string::npos) << why;
    // The kind says the same as the text, which is what adaptive's choking rule reads.
    EXPECT_EQ(v.has(DevelopedFailure::Accumulating), kind == 0) << why;
    EXPECT_EQ(v.has(DevelopedFailure::Choking), kind == 1) << why;
  }
  // A steady realization passes.
  const DevelopedVerdict steady = developedVerdict(metricsOf(poissonRun([](int, int) { return 30.0; }, 1.0, 4)), s.check);
  EXPECT_EQ(steady.text(), "");
  EXPECT_TRUE(steady.passed());
}

TEST(DevelopedCheck, SlowWanderingOfAnUnstableRunIsNotADrift) {
  // Strongly correlated hold-up (AR(1) with a 2 s memory over a 3 s window) but no trend: the
  // halves' z uses each half's effective sample size, so this is not flagged as a drift.
  int flagged = 0;
  for (unsigned long seed = 0; seed < 20; ++seed) {
    Rng rng(100 + seed);
    std::vector<double> level(60);
    double x = 0;
    for (auto& v : level) {
      x = 0.975 * x + rng.gaussian(0.05);
      v = std::exp(0.3 * x);
    }
    auto r = poissonRun([](int, int) { return 30.0; }, 1.0, 200 + seed);
    auto base = r.count;
    r.count = [base, level](int t, int iz, int iy) { return std::round(base(t, iz, iy) * level[t]); };
    r.field = [base, level](int t, int iz, int iy) { return 2e-4 * std::round(base(t, iz, iy) * level[t]); };
    if (developedVerdict(metricsOf(r), AnalysisSettings().check).has(DevelopedFailure::NotStationary)) ++flagged;
  }
  std::printf("correlated stationary hold-up flagged as drifting in %d of 20\n", flagged);
  EXPECT_LE(flagged, 3);
}
