// The sequential design's decisions (adaptive/Design.hpp, docs/ADAPTIVE.md "The rule"): each phase
// on hand-made outcomes, the stopping rules, failures and choking as data, and determinism.
#include <gtest/gtest.h>

#include "adaptive/Design.hpp"
#include "adaptive/Synthetic.hpp"

using riser::adaptive::Decision;
using riser::adaptive::decide;
using riser::adaptive::Outcome;
using riser::adaptive::Phase;
using riser::adaptive::StopReason;
using riser::analysis::CriticalVelocity;
using riser::ensemble::AdaptiveDesign;
using riser::ensemble::DesignPoint;

namespace {

AdaptiveDesign design() {
  AdaptiveDesign d;
  d.enabled = true;
  d.u_lo = 4.5;
  d.u_hi = 9.0;
  d.interval_width = 0.2;
  d.resolution = 0.05;
  d.budget_core_hours = 1.0;
  d.batch = 2;
  d.initial_velocities = 4;
  d.estimator = riser::layout::Estimator::Logistic;
  return d;
}

Outcome developed(double u, int seed, bool unstable, double cost = 60) {
  Outcome o;
  o.u = u;
  o.seed_index = seed;
  o.kind = Outcome::Kind::Developed;
  o.y = unstable ? 1.0 : 0.2;
  o.unstable = unstable;
  o.core_seconds = cost;
  return o;
}

CriticalVelocity bracket(double lo, double hi) {
  CriticalVelocity c;
  c.method = riser::layout::Estimator::Logistic;
  c.supported = true;
  c.bracket_lo = lo;
  c.bracket_hi = hi;
  return c;
}

CriticalVelocity none() {
  CriticalVelocity c;
  c.method = riser::layout::Estimator::Logistic;
  c.decision = "no transition";
  return c;
}

std::vector<double> us(const Decision& d) {
  std::vector<double> u;
  for (const auto& a : d.add) u.push_back(a.u);
  return u;
}

}  // namespace

TEST(AdaptiveDecide, FirstBatchSpreadsEvenlyOverTheRange) {
  Decision d = decide(design(), 2, {}, nullptr, 0);
  EXPECT_EQ(d.phase, Phase::Initial);
  EXPECT_EQ(us(d), (std::vector<double>{4.5, 6.0, 7.5, 9.0}));
  for (const auto& a : d.add) EXPECT_EQ(a.seeds, 2);
}

TEST(AdaptiveDecide, AllStableExploresBelowTheLowestStableVelocity) {
  std::vector<Outcome> o = {developed(4.5, 0, false), developed(6.0, 0, false), developed(7.5, 0, false),
                            developed(9.0, 0, false)};
  CriticalVelocity n = none();
  // 4.5 is stable too: no gap lies below every stable velocity, so more seeds where there are fewest,
  // lowest velocities first.
  Decision d = decide(design(), 1, o, &n, 1);
  EXPECT_EQ(d.phase, Phase::Explore);
  EXPECT_EQ(us(d), (std::vector<double>{4.5, 6.0}));
  EXPECT_NE(d.why.find("more seeds where there are fewest"), std::string::npos) << d.why;
  // With 4.5 choking instead, the gap (4.5, 6) is the one to bisect.
  o[0].kind = Outcome::Kind::Undeveloped;
  o[0].choking = true;
  d = decide(design(), 1, o, &n, 1);
  EXPECT_EQ(d.phase, Phase::Explore);
  ASSERT_FALSE(d.add.empty()) << d.why;
  EXPECT_DOUBLE_EQ(us(d).front(), 5.25);
  EXPECT_NE(d.why.find("every developed realization is stable"), std::string::npos) << d.why;
}

TEST(AdaptiveDecide, RefineSplitsTheBracketAndReplicatesOnceItIsAsNarrowAsTheLattice) {
  std::vector<Outcome> o = {developed(5.0, 0, true), developed(6.0, 0, false), developed(7.5, 0, false)};
  CriticalVelocity b = bracket(5.0, 6.0);
  Decision d = decide(design(), 1, o, &b, 1);
  EXPECT_EQ(d.phase, Phase::Refine);
  EXPECT_EQ(us(d), (std::vector<double>{5.35, 5.65}));  // thirds of [5, 6] on the 0.05 lattice
  // A logistic interval [5.33, 5.47] with 5.35, 5.4 and 5.45 sampled: quarters of it snap onto them,
  // two onto 5.4, so the batch adds seeds (how much) rather than velocities (where).
  AdaptiveDesign four = design();
  four.estimator = riser::layout::Estimator::Logistic;
  four.interval_width = 0.1;
  four.batch = 4;
  CriticalVelocity ci;
  ci.method = riser::layout::Estimator::Logistic;
  ci.supported = true;
  ci.estimate = 5.4;
  ci.ci_lo = 5.33;
  ci.ci_hi = 5.47;
  std::vector<Outcome> near = {developed(5.35, 0, true), developed(5.4, 0, true), developed(5.45, 0, false)};
  d = decide(four, 1, near, &ci, 2);
  EXPECT_EQ(d.phase, Phase::Refine);
  ASSERT_EQ(d.add.size(), 3u);
  EXPECT_EQ(d.add[0].u, 5.35);
  EXPECT_EQ(d.add[1].u, 5.4);
  EXPECT_EQ(d.add[1].seeds, 2);
  EXPECT_EQ(d.add[2].u, 5.45);
}

