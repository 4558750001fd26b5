// The level crossing U_L (analysis/LevelCrossing.hpp): the antitonic fit, the classes and the set on
// constructed data, and, on the committed per-realization tables of the paper riser's studies
// (docs/results/*/realizations.csv), the acceptance of the estimand: sets from different designs of
// the same physics overlap. Coverage over simulated designs: test_level_calibration*.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "analysis/Analyze.hpp"
#include "analysis/CriticalVelocity.hpp"
#include "analysis/LevelCrossing.hpp"
#include "analysis/Study.hpp"
#include "analysis/ThresholdTable.hpp"
#include "core/util/Errors.hpp"
#include "core/util/TextFile.hpp"

using namespace riser::analysis;
namespace fs = std::filesystem;

namespace {

struct Data {
  std::vector<double> u, y;
  std::vector<int> stratum;
  void add(double uu, std::initializer_list<double> ys) {
    for (double v : ys) u.push_back(uu), y.push_back(v), stratum.push_back(static_cast<int>(u.size()));
  }
};

LevelOptions at06() { return {0.6, 0.95, 0.02}; }

}  // namespace

TEST(Antitonic, PoolsAdjacentViolators) {
  // 3, 1, 2 with equal weights: 1 and 2 violate, pooled to 1.5.
  auto f = antitonic({3, 1, 2, 0}, {1, 1, 1, 1});
  ASSERT_EQ(f.size(), 4u);
  EXPECT_DOUBLE_EQ(f[0], 3);
  EXPECT_DOUBLE_EQ(f[1], 1.5);
  EXPECT_DOUBLE_EQ(f[2], 1.5);
  EXPECT_DOUBLE_EQ(f[3], 0);
  // Weights pull the pooled value toward the heavier point.
  auto g = antitonic({1, 2}, {3, 1});
  EXPECT_DOUBLE_EQ(g[0], 1.25);
  EXPECT_DOUBLE_EQ(g[1], 1.25);
}

TEST(LevelCrossing, SetIsTheGapBetweenClassifiedNeighbours) {
  // The fig4 shape at 3 seeds with 2 % scatter: above at 5, below from 5.5.
  Data d;
  d.add(5.0, {1.30, 1.35, 1.40});
  d.add(5.5, {0.45, 0.46, 0.47});
  d.add(6.0, {0.33, 0.34, 0.345});
  d.add(7.0, {0.25, 0.255, 0.26});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  ASSERT_EQ(c.points.size(), 4u);
  EXPECT_EQ(c.points[0].cls, LevelClass::Above);
  for (int j = 1; j < 4; ++j) EXPECT_EQ(c.points[j].cls, LevelClass::Below) << j;
  EXPECT_DOUBLE_EQ(c.lo, 5.0);
  EXPECT_DOUBLE_EQ(c.hi, 5.5);
  ASSERT_TRUE(c.interpolated);
  // Linear in log y between the two means: log 0.6 lies at this fraction of the way.
  const double z0 = std::log(std::cbrt(1.30 * 1.35 * 1.40)), z1 = std::log(std::cbrt(0.45 * 0.46 * 0.47));
  EXPECT_NEAR(*c.interpolated, 5.0 + 0.5 * (z0 - std::log(0.6)) / (z0 - z1), 1e-9);
  EXPECT_NEAR(c.alpha_each, 0.05 / 4, 1e-15);
}

TEST(LevelCrossing, AmbiguousVelocityWidensTheSetToWholeGaps) {
  // Median right at the level at 5.25 (the real fig4 point): the set spans both gaps around it.
  Data d;
  d.add(5.0, {1.30, 1.35, 1.40});
  d.add(5.25, {0.57, 0.60, 0.64});
  d.add(5.5, {0.45, 0.46, 0.47});
  d.add(6.0, {0.33, 0.34, 0.345});
  CriticalVelocity r = levelCriticalVelocity(d.u, d.y, d.stratum, {});
  ASSERT_TRUE(r.supported) << r.decision;
  EXPECT_DOUBLE_EQ(*r.ci_lo, 5.0);
  EXPECT_DOUBLE_EQ(*r.ci_hi, 5.5);
  EXPECT_NE(r.decision.find("ambiguous at U = 5.25"), std::string::npos) << r.decision;
  EXPECT_NE(r.decision.find("interpolated"), std::string::npos) << r.decision;
  EXPECT_EQ(r.brief()["range_kind"], "set");
}

