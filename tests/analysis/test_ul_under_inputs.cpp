// U_L under uncertain inputs from a nested design (analysis/UlUnderInputs.hpp): input samples
// crossed with a velocity grid, a level crossing per sample at a simultaneous level, their union
// as the interval, the regression of the interpolated crossings on the inputs.
// Reference: a made-up riser whose median order parameter crosses L exactly at a known
// U_L(x) = 5.2 + 0.3 x1 (x2 moves nothing): log y = log L + A tanh((U_L(x) - U) / w) + sigma z, a
// step shape the estimator was not built from (it interpolates linearly in log y between grid
// velocities), with a seed noise sigma of the size fig4 measured (sd of log y 0.02-0.07).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "analysis/Study.hpp"
#include "analysis/UlUnderInputs.hpp"
#include "core/util/Hash.hpp"
#include "core/util/SampleDesign.hpp"

using namespace riser::analysis;
using riser::layout::IndexPoint;
using riser::layout::IndexRealization;
using riser::layout::RunStatus;
using riser::layout::StudyIndex;
using nlohmann::json;

namespace {

constexpr double kW = 0.15;
const std::vector<double> kGrid = {4.75, 5.0, 5.25, 5.5, 5.75, 6.0};

double trueUl(double x1) { return 5.2 + 0.3 * x1; }

struct Made {
  StudyIndex index;
  StudyResult result;
  std::vector<double> truth;  // U_L of each sample, by run
};

// The step's amplitude in log y and the seed noise's sd of log y, which may depend on the inputs.
struct Shape {
  double amplitude = 0.6;
  std::function<double(double x1, double x2)> sigma = [](double, double) { return 0.05; };
};

// n input samples (Monte Carlo design, seed `rep`) x the grid x `seeds` seeds. 12 by default: each
// sample's set is a pair of sign-test sequences at alpha / (2 n) (Bonferroni over the samples), which
// 10-11 seeds on one side of L reach for n = 16-40; 2 seeds, as in uncertain_riser, decide nothing.
Made madeUp(std::size_t n, std::uint64_t rep, std::size_t seeds = 12, const Shape& shape = {}) {
  Made m;
  m.result.velocity_in_grid = true;
  namespace s = riser::sampling;
  s::DesignSettings ds;
  ds.kind = s::DesignKind::MonteCarlo;
  ds.seed = rep;
  const s::PointSet x = s::unitPoints(ds, 2, 0, n);
  std::uint64_t counter = 0;
  auto next = [&] { return riser::splitmix64(0xfeedULL * (rep + 1) + ++counter); };
  for (std::size_t run = 0; run < n; ++run) m.truth.push_back(trueUl(x(run, 0)));
  m.index.uncertain_inputs = {"particles.restitution", "particles.friction"};  // the design's order
  for (double u : kGrid)
    for (std::size_t run = 0; run < n; ++run) {
      IndexPoint ip;
      std::string key = "p";  // appended: GCC 12's -Wrestrict misfires on "p" + std::string&&
      key += std::to_string(u);
      key += "/";
      key += std::to_string(run);
      ip.point_id = riser::hex16(riser::fnv1a64(key));
      ip.values = {{"gas.superficial_velocity", u}, {"particles.restitution", x(run, 0)}, {"particles.friction", x(run, 1)}};
      ip.sample = riser::layout::DesignSample{.run = run, .saltelli = std::nullopt};
      m.index.points.push_back(ip);
      PointResult p;
      p.point_id = ip.point_id;
      p.values = ip.values;
      p.velocity = u;
      p.planned = seeds;
      for (std::size_t k = 0; k < seeds; ++k) {
        const double u1 = (next() >> 11) * 0x1.0p-53 + 0x1.0p-54, u2 = (next() >> 11) * 0x1.0p-53;
        const double z = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
        IncludedRealization inc;
        inc.velocity = u;
        inc.metrics.rms_excess_rel =
            m.result.settings.unstable.threshold *
            std::exp(shape.amplitude * std::tanh((m.truth[run] - u) / kW) + shape.sigma(x(run, 0), x(run, 1)) * z);
        p.members.push_back(m.result.included.size());
        m.result.included.push_back(inc);
      }
      m.result.points.push_back(p);
    }
  return m;
}

}  // namespace

TEST(UlUnderInputs, AnIndexWithoutItsInputListGetsTheKeysConstantWithinASample) {
  // An index.json written before `uncertain_inputs` (layout/StudyIndex.hpp): its reader takes the
  // keys constant within each sample that vary across them, not the velocity.
  const Made m = madeUp(8, 1);
  json old = riser::layout::toJson(m.index);
  ASSERT_TRUE(old.contains("uncertain_inputs"));
  old.erase("uncertain_inputs");
  old["realizations"] = json::array();
  EXPECT_EQ(riser::layout::parseStudyIndex(old, "index.json").uncertain_inputs,
            (std::vector<std::string>{"particles.friction", "particles.restitution"}));
  Made none = m;
  for (auto& p : none.index.points) p.sample.reset();
  EXPECT_TRUE(ulUnderInputs(none.index, none.result).empty());
}

