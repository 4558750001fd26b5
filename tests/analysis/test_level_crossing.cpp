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

LevelOptions at06() {
  LevelOptions o;
  o.level = 0.6, o.confidence = 0.95, o.floor = 0.02;
  return o;
}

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

// The magnitude set (moderated t bounds of the mean log y, Bonferroni over velocities): the method
// U_L used before the sign tests, kept beside the headline for log-symmetric seeds.

TEST(MagnitudeSet, IsTheGapBetweenClassifiedNeighbours) {
  // The fig4 shape at 3 seeds with 2 % scatter: above at 5, below from 5.5.
  Data d;
  d.add(5.0, {1.30, 1.35, 1.40});
  d.add(5.5, {0.45, 0.46, 0.47});
  d.add(6.0, {0.33, 0.34, 0.345});
  d.add(7.0, {0.25, 0.255, 0.26});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  ASSERT_EQ(c.points.size(), 4u);
  EXPECT_EQ(c.points[0].mag_cls, LevelClass::Above);
  for (int j = 1; j < 4; ++j) EXPECT_EQ(c.points[j].mag_cls, LevelClass::Below) << j;
  EXPECT_DOUBLE_EQ(c.mag_lo, 5.0);
  EXPECT_DOUBLE_EQ(c.mag_hi, 5.5);
  EXPECT_NEAR(c.alpha_each, 0.05 / 4, 1e-15);
  // Three seeds a velocity: the headline's sequences test nothing (a sign test needs 6 at 2.5 %,
  // the magnitude test 5 developed seeds), so the headline is open on both sides.
  EXPECT_FALSE(std::isfinite(c.lo));
  EXPECT_FALSE(std::isfinite(c.hi));
  // The point: the antitonic fit of the medians, linear in log y between 5 and 5.5.
  ASSERT_TRUE(c.interpolated);
  const double z0 = std::log(1.35), z1 = std::log(0.46);
  EXPECT_NEAR(*c.interpolated, 5.0 + 0.5 * (z0 - std::log(0.6)) / (z0 - z1), 1e-9);
  EXPECT_FALSE(c.outside_set);
}

TEST(MagnitudeSet, OneSeedPointsAreClassifiedThroughTheVarianceModelButNeverDecideTheHeadline) {
  // 5 m/s has one developed run: the magnitude set classes it through the pooled variance model; the
  // headline never lets a lone seed decide a side.
  Data d;
  d.add(5.0, {1.33});
  d.add(5.5, {0.45, 0.47, 0.46, 0.44, 0.46, 0.45});
  d.add(6.0, {0.33, 0.34, 0.33, 0.34, 0.335, 0.33});
  d.add(7.0, {0.25, 0.26, 0.25, 0.26, 0.255, 0.25});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  ASSERT_TRUE(c.points[0].tested);
  EXPECT_EQ(c.points[0].mag_cls, LevelClass::Above);
  EXPECT_DOUBLE_EQ(c.mag_lo, 5.0);
  EXPECT_DOUBLE_EQ(c.mag_hi, 5.5);
  EXPECT_FALSE(c.points[0].sequence_tested);
  EXPECT_FALSE(std::isfinite(c.lo)) << c.lo_side.text;
  EXPECT_DOUBLE_EQ(c.hi, 5.5);
  EXPECT_EQ(c.hi_side.rule, LevelRule::Sign);
}