TEST(LevelCrossing, OpenSidesBeyondTheSampledRange) {
  Data below;
  below.add(6.0, {0.33, 0.34});
  below.add(7.0, {0.25, 0.255});
  below.add(8.0, {0.18, 0.181});
  CriticalVelocity r = levelCriticalVelocity(below.u, below.y, below.stratum, {});
  ASSERT_TRUE(r.supported) << r.decision;
  EXPECT_FALSE(r.ci_lo.has_value());
  EXPECT_DOUBLE_EQ(*r.ci_hi, 6.0);
  EXPECT_FALSE(r.estimate.has_value()) << "no interpolated point in an open set";
  Data above;
  above.add(4.5, {1.5, 1.6});
  above.add(5.0, {1.3, 1.35});
  CriticalVelocity a = levelCriticalVelocity(above.u, above.y, above.stratum, {});
  ASSERT_TRUE(a.supported) << a.decision;
  EXPECT_DOUBLE_EQ(*a.ci_lo, 5.0);
  EXPECT_FALSE(a.ci_hi.has_value());
}

TEST(LevelCrossing, OneSeedPointsAreClassifiedThroughTheVarianceModel) {
  // 5 m/s has one developed run (the others choked): its variance comes from the pooled model.
  Data d;
  d.add(5.0, {1.33});
  d.add(5.5, {0.45, 0.47});
  d.add(6.0, {0.33, 0.34});
  d.add(7.0, {0.25, 0.26});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  ASSERT_TRUE(c.points[0].tested);
  EXPECT_EQ(c.points[0].n, 1u);
  EXPECT_GT(c.points[0].df, 0);
  EXPECT_EQ(c.points[0].cls, LevelClass::Above);
  EXPECT_DOUBLE_EQ(c.lo, 5.0);
  EXPECT_DOUBLE_EQ(c.hi, 5.5);
  // Every point with one seed: no variance information, nothing is classified.
  Data single;
  single.add(5.0, {1.33});
  single.add(6.0, {0.33});
  CriticalVelocity r = levelCriticalVelocity(single.u, single.y, single.stratum, {});
  EXPECT_FALSE(r.supported);
  EXPECT_NE(r.decision.find("one seed"), std::string::npos) << r.decision;
}

TEST(LevelCrossing, NoiseFreeSetHoldsTheCrossingOnAnyDesign) {
  // A smooth convex curve without a kink crossing 0.6 at 5.26 m/s: the onset breakpoint's limit moves
  // with the design, the U_L set holds the crossing on every one.
  auto m = [](double u) { return 0.15 + 0.45 * std::exp(-1.8 * (u - 5.26)); };
  const double truth = 5.26;
  const std::vector<std::vector<double>> designs = {
      {5, 5.5, 6, 7}, {5, 5.25, 6, 7}, {4.5, 5, 5.5, 6}, {4, 5, 6, 7, 8, 10}, {5, 5.75, 6.5, 7}};
  std::set<long> breakpoints;
  for (const auto& grid : designs) {
    Data d;
    for (double u : grid) d.add(u, {m(u), m(u)});
    CriticalVelocity r = levelCriticalVelocity(d.u, d.y, d.stratum, {});
    ASSERT_TRUE(r.supported && r.ci_lo && r.ci_hi) << r.decision;
    EXPECT_LE(*r.ci_lo, truth);
    EXPECT_GE(*r.ci_hi, truth);
    CriticalVelocity on = onsetCriticalVelocity(d.u, d.y, d.stratum, {});
    if (on.breakpoint) breakpoints.insert(std::lround(*on.breakpoint * 100));
  }
  EXPECT_GT(breakpoints.size(), 2u) << "the onset breakpoint should move with the design";
}

TEST(LevelCrossing, NonMonotoneClassesAreNamed) {
  Data d;
  d.add(5.0, {0.30, 0.31});
  d.add(5.5, {1.30, 1.31});
  d.add(6.0, {0.30, 0.31});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  EXPECT_DOUBLE_EQ(c.lo, 5.5);
  EXPECT_DOUBLE_EQ(c.hi, 6.0);
  ASSERT_EQ(c.violations.size(), 1u);
  EXPECT_NE(c.violations[0].find("U = 5 m/s"), std::string::npos) << c.violations[0];
}

// ---------------------------------------------------------------------------------------------
// The committed tables of the paper riser.