struct CoverageResult {
  double simultaneous = 0, closed = 0, bounded = 0;
};

// The share of R designs of 16 samples in which every sample's set holds its own U_L at once.
CoverageResult coverage(const Shape& shape, int R, std::uint64_t base) {
  int all = 0, closed = 0, samples = 0, bounded = 0;
  for (int rep = 0; rep < R; ++rep) {
    const Made m = madeUp(16, base + rep, 12, shape);
    const auto q = ulUnderInputs(m.index, m.result);
    if (q.size() != 1 || q[0].samples.size() != 16) {
      ADD_FAILURE() << "expected one group of 16 samples";
      return {};
    }
    EXPECT_NEAR(q[0].each_confidence, 1 - 0.05 / 16, 1e-12);
    bool every = true;
    double tmin = 1e9, tmax = -1e9;
    for (const auto& s : q[0].samples) {
      const double t = m.truth[s.run];
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
      every = every && s.lo <= t && t <= s.hi;
      closed += s.interpolated ? 1 : 0;
      ++samples;
    }
    all += every;
    if (every) {
      EXPECT_TRUE(q[0].lo <= tmin && tmax <= q[0].hi);
    }
    // The interval is made of whole grid gaps (an end is open when some sample classified nothing).
    if (std::isfinite(q[0].lo)) {
      EXPECT_TRUE(std::find(kGrid.begin(), kGrid.end(), q[0].lo) != kGrid.end()) << q[0].lo;
    }
    if (std::isfinite(q[0].hi)) {
      EXPECT_TRUE(std::find(kGrid.begin(), kGrid.end(), q[0].hi) != kGrid.end()) << q[0].hi;
    }
    bounded += std::isfinite(q[0].lo) && std::isfinite(q[0].hi);
  }
  return {static_cast<double>(all) / R, static_cast<double>(closed) / samples, static_cast<double>(bounded) / R};
}

TEST(UlUnderInputs, EverySampleSetHoldsItsTrueUlAtOnceAndTheIntervalHoldsThemAll) {
  // Coverage over R = 200 repeated designs of 16 samples: the probability that every sample's set
  // holds its own U_L at once is >= 0.95 by the Bonferroni level, so at least 0.95 - 2 SE measured.
  // Three shapes: fig4's noise on a clear step; a shallow step (amplitude 0.35) in twice the noise,
  // where velocities next to U_L are often misclassified at the per-sample level 95 %; and a noise
  // that depends on the input (sd 0.02 to 0.14 of log y across x1), which a pooled variance model
  // must not hide. The sets are unions of whole grid gaps, so conservative: measured, a per-sample
  // level of 95 % (no Bonferroni) still covered 0.955 to 1.000 here, which is why the level itself is
  // checked (each_confidence) beside the coverage.
  const int R = 200;
  const double se = std::sqrt(0.95 * 0.05 / R);
  Shape shallow;
  shallow.amplitude = 0.35;
  shallow.sigma = [](double, double) { return 0.1; };
  Shape hetero;
  hetero.sigma = [](double x1, double) { return 0.02 + 0.12 * x1; };
  const std::pair<const char*, Shape> shapes[] = {{"clear", Shape{}}, {"shallow", shallow}, {"heteroscedastic", hetero}};
  for (const auto& [name, shape] : shapes) {
    const CoverageResult c = coverage(shape, R, 0);
    std::printf("%s: simultaneous coverage %.3f over %d designs; closed sets %.3f; bounded intervals %.3f\n", name,
                c.simultaneous, R, c.closed, c.bounded);
    EXPECT_GE(c.simultaneous, 0.95 - 2 * se) << name;
    if (std::string(name) == "clear") {
      EXPECT_GT(c.closed, 0.9); // the grid brackets every U_L in [5.2, 5.5]
    }
  }
}

TEST(UlUnderInputs, TheRegressionFindsTheInputThatMovesUlAndNotTheOther) {
  // R = 200 designs of 40 samples: x1 (0.3 m/s over its range, 0.087 m/s per sd) is resolved with
  // the right sign; x2, which moves nothing, is called an effect at most at its nominal 2.5 % + 2 SE.
  // A design whose pooled seed variance looks heterogeneous (its prior df estimated small) classifies
  // few velocities, has too few closed sets for the regression and counts as not resolved.
  const int R = 200;
  int found = 0, falsePositive = 0, fitted = 0;
  double sum = 0;
  for (int rep = 0; rep < R; ++rep) {
    const Made m = madeUp(40, 1000 + rep);
    const auto q = ulUnderInputs(m.index, m.result);
    ASSERT_EQ(q.size(), 1u);
    const auto& eff = q[0].regression.effects;
    if (eff.empty()) continue;
    ASSERT_EQ(eff.size(), 2u);
    ++fitted;
    const auto& x1 = eff[1];  // inputs sorted: friction (x2), restitution (x1)
    const auto& x2 = eff[0];
    ASSERT_EQ(q[0].inputs[1], "particles.restitution");
    found += x1.ci.lo > 0;
    falsePositive += x2.ci.lo > 0 || x2.ci.hi < 0;
    sum += x1.per_sd;
  }
  ASSERT_GT(fitted, 0);
  std::printf("fitted %d of %d; x1 resolved %.3f, mean effect %.4f m/s per sd (truth 0.3 sd(x1) = %.4f); "
              "x2 false positives %.3f\n", fitted, R, static_cast<double>(found) / R, sum / fitted,
              0.3 / std::sqrt(12.0), static_cast<double>(falsePositive) / fitted);
  EXPECT_GE(static_cast<double>(found) / R, 0.85);
  // Each input's interval is at 1 - 0.05 / 2 (Bonferroni over the two inputs).
  EXPECT_LE(static_cast<double>(falsePositive) / fitted, 0.025 + 2 * std::sqrt(0.025 * 0.975 / fitted));
  EXPECT_NEAR(sum / fitted, 0.3 / std::sqrt(12.0), 0.02);  // interpolation across 0.25 m/s gaps biases it a little
}

