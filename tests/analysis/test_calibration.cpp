// Calibration of the level crossing U_L and the logistic U_50 on the onset-shaped truths of
// tests/analysis/calibration_common.hpp, fast version (default suite): every (method, design, seeds,
// truth) cell at a few replicates, more where it asserts; the units invariance and the separation
// brackets of the logistic method; and the whole pipeline (realization files -> analyzeStudy) on a
// small replicated synthetic study. The full version with >= 400 replicates per cell is
// test_calibration_full.cpp (ctest label `slow`); the calibration against truths the methods were
// not built from is test_level_calibration*.cpp. All seeds fixed.
#include <gtest/gtest.h>

#include <gsl/gsl_randist.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/Settings.hpp"
#include "analysis/Study.hpp"
#include "calibration_common.hpp"
#include "core/util/Hash.hpp"
#include "support_synthetic.hpp"

using namespace riser::analysis;
using cal::num;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr int kFewReplicates = 40;   // cells that are only printed
constexpr int kAssertReplicates = 200;  // cells that carry an assertion

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(Calibration, FastTableOfBothMethods) {
  auto t0 = std::chrono::steady_clock::now();
  std::string table = cal::tableHeader();
  struct Check {
    std::string what;
    double value, bound;
    bool lower;  // true: value >= bound required
  };
  std::vector<Check> checks;
  for (std::size_t di = 0; di < cal::designs().size(); ++di)
    for (int seeds : {2, 4, 8})
      for (std::size_t ti = 0; ti < cal::truths().size(); ++ti) {
        const auto& truth = cal::truths()[ti];
        const bool assertFp = !truth.inRange && seeds >= 4;
        const bool assertCoverage = truth.kink && truth.uc == 5.5 && seeds >= 4;
        const int R = (assertFp || assertCoverage) ? kAssertReplicates : kFewReplicates;
        cal::CellPair c = cal::runCell(di, seeds, ti, R);
        table += cal::tableRow(c.level);
        table += cal::tableRow(c.logistic);
        const std::string cell = c.level.design + ", " + std::to_string(seeds) + " seeds, " + truth.name;
        if (assertFp)
          checks.push_back({"logistic false-positive rate (" + cell + ")",
                            c.logistic.tally.rate(c.logistic.tally.supported), cal::falsePositiveBound(R), false});
        if (assertCoverage)
          for (const cal::Cell* m : {&c.level, &c.logistic}) {
            // One-sided binomial test of coverage >= 0.95: the SE at the bound itself. U_L's set is
            // the whole line where it locates nothing (4 seeds: the sign tests need 6), so its
            // coverage is over every replicate; U_50's over the supported ones.
            const bool level = m == &c.level;
            const int n = level ? m->tally.replicates : m->tally.supported;
            const double se = n ? std::sqrt(0.95 * 0.05 / n) : 0.0;
            const double cov =
                level ? static_cast<double>(m->tally.covered + m->tally.replicates - m->tally.supported) / n
                      : (n ? m->tally.coverage() : 0.0);
            checks.push_back({m->method + " coverage (" + cell + ", " + std::to_string(n) +
                                  (level ? " replicates" : " supported") + "; bound 0.95 - 2 SE at 0.95)",
                              cov, 0.95 - 2 * se, true});
          }
      }
  std::printf("\nCalibration on the onset-shaped truths (fast: %d replicates per cell, %d where asserted)\n\n%s\n%s\n",
              kFewReplicates, kAssertReplicates, table.c_str(), cal::tableLegend().c_str());
  // The cells that carry an assertion, counted from the truth table itself: a false-positive check
  // per truth crossing below the range, two coverage checks per kinked truth at 5.5, at 4 and 8
  // seeds on each design. An empty list would pass silently.
  std::size_t expected = 0;
  for (const auto& t : cal::truths()) expected += (!t.inRange ? 1 : 0) + (t.kink && t.uc == 5.5 ? 2 : 0);
  expected *= 2 * cal::designs().size();
  ASSERT_GT(expected, 0u);
  ASSERT_EQ(checks.size(), expected);
  for (const auto& c : checks) {
    std::printf("check: %s = %.3f, %s %.3f\n", c.what.c_str(), c.value, c.lower ? "needs >=" : "needs <=", c.bound);
    if (c.lower) EXPECT_GE(c.value, c.bound) << c.what;
    else EXPECT_LE(c.value, c.bound) << c.what;
  }
  std::printf("runtime %.1f s\n", seconds(t0));
}