TEST(MagnitudeSet, NonMonotoneClassesAreNamedByTheHeadline) {
  // 6 seeds a velocity: below at 5, above at 5.5, below at 6. The upward sequence stops at 5 m/s;
  // the downward one reaches 5.5 (6 of 6 below at 6, then 6 of 6 above at 5.5 stops it).
  Data d;
  d.add(5.0, {0.30, 0.31, 0.30, 0.31, 0.30, 0.31});
  d.add(5.5, {1.30, 1.31, 1.30, 1.31, 1.30, 1.31});
  d.add(6.0, {0.30, 0.31, 0.30, 0.31, 0.30, 0.31});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  EXPECT_FALSE(std::isfinite(c.lo));
  EXPECT_DOUBLE_EQ(c.hi, 6.0);
  // The raw medians cross twice: the first-to-last crossing range says so.
  ASSERT_TRUE(c.crossing_first && c.crossing_last);
  EXPECT_LT(*c.crossing_first, 5.5);
  EXPECT_GT(*c.crossing_last, 5.5);
  bool noted = false;
  for (const auto& n : c.notes) noted = noted || n.find("cross the level 2 times") != std::string::npos;
  EXPECT_TRUE(noted);
}

// The headline: exact sign tests in two fixed sequences.

TEST(LevelCrossing, SignTestsCloseTheSetWithSixSeeds) {
  // Six seeds a velocity on a fig4 shape: 6 of 6 above L at 5 m/s (p = 1/64 < 0.025), 6 of 6 below
  // from 5.5 m/s: the set [5, 5.5], each side named with its rule and count.
  Data d;
  d.add(4.75, {1.40, 1.45, 1.38, 1.42, 1.50, 1.41});
  d.add(5.0, {1.30, 1.35, 1.40, 1.28, 1.33, 1.37});
  d.add(5.5, {0.45, 0.46, 0.47, 0.44, 0.48, 0.46});
  d.add(6.0, {0.33, 0.34, 0.345, 0.33, 0.35, 0.34});
  CriticalVelocity r = levelCriticalVelocity(d.u, d.y, d.stratum, {});
  ASSERT_TRUE(r.supported) << r.decision;
  EXPECT_DOUBLE_EQ(*r.ci_lo, 5.0);
  EXPECT_DOUBLE_EQ(*r.ci_hi, 5.5);
  const LevelCrossing& c = *r.crossing;
  EXPECT_EQ(c.lo_side.rule, LevelRule::Sign);
  EXPECT_EQ(c.hi_side.rule, LevelRule::Sign);
  EXPECT_NE(c.lo_side.text.find("6 of 6 above L"), std::string::npos) << c.lo_side.text;
  EXPECT_NEAR(c.points[1].p_above, 1.0 / 64, 1e-12);
  EXPECT_NEAR(c.alpha_side, 0.025, 1e-15);
  EXPECT_NE(r.validity.find("any distribution"), std::string::npos) << r.validity;
  ASSERT_TRUE(r.estimate);
  EXPECT_GT(*r.estimate, 5.0);
  EXPECT_LT(*r.estimate, 5.5);
}

TEST(LevelCrossing, TwoSeedsNeverDecideASide) {
  // The demo's design: 2 seeds a velocity, far from L on both sides. The headline stays open (a
  // sign test on 2 cannot reach 2.5 %); the magnitude set, which assumes log-symmetric seeds, closes.
  Data d;
  d.add(5.0, {1.40, 1.55});
  d.add(5.5, {0.45, 0.46});
  d.add(6.0, {0.33, 0.34});
  d.add(7.0, {0.25, 0.26});
  CriticalVelocity r = levelCriticalVelocity(d.u, d.y, d.stratum, {});
  EXPECT_FALSE(r.supported) << r.decision;
  EXPECT_NE(r.decision.find("no crossing located"), std::string::npos) << r.decision;
  EXPECT_NE(r.decision.find("magnitude set (log-symmetric seeds) is [5, 5.5]"), std::string::npos) << r.decision;
  ASSERT_TRUE(r.crossing->interpolated);  // the point is still read from the medians
}