TEST(AdaptiveDecide, TheLevelSetIsBisectedAroundItsAmbiguousVelocities) {
  // U_L set [5, 5.5] with 5.25 ambiguous (5 of its 6 seeds above the level: the sign test does not
  // reject, as in fig4): the new velocities go into the set's gaps on either side of it, and a slot
  // left over gives 5.25 more seeds. Six seeds a velocity: the sign tests' fewest at 2.5 %.
  std::vector<Outcome> o;
  for (int k = 0; k < 6; ++k) {
    o.push_back(developed(5.0, k, true));
    o.back().y = 1.3 + 0.05 * k;
    o.push_back(developed(5.25, k, 0.57 + 0.035 * k > 0.6));
    o.back().y = 0.57 + 0.035 * k;
    o.push_back(developed(5.5, k, false));
    o.back().y = 0.45 + 0.01 * k;
  }
  riser::analysis::UcOptions opt;
  CriticalVelocity est = riser::adaptive::estimate(o, riser::layout::Estimator::Level, opt);
  ASSERT_TRUE(est.supported && est.ci_lo && est.ci_hi) << est.decision;
  ASSERT_EQ(*est.ci_lo, 5.0);
  ASSERT_EQ(*est.ci_hi, 5.5);
  AdaptiveDesign d = design();
  d.estimator = riser::layout::Estimator::Level;
  d.interval_width = 0.25;
  d.batch = 6;  // three slots of two seeds
  Decision dec = decide(d, 2, o, &est, 2);
  EXPECT_EQ(dec.phase, Phase::Refine);
  const auto u = us(dec);
  ASSERT_EQ(u.size(), 3u) << dec.why;
  EXPECT_TRUE(u[0] > 5.0 && u[0] < 5.25) << dec.why;  // 5.125 on the 0.05 lattice
  EXPECT_EQ(u[1], 5.25) << dec.why;                   // more seeds where the class is ambiguous
  EXPECT_TRUE(u[2] > 5.25 && u[2] < 5.5) << dec.why;  // 5.375 on the 0.05 lattice
  EXPECT_NE(dec.why.find("ambiguous"), std::string::npos) << dec.why;
}

TEST(AdaptiveDecide, AGapSiteThatNeverDevelopsIsSteppedOver) {
  // The set [5, 5.5]; its midpoint 5.25 ran twice and neither run became stationary (unresolved:
  // counted on neither side): repeating it gives no class, so the design takes the next lattice site
  // up the gap.
  std::vector<Outcome> o;
  for (int k = 0; k < 6; ++k) {
    o.push_back(developed(5.0, k, true));
    o.back().y = 1.3 + 0.05 * k;
    o.push_back(developed(5.5, k, false));
    o.back().y = 0.45 + 0.01 * k;
  }
  for (int k = 0; k < 2; ++k) {
    Outcome f;
    f.u = 5.25;
    f.seed_index = k;
    f.kind = Outcome::Kind::Undeveloped;
    f.cause = "not stationary";
    f.core_seconds = 60;
    o.push_back(f);
  }
  riser::analysis::UcOptions opt;
  CriticalVelocity est = riser::adaptive::estimate(o, riser::layout::Estimator::Level, opt);
  ASSERT_TRUE(est.supported && est.ci_lo && est.ci_hi) << est.decision;
  AdaptiveDesign d = design();
  d.estimator = riser::layout::Estimator::Level;
  d.interval_width = 0.25;
  d.batch = 2;
  Decision dec = decide(d, 2, o, &est, 2);
  EXPECT_EQ(us(dec), (std::vector<double>{5.3})) << dec.why;
}

TEST(AdaptiveDecide, StopsOnTheWidthTheBudgetAndTheCap) {
  std::vector<Outcome> o = {developed(5.4, 0, true), developed(5.6, 0, false)};
  CriticalVelocity b = bracket(5.4, 5.6);
  Decision d = decide(design(), 1, o, &b, 3);
  EXPECT_EQ(d.stop, StopReason::IntervalWidth);
  EXPECT_TRUE(d.add.empty());

  CriticalVelocity wide = bracket(5.0, 6.0);
  std::vector<Outcome> costly = {developed(5.0, 0, true, 3000), developed(6.0, 0, false, 700)};
  d = decide(design(), 1, costly, &wide, 1);  // 3700 s spent: 1.03 core-hours of 1
  EXPECT_EQ(d.stop, StopReason::Budget);
  // Spent 0.56 of 1 core-hour; the batch (5.35 costs like 5.0, 5.65 like 6.0) would cost 0.56: the
  // dearer run is dropped and the cheaper one fits.
  std::vector<Outcome> half = {developed(5.0, 0, true, 1300), developed(6.0, 0, false, 700)};
  d = decide(design(), 1, half, &wide, 1);
  EXPECT_FALSE(d.stop) << d.why;
  EXPECT_EQ(us(d), (std::vector<double>{5.65}));
  EXPECT_NEAR(d.predicted_core_hours, 700.0 / 3600, 1e-12);

  AdaptiveDesign capped = design();
  capped.max_batches = 3;
  d = decide(capped, 1, o, &wide, 3);
  EXPECT_EQ(d.stop, StopReason::MaxBatches);
}