TEST(UlUnderInputs, ReportJsonNamesTheFormTheIntervalAndEverySample) {
  const Made m = madeUp(12, 7);
  const auto q = ulUnderInputs(m.index, m.result);
  ASSERT_EQ(q.size(), 1u);
  const json j = q[0].toJson();
  EXPECT_EQ(j["form"], "nested");
  EXPECT_EQ(j["samples"].size(), 12u);
  EXPECT_TRUE(j["samples"][0]["inputs"].contains("particles.friction"));
  EXPECT_EQ(j["interval"].size(), 2u);
  EXPECT_EQ(j["effects"]["per_sd"].size(), 2u);
}

TEST(UlUnderInputs, ASampleAtOneVelocityStillCountsAndAOneVelocityStudyHasNone) {
  // One velocity of one sample lost every seed but 5.0 m/s: the sample stays, bounding U_L below.
  Made m = madeUp(8, 3);
  for (auto& p : m.result.points)
    if (p.values["particles.restitution"] == m.index.points[0].values["particles.restitution"] && p.velocity > 5.0)
      p.members.clear();
  const auto q = ulUnderInputs(m.index, m.result);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].samples.size(), 8u);
  EXPECT_EQ(q[0].samples_planned, 8u);
  EXPECT_NEAR(q[0].each_confidence, 1 - 0.05 / 8, 1e-12);
  for (const auto& s : q[0].samples)
    if (s.velocities == 1) {
      EXPECT_EQ(s.lo, 5.0);  // significantly above L at 5 m/s (pooled variance), no upper side
      EXPECT_FALSE(std::isfinite(s.hi));
    }
  EXPECT_FALSE(std::isfinite(q[0].hi));
  // A design at one velocity (a Saltelli study at U = 5.5) is not a nested design.
  Made one = madeUp(8, 4);
  std::vector<IndexPoint> kept;
  for (const auto& p : one.index.points)
    if (p.values["gas.superficial_velocity"] == 5.5) kept.push_back(p);
  one.index.points = kept;
  EXPECT_TRUE(ulUnderInputs(one.index, one.result).empty());
}

TEST(UlUnderInputs, ASampleWithRealizationsStillToRunWaitsAndAFailedOneDoesNot) {
  // A study still running: samples 0-2 have run only at U >= 5.5 (their lower velocities are
  // missing or running), sample 3 lost its 4.75 m/s seeds to failures.
  Made m = madeUp(10, 5);
  std::map<std::string, std::size_t> runOf;
  for (const auto& p : m.index.points) runOf[p.point_id] = p.sample->run;
  for (auto& p : m.result.points) {
    const std::size_t run = runOf[p.point_id];
    const bool notRun = run < 3 && p.velocity < 5.5, failed = run == 3 && p.velocity == 4.75;
    if (notRun || failed) p.members.clear();
    for (int k = 0; k < 2; ++k) {  // as analyzeStudy sorts the index's entries
      IndexRealization e;
      e.point_id = p.point_id;
      e.seed_index = k;
      e.status = notRun ? (k == 0 ? RunStatus::Missing : RunStatus::Running) : failed ? RunStatus::Failed : RunStatus::Done;
      if (notRun) m.result.not_done.push_back(e);
      if (failed) m.result.failed.push_back(e);
    }
  }
  const auto q = ulUnderInputs(m.index, m.result);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].samples_planned, 10u);
  EXPECT_EQ(q[0].samples_waiting, 3u);
  ASSERT_EQ(q[0].samples.size(), 7u);
  for (const auto& s : q[0].samples) EXPECT_GE(s.run, 3u);
  EXPECT_NEAR(q[0].each_confidence, 1 - 0.05 / 7, 1e-12);
  // The waiting samples, above the transition at every velocity they ran, would open the interval
  // below; left out, it is closed and holds every complete sample's truth.
  EXPECT_TRUE(std::isfinite(q[0].lo));
  EXPECT_TRUE(std::isfinite(q[0].hi));
  for (const auto& s : q[0].samples) {
    EXPECT_LE(s.lo, m.truth[s.run]);
    EXPECT_GE(s.hi, m.truth[s.run]);
  }
  EXPECT_EQ(q[0].toJson()["samples_waiting"], 3u);
}