namespace {

//! A replicate of the dense design (4 seeds, U_c = 5.5) whose logistic data overlap (no separation)
//! and give a supported estimate with a finite interval: the first such replicate, deterministic.
cal::Data overlappingLogisticData() {
  const auto& d = cal::designs()[1];
  const auto& t = cal::truths()[0];
  for (int rep = 0; rep < 1000; ++rep) {
    Rng rng(cal::cellSeed(1, 4, 0, rep) + 77);
    cal::Data x = cal::simulate(d, 4, t, rng);
    if (separation(x.u, x.unstable).separated) continue;
    CriticalVelocity r = logisticCriticalVelocity(x.u, x.unstable, x.stratum, {});
    if (r.supported && r.estimate && r.ci_lo && r.ci_hi) return x;
  }
  ADD_FAILURE() << "no overlapping replicate found";
  return {};
}

std::vector<double> scaled(const std::vector<double>& u, double s) {
  std::vector<double> out;
  for (double v : u) out.push_back(v * s);
  return out;
}

}  // namespace

TEST(Calibration, LogisticDoesNotDependOnTheUnitsOfU) {
  cal::Data x = overlappingLogisticData();
  ASSERT_FALSE(x.u.empty());
  LogisticFit ms = fitLogistic(x.u, x.unstable);
  CriticalVelocity rm = logisticCriticalVelocity(x.u, x.unstable, x.stratum, {});
  ASSERT_TRUE(ms.ok) << ms.why;
  ASSERT_TRUE(rm.supported && rm.estimate && rm.ci_lo && rm.ci_hi) << rm.decision;
  std::printf("m/s: p = %.6g, LR = %.6g, U_c = %.6g [%.6g, %.6g]\n", ms.p_value, ms.lr_stat, *rm.estimate, *rm.ci_lo,
              *rm.ci_hi);
  for (double scale : {100.0, 0.01}) {  // cm/s, hm/s
    std::vector<double> us = scaled(x.u, scale);
    LogisticFit l = fitLogistic(us, x.unstable);
    CriticalVelocity r = logisticCriticalVelocity(us, x.unstable, x.stratum, {});
    ASSERT_TRUE(l.ok) << l.why;
    std::printf("x%g: p = %.6g, LR = %.6g, U_c = %.6g m/s\n", scale, l.p_value, l.lr_stat,
                r.estimate ? *r.estimate / scale : std::nan(""));
    EXPECT_NEAR(l.p_value, ms.p_value, 1e-6 * ms.p_value) << "scale " << scale;
    EXPECT_NEAR(l.lr_stat, ms.lr_stat, 1e-6 * ms.lr_stat) << "scale " << scale;
    EXPECT_NEAR(l.u50 / scale, ms.u50, 1e-6 * ms.u50) << "scale " << scale;
    ASSERT_EQ(r.supported, rm.supported) << r.decision;
    ASSERT_TRUE(r.estimate && r.ci_lo && r.ci_hi) << r.decision;
    EXPECT_NEAR(*r.estimate / scale, *rm.estimate, 1e-6 * *rm.estimate) << "scale " << scale;
    EXPECT_NEAR(*r.ci_lo / scale, *rm.ci_lo, 1e-6 * *rm.ci_lo) << "scale " << scale;
    EXPECT_NEAR(*r.ci_hi / scale, *rm.ci_hi, 1e-6 * *rm.ci_hi) << "scale " << scale;
    EXPECT_NEAR(r.fit["p_value"].get<double>(), rm.fit["p_value"].get<double>(), 1e-6 * ms.p_value);
  }
}