TEST(AdaptiveDecide, TwiceFailedVelocitiesGetNoMoreSeeds) {
  std::vector<Outcome> o = {developed(5.0, 0, true), developed(6.0, 0, false)};
  for (int k = 0; k < 2; ++k) {
    Outcome f;
    f.u = 5.5;
    f.seed_index = k;
    f.kind = Outcome::Kind::Failed;
    f.cause = "CVODE failure";
    o.push_back(f);
  }
  CriticalVelocity b = bracket(5.0, 6.0);
  AdaptiveDesign d1 = design();
  d1.batch = 1;  // the midpoint 5.5 is the only candidate, and it failed twice
  Decision d = decide(d1, 1, o, &b, 2);
  // The decision adds a velocity (here the widest gap's, outside the bracket, since its only site
  // failed twice) or stops; never 5.5 again. An empty decision would pass the loop unchecked.
  ASSERT_TRUE(!d.add.empty() || d.stop) << d.why;
  for (double u : us(d)) EXPECT_NE(u, 5.5);
}

TEST(AdaptiveDecide, SyntheticDesignsAreBitwiseReproducible) {
  AdaptiveDesign d = design();
  d.estimator = riser::layout::Estimator::Level;
  d.interval_width = 0.5;
  d.resolution = 0.0;
  d.batch = 4;
  riser::adaptive::SyntheticRiser truth;
  riser::analysis::UcOptions opt;
  auto a = riser::adaptive::runAdaptive(d, 2, truth, opt, 17);
  auto b = riser::adaptive::runAdaptive(d, 2, truth, opt, 17);
  EXPECT_EQ(a.history.dump(), b.history.dump());
  EXPECT_EQ(a.stop, b.stop);
  EXPECT_GT(a.batches, 1);
}

TEST(AdaptiveDecide, AnOpenSideIsSampledOutwardUntilNothingDevelopsThere) {
  AdaptiveDesign d = design();
  d.estimator = riser::layout::Estimator::Logistic;
  d.interval_width = 0.5;
  d.batch = 2;  // one velocity per batch with two seeds
  Outcome choke;
  choke.u = 4.5;
  choke.kind = Outcome::Kind::Undeveloped;
  choke.choking = true;
  choke.core_seconds = 60;
  std::vector<Outcome> o = {choke, developed(5.25, 0, true), developed(6.0, 0, false), developed(7.5, 0, false)};
  CriticalVelocity ci;
  ci.method = riser::layout::Estimator::Logistic;
  ci.supported = true;
  ci.estimate = 5.6;
  ci.ci_hi = 6.2;  // open below
  Decision dec = decide(d, 2, o, &ci, 2);
  EXPECT_EQ(dec.phase, Phase::Refine);
  EXPECT_EQ(us(dec), (std::vector<double>{4.9}));  // halfway from the choking 4.5 to the lowest developed 5.25
  // 4.9 ran but did not develop (still filling at the end of the run): it becomes the floor.
  Outcome filling = choke;
  filling.u = 4.9;
  filling.choking = false;
  filling.cause = "accumulating";
  o.push_back(filling);
  dec = decide(d, 2, o, &ci, 3);
  EXPECT_EQ(us(dec), (std::vector<double>{5.1}));
  // Once no lattice site is left between the floor and 5.25, the range itself is split.
  for (double u : {5.1, 5.15, 5.2}) {
    filling.u = u;
    o.push_back(filling);
  }
  dec = decide(d, 2, o, &ci, 4);
  ASSERT_EQ(dec.add.size(), 1u);
  EXPECT_GT(dec.add[0].u, 5.2);
  EXPECT_EQ(dec.why.find("open below"), std::string::npos) << dec.why;
}

TEST(AdaptiveDecide, NothingDevelopedAnywhereKeepsExploring) {
  // Where no velocity developed, no velocity can be "below every developed one": the range stays
  // open and the design explores (the budget or the cap ends it), rather than calling it exhausted.
  std::vector<Outcome> o;
  for (double u : {4.5, 6.75, 9.0}) {
    Outcome x;
    x.u = u;
    x.kind = Outcome::Kind::Undeveloped;
    x.cause = "fewer than 10 particles per cell";
    x.core_seconds = 1;
    o.push_back(x);
  }
  CriticalVelocity n = none();
  Decision d = decide(design(), 1, o, &n, 1);
  EXPECT_EQ(d.phase, Phase::Explore);
  EXPECT_EQ(us(d), (std::vector<double>{5.65, 7.9}));
}