namespace {

fs::path results(const std::string& study) { return fs::path(RISER_SOURCE_DIR) / "docs" / "results" / study; }

AnalysisSettings settingsOf(const std::string& study) {
  const std::string spec = (fs::path(RISER_SOURCE_DIR) / "studies" / (study + ".json")).string();
  return studySettings(nlohmann::json::object(), spec, nlohmann::json::parse(riser::readTextFile(spec, "spec")), spec);
}

Interval levelSet(const std::vector<TableRealization>& rows, const AnalysisSettings& s) {
  auto g = thresholdsFromTable(rows, s);
  EXPECT_EQ(g.size(), 1u);
  const auto& c = g.front().uc[kUcLevel];
  EXPECT_TRUE(c.supported) << c.decision;
  return {c.ci_lo ? *c.ci_lo : -HUGE_VAL, c.ci_hi ? *c.ci_hi : HUGE_VAL};
}

std::vector<TableRealization> only(const std::vector<TableRealization>& rows, const std::set<double>& u) {
  std::vector<TableRealization> out;
  for (const auto& r : rows)
    if (u.count(r.u)) out.push_back(r);
  return out;
}

void expectCommonPoint(const std::vector<std::pair<std::string, Interval>>& sets) {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  for (const auto& [name, i] : sets) lo = std::max(lo, i.lo), hi = std::min(hi, i.hi);
  std::string all;
  for (const auto& [name, i] : sets) all += name + " [" + std::to_string(i.lo) + ", " + std::to_string(i.hi) + "] ";
  EXPECT_LE(lo, hi) << "the U_L sets have no point in common: " << all;
}

}  // namespace

TEST(LevelCrossingOnFig4, SubsetsOfTheSameRunsAgree) {
  // The onset fit gave three disjoint 95 % intervals on these subsets (5.59, 5.38, 5.80); U_L's sets
  // must share a point, and so must the adaptive-shaped subset's and the full design's.
  const auto s = settingsOf("fig4_velocity");
  const auto rows = readRealizationsTable(results("fig4_velocity") / "realizations.csv", s.velocity_key);
  std::vector<std::pair<std::string, Interval>> sets = {
      {"full", levelSet(rows, s)},
      {"{5, 5.5, 6, 7}", levelSet(only(rows, {5, 5.5, 6, 7}), s)},
      {"{5, 5.25, 6, 7}", levelSet(only(rows, {5, 5.25, 6, 7}), s)},
      {"{5, 5.75, 6.5, 7}", levelSet(only(rows, {5, 5.75, 6.5, 7}), s)},
      {"adaptive-shaped {5, 5.25, 6, 7, 8, 10}", levelSet(only(rows, {5, 5.25, 6, 7, 8, 10}), s)},
      {"without 4.75", levelSet(only(rows, {5, 5.25, 5.5, 5.75, 6, 6.25, 6.5, 7, 8, 10}), s)}};
  expectCommonPoint(sets);
  // On 4 velocities the set is never narrower than the gap that holds the crossing.
  for (const auto& [name, i] : sets)
    if (name.rfind("{", 0) == 0) EXPECT_GE(i.hi - i.lo, 0.5 - 1e-9) << name;
}

TEST(LevelCrossingOnFig4, CommittedStudiesOfThePaperRiserAgree) {
  // fig4, the fig6 reference law, the regime map at Q_p = 25, the convergence study's paper level and
  // the adaptive design: the same physics under the same level.
  std::vector<std::pair<std::string, Interval>> sets;
  auto add = [&](const std::string& study, const nlohmann::json& fixed) {
    const auto s = settingsOf(study);
    auto rows = readRealizationsTable(results(study) / "realizations.csv", s.velocity_key);
    std::vector<TableRealization> mine;
    for (const auto& r : rows) {
      bool match = true;
      for (auto it = fixed.begin(); it != fixed.end(); ++it) match = match && r.fixed.value(it.key(), nlohmann::json()) == *it;
      if (match) mine.push_back(r);
    }
    ASSERT_FALSE(mine.empty()) << study;
    sets.push_back({study + " " + fixed.dump(), levelSet(mine, s)});
  };
  add("fig4_velocity", nlohmann::json::object());
  add("fig6_restitution_friction", {{"particles.restitution", 0.94}, {"particles.friction", 0.28}});
  add("regime_map", {{"inlet.solids_mass_flux", 25.0}});
  add("convergence_uc", {{"inlet.particles_per_step", 25}, {"numerics.dt", 0.0005}, {"geometry.cells", {20, 100}}});
  add("adaptive_threshold", nlohmann::json::object());
  expectCommonPoint(sets);
}

TEST(ThresholdTable, BadTableNamesTheFileAndLine) {
  const fs::path dir = fs::temp_directory_path() / "riser_threshold_table_test";
  fs::create_directories(dir);
  {
    std::ofstream o(dir / "bad.csv");
    o << "id,point_id,seed_index,seed,gas.superficial_velocity,velocity,order_parameter,developed\n"
         "a,p,0,1,5.0,5.0,0.4,true\n"
         "b,p,1,2,5.0,5.0,zero,true\n";
  }
  try {
    readRealizationsTable(dir / "bad.csv", "gas.superficial_velocity");
    FAIL() << "expected a SceneError";
  } catch (const riser::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("order_parameter"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