namespace {

struct Labelled {
  std::vector<double> u;
  std::vector<int> y, stratum;
};
//! Every realization at U <= lastUnstable unstable, at U >= firstStable stable; at `mixed` (if set)
//! the first seed unstable and the others stable.
Labelled labelled(const std::vector<double>& grid, int seeds, double lastUnstable, std::optional<double> mixed) {
  Labelled l;
  for (std::size_t j = 0; j < grid.size(); ++j)
    for (int s = 0; s < seeds; ++s) {
      l.u.push_back(grid[j]);
      int v = grid[j] <= lastUnstable ? 1 : 0;
      if (mixed && grid[j] == *mixed) v = s == 0 ? 1 : 0;
      l.y.push_back(v);
      l.stratum.push_back(static_cast<int>(j));
    }
  return l;
}

}  // namespace

TEST(Calibration, LogisticCompleteSeparationGivesTheGridGap) {
  const auto& coarse = cal::designs()[0].u;
  const auto& dense = cal::designs()[1].u;
  struct Case {
    const std::vector<double>* grid;
    int seeds;
    double lastUnstable, lo, hi;
  };
  for (Case c : {Case{&coarse, 2, 5.0, 5.0, 6.0}, Case{&coarse, 4, 5.0, 5.0, 6.0}, Case{&coarse, 2, 4.0, 4.0, 5.0},
                 Case{&dense, 2, 5.25, 5.25, 5.5}, Case{&dense, 4, 4.75, 4.75, 5.0}}) {
    Labelled l = labelled(*c.grid, c.seeds, c.lastUnstable, std::nullopt);
    Separation s = separation(l.u, l.y);
    EXPECT_TRUE(s.separated && s.complete);
    CriticalVelocity r = logisticCriticalVelocity(l.u, l.y, l.stratum, {});
    SCOPED_TRACE(std::to_string(c.seeds) + " seeds, unstable up to " + std::to_string(c.lastUnstable) + ": " +
                 r.decision);
    EXPECT_TRUE(r.supported);
    EXPECT_FALSE(r.estimate.has_value());
    EXPECT_FALSE(r.ci_lo.has_value());
    EXPECT_FALSE(r.ci_hi.has_value());
    ASSERT_TRUE(r.bracket_lo && r.bracket_hi);
    EXPECT_EQ(*r.bracket_lo, c.lo);
    EXPECT_EQ(*r.bracket_hi, c.hi);
    EXPECT_NE(r.decision.find("complete separation"), std::string::npos);
    EXPECT_TRUE(r.toJson()["estimate"].is_null());
  }
}