TEST(LevelCrossing, ABimodalVelocityIsClassedByItsMedianNotItsLogMean) {
  // 100 seeds at 5.25 m/s: 35 on a dense branch (1.25), 65 on a dilute one (0.5). The median is
  // below L; the mean of log y is log 0.69, above it. The headline classes 5.25 below (65 of 100,
  // p = 0.0018), the magnitude set above: it estimates another number.
  Data d;
  std::vector<double> five, mix, six;
  for (int i = 0; i < 100; ++i) {
    five.push_back(1.4 + 0.001 * i);
    mix.push_back(i < 35 ? 1.25 + 0.001 * i : 0.5 + 0.001 * i);
    six.push_back(0.3 + 0.0005 * i);
  }
  for (double v : five) d.add(5.0, {v});
  for (double v : mix) d.add(5.25, {v});
  for (double v : six) d.add(6.0, {v});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.points[1].above, 35u);
  EXPECT_EQ(c.points[1].cls, LevelClass::Below);
  EXPECT_EQ(c.points[1].mag_cls, LevelClass::Above);
  EXPECT_DOUBLE_EQ(c.lo, 5.0);
  EXPECT_DOUBLE_EQ(c.hi, 5.25);
  EXPECT_DOUBLE_EQ(c.mag_lo, 5.25);
  ASSERT_TRUE(c.interpolated);
  EXPECT_LT(*c.interpolated, 5.25);
}

TEST(LevelCrossing, DenseRunsCountAboveTheLevel) {
  // At 4.75 m/s four of six runs are still choking at their end (dense) and two developed above L:
  // six of six above. Dropped, as before, the velocity would have two seeds and decide nothing.
  std::vector<double> u, y;
  std::vector<Outcome> o;
  auto add = [&](double uu, double yy, Outcome oo) { u.push_back(uu), y.push_back(yy), o.push_back(oo); };
  for (int i = 0; i < 4; ++i) add(4.75, std::nan(""), Outcome::Dense);
  add(4.75, 1.4, Outcome::Developed);
  add(4.75, 1.5, Outcome::Developed);
  for (int i = 0; i < 6; ++i) add(5.5, 0.45 + 0.01 * i, Outcome::Developed);
  add(5.5, 0.5, Outcome::Failed);  // left out
  LevelCrossing c = levelCrossing(u, y, o, at06());
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[0].dense, 4u);
  EXPECT_EQ(c.points[0].above, 6u);
  EXPECT_EQ(c.points[0].n, 2u);  // the magnitude set sees only the developed
  EXPECT_EQ(c.points[1].counted(), 6u);
  EXPECT_DOUBLE_EQ(c.lo, 4.75);
  EXPECT_DOUBLE_EQ(c.hi, 5.5);
  EXPECT_EQ(c.dense, 4u);
  // The median at 4.75 is above L: its dense runs stand just above L, the developed at their y.
  EXPECT_GT(c.points[0].median_log, std::log(0.6));
}