TEST(Calibration, LogisticQuasiCompleteSeparationBracketsTheNeighbours) {
  const auto& coarse = cal::designs()[0].u;
  const auto& dense = cal::designs()[1].u;
  struct Case {
    const std::vector<double>* grid;
    int seeds;
    double lastUnstable, mixed, lo, hi;
  };
  for (Case c : {Case{&coarse, 2, 4.0, 5.0, 4.0, 6.0}, Case{&coarse, 4, 4.0, 5.0, 4.0, 6.0},
                 Case{&dense, 2, 5.25, 5.5, 5.25, 5.75}, Case{&dense, 4, 5.0, 5.25, 5.0, 5.5}}) {
    Labelled l = labelled(*c.grid, c.seeds, c.lastUnstable, c.mixed);
    Separation s = separation(l.u, l.y);
    EXPECT_TRUE(s.separated && !s.complete);
    CriticalVelocity r = logisticCriticalVelocity(l.u, l.y, l.stratum, {});
    SCOPED_TRACE(std::to_string(c.seeds) + " seeds, mixed at " + std::to_string(c.mixed) + ": " + r.decision);
    EXPECT_TRUE(r.supported);
    EXPECT_FALSE(r.estimate.has_value());
    ASSERT_TRUE(r.bracket_lo && r.bracket_hi);
    EXPECT_EQ(*r.bracket_lo, c.lo);
    EXPECT_EQ(*r.bracket_hi, c.hi);
    EXPECT_NE(r.decision.find("quasi-complete"), std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// The whole pipeline: per replicate a study directory of realization files written from the model
// (each cell's solid fraction kappa N with N Poisson about a lognormal structure of relative sd
// y, so the relative excess RMS the analysis recovers is y), then analyzeStudy.

namespace {

constexpr int kPipelineReplicates = 30;
constexpr int kPipelineSeeds = 4;
constexpr double kKappa = 1e-4;   // solid fraction per simulated particle
constexpr double kMeanC = 0.02;   // mean solid fraction: 200 simulated particles per cell

json pipelineIndex() {
  return {{"name", "cal"},
          {"program_version", "test"},
          {"grid_keys", {"gas.superficial_velocity"}},
          {"points", json::array()},
          {"realizations", json::array()}};
}

//! Writes one replicate's study into `dir` and returns its index; `drawn` gets each realization's y.
json writeStudy(const fs::path& dir, const cal::Truth& truth, int rep, std::map<std::string, double>& drawn) {
  const auto& d = cal::designs()[1];
  fs::create_directories(dir / "runs");
  json index = pipelineIndex();
  Rng rng(cal::cellSeed(7, kPipelineSeeds, 0, rep) + 3);
  for (std::size_t k = 0; k < d.u.size(); ++k) {
    double u = d.u[k];
    std::string pid = riser::hex16(riser::fnv1a64("p" + std::to_string(k)));
    std::string sh = riser::hex16(riser::fnv1a64("scene" + std::to_string(k)));
    index["points"].push_back({{"point_id", pid}, {"values", {{"gas.superficial_velocity", u}}}, {"scene_hash", sh}});
    for (int si = 0; si < kPipelineSeeds; ++si) {
      std::string id = riser::hex16(riser::fnv1a64(pid + std::to_string(si)));
      long long seed = 1000 + 10 * static_cast<long long>(k) + si;
      json e = {{"id", id}, {"point_id", pid}, {"seed_index", si}, {"seed", seed},
                {"values", {{"gas.superficial_velocity", u}}}, {"scene_hash", sh},
                {"path", "runs/" + id + ".h5"}, {"status", "done"}};
      synth::Run r;
      r.ny = 10;
      r.nz = 40;
      r.scene_hash = sh;
      r.seed = seed;
      for (int t = 0; t <= 12; ++t) r.times.push_back(0.05 * t);
      // Steady mass balance over the window: nothing accumulates, little falls out of the bottom.
      for (int t = 0; t <= 6; ++t) {
        r.series_time.push_back(0.1 * t);
        r.injected.push_back(5000 + 1000LL * t);
        r.in_domain.push_back(5000);
        r.left_top.push_back(990LL * t);
        r.left_bottom.push_back(10LL * t);
      }
      const double y = cal::muTruth(truth, u) * std::exp(rng.gaussian(cal::sdLog(truth, u)));
      drawn[id] = y;
      const double s2 = std::log1p(y * y);  // lognormal multiplier of relative sd y, mean 1
      const std::size_t cells = r.times.size() * r.nz * r.ny;
      auto counts = std::make_shared<std::vector<double>>(cells);
      for (auto& n : *counts) {
        double m = std::exp(std::sqrt(s2) * rng.gaussian(1.0) - s2 / 2);
        n = static_cast<double>(gsl_ran_poisson(rng.get(), kMeanC / kKappa * m));
      }
      const int ny = r.ny, nz = r.nz;
      r.count = [counts, ny, nz](int t, int iz, int iy) { return (*counts)[(t * nz + iz) * ny + iy]; };
      r.field = [counts, ny, nz](int t, int iz, int iy) { return kKappa * (*counts)[(t * nz + iz) * ny + iy]; };
      synth::writeRealization((dir / e["path"].get<std::string>()).string(), r);
      index["realizations"].push_back(e);
    }
  }
  std::ofstream(dir / "index.json") << index.dump(1);
  return index;
}

}  // namespace

TEST(Calibration, WholePipelineFromRealizationFiles) {
  auto t0 = std::chrono::steady_clock::now();
  const cal::Truth& truth = cal::truths()[0];  // U_c = 5.5: U_L = U_50 = 5.10
  // 4 seeds a velocity: below the sign test's 6, so the headline's sides come from the magnitude
  // test where its check holds (4 developed seeds on one side of L), through the spec's key.
  json analysis = {{"bootstrap", {{"resamples", 100}, {"seed", 11}}},
                   {"unstable", {{"magnitude_min_seeds", 4}}}};
  json developed = {{"t_discard", 0.2}, {"z_min", 0.4}, {"z_max", 1.8}};
  AnalysisSettings settings = parseSettings(analysis, developed, "calibration");
  ASSERT_EQ(settings.unstable.metric, "rms_excess_relative");
  ASSERT_EQ(settings.unstable.magnitude_min_seeds, 4u);
  cal::Tally level, logistic;
  const double target = cal::logisticTruth(truth);
  std::vector<double> logRatio;  // log(recovered / drawn y) per realization
  int undeveloped = 0, realizations = 0;
  std::vector<std::string> undevelopedWhy;
  for (int rep = 0; rep < kPipelineReplicates; ++rep) {
    synth::TempDir tmp;
    fs::path dir = tmp.path / "cal";
    std::map<std::string, double> drawn;
    json index = writeStudy(dir, truth, rep, drawn);
    std::ostringstream log;
    StudyResult res = analyzeStudy(dir.string(), riser::layout::parseStudyIndex(index, (dir / "index.json").string()), settings, log,
                                   /*withVariants=*/false);
    ASSERT_EQ(res.groups.size(), 1u);
    ASSERT_EQ(res.excluded.size(), 0u) << res.excluded.front().reason;
    undeveloped += static_cast<int>(res.counts.undeveloped);
    for (const auto& inc : res.included)
      if (!inc.developed)
        undevelopedWhy.push_back("U = " + num(inc.velocity, "%g") + ": " + inc.developed.text());
    realizations += static_cast<int>(res.counts.included);
    const auto& uc = res.groups[0].uc;
    ASSERT_EQ(uc.size(), 3u);
    ASSERT_EQ(uc[kUcLevel].method, Estimator::Level);
    ASSERT_EQ(uc[kUcLogistic].method, Estimator::Logistic);
    level.add(uc[kUcLevel], target);
    logistic.add(uc[kUcLogistic], target);
    // The order parameter the analysis recovers from the files against the y they were drawn with.
    for (const auto& inc : res.included) {
      EXPECT_NEAR(inc.metrics.kappa, kKappa, 1e-9 * kKappa);
      ASSERT_TRUE(drawn.count(inc.entry.id));
      if (inc.metrics.rms_excess_rel > 0) logRatio.push_back(std::log(inc.metrics.rms_excess_rel / drawn[inc.entry.id]));
    }
  }
  std::printf("\nrecovered / drawn order parameter: median %.4f, 2.5 %% %.4f, 97.5 %% %.4f (%zu realizations)\n",
              std::exp(quantile(logRatio, 0.5)), std::exp(quantile(logRatio, 0.025)),
              std::exp(quantile(logRatio, 0.975)), logRatio.size());
  cal::Cell co{"level", "dense", truth.name, kPipelineSeeds, target, true, level};
  cal::Cell cl{"logistic", "dense", truth.name, kPipelineSeeds, target, true, logistic};
  std::printf("\nWhole pipeline (realization files -> analyzeStudy), %d replicates, %d of %d realizations not "
              "developed\n\n%s%s%s\n%s",
              kPipelineReplicates, undeveloped, realizations, cal::tableHeader().c_str(), cal::tableRow(co).c_str(),
              cal::tableRow(cl).c_str(), cal::tableLegend().c_str());
  for (const auto& why : undevelopedWhy) std::printf("not developed: %s\n", why.c_str());
  // Fixed before the run: most replicates locate the crossing, and the level sets cover the true
  // U_L at 0.95 within two binomial SEs at that bound.
  EXPECT_GT(level.rate(level.supported), 0.5);
  if (level.supported) {
    double se = std::sqrt(0.95 * 0.05 / level.supported);
    std::printf("check: pipeline level coverage = %.3f (%d supported), needs >= %.3f\n", level.coverage(),
                level.supported, 0.95 - 2 * se);
    EXPECT_GE(level.coverage(), 0.95 - 2 * se);
  }
  std::printf("runtime %.1f s\n", seconds(t0));
}