TEST(LevelCrossing, UnresolvedRunsAreCountedAsideWithTheSetTheyCouldGive) {
  // 5 m/s: four developed above L and two unresolved (not stationary). Counted above, the set would
  // close at 5 m/s; below, it would not: the report gives both.
  std::vector<double> u, y;
  std::vector<Outcome> o;
  auto add = [&](double uu, double yy, Outcome oo) { u.push_back(uu), y.push_back(yy), o.push_back(oo); };
  for (int i = 0; i < 4; ++i) add(5.0, 1.3 + 0.01 * i, Outcome::Developed);
  add(5.0, 0.9, Outcome::Unresolved);
  add(5.0, 0.4, Outcome::Unresolved);
  for (int i = 0; i < 6; ++i) add(5.5, 0.45 + 0.01 * i, Outcome::Developed);
  LevelCrossing c = levelCrossing(u, y, o, at06());
  EXPECT_EQ(c.unresolved, 2u);
  EXPECT_FALSE(std::isfinite(c.lo)) << c.lo_side.text;  // 4 counted: cannot reject, skipped
  EXPECT_DOUBLE_EQ(c.hi, 5.5);
  EXPECT_TRUE(c.unresolvedMatter());
  EXPECT_DOUBLE_EQ(c.lo_if_above, 5.0);
  EXPECT_FALSE(std::isfinite(c.lo_if_below));
  bool noted = false;
  for (const auto& n : c.notes) noted = noted || n.find("2 unresolved realizations (2 at 5 m/s)") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(LevelCrossing, TheMagnitudeTestDecidesOnlyWhereItIsChecked) {
  // Five developed seeds all above L at 5 m/s: the sign test cannot reject (1/32 > 0.025); the
  // magnitude test may, and the side says so. With one of the five on the other side (a straddle)
  // it may not.
  Data d;
  d.add(5.0, {1.30, 1.32, 1.35, 1.31, 1.33});
  d.add(5.5, {0.45, 0.46, 0.47, 0.44, 0.48, 0.46});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  EXPECT_TRUE(c.points[0].magnitude_allowed);
  EXPECT_DOUBLE_EQ(c.lo, 5.0);
  EXPECT_EQ(c.lo_side.rule, LevelRule::Magnitude);
  EXPECT_NE(c.lo_side.text.find("log-symmetric"), std::string::npos) << c.lo_side.text;
  CriticalVelocity r = levelCriticalVelocity(d.u, d.y, d.stratum, {});
  EXPECT_NE(r.validity.find("magnitude test at 5 m/s"), std::string::npos) << r.validity;
  Data s;
  s.add(5.0, {1.30, 1.32, 1.35, 1.31, 0.55});
  s.add(5.5, {0.45, 0.46, 0.47, 0.44, 0.48, 0.46});
  LevelCrossing cs = levelCrossing(s.u, s.y, at06());
  EXPECT_FALSE(cs.points[0].magnitude_allowed);
  EXPECT_FALSE(std::isfinite(cs.lo));
}

TEST(LevelCrossing, APointOutsideTheSetIsReportedOutsideNotClamped) {
  // 6 of 6 above L at 5 m/s (barely: 0.61-0.62) and a lone seed at 4.9 far below: the sign tests
  // skip the lone seed and give [5, 5.5]; the antitonic fit pools 4.9 with 5 below L and crosses
  // between 4.75 and 4.9, outside the set. Reported there and flagged, not moved onto 5 m/s.
  Data d;
  d.add(4.75, {1.40, 1.45, 1.38, 1.42, 1.50, 1.41});
  d.add(4.9, {0.30});
  d.add(5.0, {0.61, 0.615, 0.62, 0.612, 0.618, 0.611});
  d.add(5.5, {0.45, 0.46, 0.47, 0.44, 0.48, 0.46});
  LevelCrossing c = levelCrossing(d.u, d.y, at06());
  EXPECT_DOUBLE_EQ(c.lo, 5.0);
  EXPECT_DOUBLE_EQ(c.hi, 5.5);
  ASSERT_TRUE(c.interpolated);
  EXPECT_GT(*c.interpolated, 4.75);
  EXPECT_LT(*c.interpolated, 4.9);
  EXPECT_TRUE(c.outside_set);
  CriticalVelocity r = levelCriticalVelocity(d.u, d.y, d.stratum, {});
  EXPECT_NE(r.decision.find("outside the set"), std::string::npos) << r.decision;
}

TEST(LevelCrossing, NoiseFreeSetHoldsTheCrossingOnAnyDesign) {
  // A smooth convex curve without a kink crossing 0.6 at 5.26 m/s, 6 identical seeds a velocity: the
  // onset breakpoint's limit moves with the design, the U_L set holds the crossing on every one.
  auto m = [](double u) { return 0.15 + 0.45 * std::exp(-1.8 * (u - 5.26)); };
  const double truth = 5.26;
  const std::vector<std::vector<double>> designs = {
      {5, 5.5, 6, 7}, {5, 5.25, 6, 7}, {4.5, 5, 5.5, 6}, {4, 5, 6, 7, 8, 10}, {5, 5.75, 6.5, 7}};
  std::set<long> breakpoints;
  for (const auto& grid : designs) {
    Data d;
    for (double u : grid) d.add(u, {m(u), m(u), m(u), m(u), m(u), m(u)});
    CriticalVelocity r = levelCriticalVelocity(d.u, d.y, d.stratum, {});
    ASSERT_TRUE(r.supported && r.ci_lo && r.ci_hi) << r.decision;
    EXPECT_LE(*r.ci_lo, truth);
    EXPECT_GE(*r.ci_hi, truth);
    CriticalVelocity on = onsetCriticalVelocity(d.u, d.y, d.stratum, {});
    if (on.breakpoint) breakpoints.insert(std::lround(*on.breakpoint * 100));
  }
  EXPECT_GT(breakpoints.size(), 2u) << "the onset breakpoint should move with the design";
}

TEST(LevelCrossing, SignTestPValuesAreExact) {
  EXPECT_DOUBLE_EQ(signTestP(0, 6), 1.0);
  EXPECT_NEAR(signTestP(6, 6), 1.0 / 64, 1e-15);
  EXPECT_NEAR(signTestP(5, 6), 7.0 / 64, 1e-15);
  EXPECT_NEAR(signTestP(3, 4), 5.0 / 16, 1e-15);
  EXPECT_DOUBLE_EQ(signTestP(7, 6), 0.0);
}

// ---------------------------------------------------------------------------------------------
// The committed tables of the paper riser.

namespace {

fs::path results(const std::string& study) { return fs::path(RISER_SOURCE_DIR) / "docs" / "results" / study; }

AnalysisSettings settingsOf(const std::string& study) {
  const std::string spec = (fs::path(RISER_SOURCE_DIR) / "studies" / (study + ".json")).string();
  return studySettings(riser::layout::StudyIndex{}, spec, nlohmann::json::parse(riser::readTextFile(spec, "spec")), spec);
}

// The headline set (open sides infinite; a set never located is the whole line).
Interval levelSet(const std::vector<TableRealization>& rows, const AnalysisSettings& s) {
  auto g = thresholdsFromTable(rows, s);
  EXPECT_EQ(g.size(), 1u);
  const auto& c = g.front().uc[kUcLevel];
  return {c.ci_lo ? *c.ci_lo : -HUGE_VAL, c.ci_hi ? *c.ci_hi : HUGE_VAL};
}

// The magnitude set of the same table (log-symmetric seeds): located on every committed study.
Interval magnitudeSet(const std::vector<TableRealization>& rows, const AnalysisSettings& s) {
  auto g = thresholdsFromTable(rows, s);
  EXPECT_EQ(g.size(), 1u);
  const auto& c = *g.front().uc[kUcLevel].crossing;
  EXPECT_TRUE(std::isfinite(c.mag_lo) || std::isfinite(c.mag_hi));
  return {c.mag_lo, c.mag_hi};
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
    if (name.rfind("{", 0) == 0) {
      EXPECT_GE(i.hi - i.lo, 0.5 - 1e-9) << name;
    }
}

TEST(LevelCrossingOnFig4, CommittedStudiesOfThePaperRiserAgree) {
  // fig4, the fig6 reference law, the regime map at Q_p = 25, the convergence study's paper level and
  // the adaptive design: the same physics under the same level. Their headline sets, and their
  // magnitude sets, share a point.
  std::vector<std::pair<std::string, Interval>> sets, magnitude;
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
    magnitude.push_back({study + " " + fixed.dump(), magnitudeSet(mine, s)});
  };
  add("fig4_velocity", nlohmann::json::object());
  add("fig6_restitution_friction", {{"particles.restitution", 0.94}, {"particles.friction", 0.28}});
  add("regime_map", {{"inlet.solids_mass_flux", 25.0}});
  add("convergence_uc", {{"inlet.particles_per_step", 25}, {"numerics.dt", 0.0005}, {"geometry.cells", {20, 100}}});
  add("adaptive_threshold", nlohmann::json::object());
  expectCommonPoint(sets);
  expectCommonPoint(magnitude);
  // fig4's 6 seeds a velocity locate the headline; the 2-seed studies leave it open.
  EXPECT_TRUE(std::isfinite(sets.front().second.lo) || std::isfinite(sets.front().second.hi));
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
