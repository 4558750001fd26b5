// The study analysis of a Saltelli design over uncertain inputs (analysis/InputSensitivity.hpp):
// the realizations are put back into the design's rows from the points' places in index.json, per
// velocity, and the indices recovered. Reference: an additive output y = a x1 + b x2 + noise with
// x ~ U(0, 1)^2, whose indices are known in closed form: S_i = (c_i^2 / 12) / Var(Y), the seed share
// sigma^2 / Var(Y).
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/InputSensitivity.hpp"
#include "analysis/Study.hpp"
#include "core/util/Hash.hpp"
#include "core/util/SampleDesign.hpp"

using namespace riser::analysis;
using riser::layout::IndexPoint;
using riser::layout::StudyIndex;
using nlohmann::json;

namespace {

constexpr std::size_t kRows = 256, kSeeds = 2;
constexpr double kNoise = 0.55;

struct Made {
  StudyIndex index;
  StudyResult result;
};

// Two velocities with their own coefficients; the run of row 3, block B at U = 6.5 lost a seed.
Made madeUp() {
  Made m;
  namespace s = riser::sampling;
  s::DesignSettings ds;
  ds.kind = s::DesignKind::Sobol;
  ds.seed = 11;
  const std::size_t d = 2;
  const s::PointSet x = s::saltelliPoints(ds, d, kRows);
  m.index.uncertain_inputs = {"particles.restitution", "particles.friction"};
  std::uint64_t counter = 0;
  auto next = [&] { return riser::splitmix64(0x5eedULL + ++counter); };
  for (double u : {5.5, 6.5}) {
    const double a = u < 6 ? 4.0 : 1.0, b = u < 6 ? 1.0 : 3.0;
    for (std::size_t run = 0; run < x.count; ++run) {
      const auto role = s::saltelliRole(d, run);
      IndexPoint ip;
      std::string key = "p";  // appended: GCC 12's -Wrestrict misfires on "p" + std::string&&
      key += std::to_string(u);
      key += "/";
      key += std::to_string(run);
      ip.point_id = riser::hex16(riser::fnv1a64(key));
      ip.values = {{"gas.superficial_velocity", u}, {"particles.restitution", x(run, 0)}, {"particles.friction", x(run, 1)}};
      ip.sample = riser::layout::DesignSample{.run = run, .saltelli = role};
      m.index.points.push_back(ip);
      PointResult p;
      p.point_id = ip.point_id;
      p.values = ip.values;
      p.velocity = u;
      p.planned = kSeeds;
      const bool lost = u > 6 && role.row == 3 && role.isB();
      for (std::size_t k = 0; k < (lost ? 1 : kSeeds); ++k) {
        IncludedRealization inc;
        // Gaussian noise by Box-Muller from the counter-based stream.
        const double u1 = (next() >> 11) * 0x1.0p-53 + 0x1.0p-54, u2 = (next() >> 11) * 0x1.0p-53;
        const double z = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
        inc.metrics.rms_excess_rel = a * x(run, 0) + b * x(run, 1) + kNoise * z;
        inc.unstable = inc.metrics.rms_excess_rel > m.result.settings.unstable.threshold;
        p.members.push_back(m.result.included.size());
        m.result.included.push_back(inc);
      }
      m.result.points.push_back(p);
    }
  }
  return m;
}

const InputSensitivity& find(const std::vector<InputSensitivity>& all, double u, const std::string& output) {
  for (const auto& s : all)
    if (s.fixed["gas.superficial_velocity"] == u && s.output == output) return s;
  throw std::logic_error("not found");
}

}  // namespace

TEST(InputSensitivity, SaltelliRowsAreReassembledPerVelocityAndTheIndicesRecovered) {
  const Made m = madeUp();
  SobolSettings settings;
  settings.resamples = 500;
  const auto all = inputSensitivity(m.index, m.result, settings);
  ASSERT_FALSE(all.empty());
  for (double u : {5.5, 6.5}) {
    SCOPED_TRACE(u);
    const auto& s = find(all, u, "rms_excess_relative");
    ASSERT_TRUE(s.indices) << s.why_not;
    EXPECT_EQ(s.inputs, (std::vector<std::string>{"particles.restitution", "particles.friction"}));
    EXPECT_EQ(s.rows_planned, kRows);
    EXPECT_EQ(s.rows_used, u > 6 ? kRows - 1 : kRows);  // the row with the lost seed is dropped whole
    const double a = u < 6 ? 4.0 : 1.0, b = u < 6 ? 1.0 : 3.0;
    const double var = (a * a + b * b) / 12 + kNoise * kNoise;
    const double truth[2] = {a * a / 12 / var, b * b / 12 / var};
    // Within four standard errors (an interval's width is about four): a reassembly that mixed rows,
    // blocks or velocities would be off by far more; the intervals' coverage itself is measured in
    // tests/analysis/test_sobol_indices*.cpp.
    auto near = [](const Estimate& e, double t) {
      ASSERT_TRUE(e.ci);
      EXPECT_NEAR(e.value, t, e.ci->hi - e.ci->lo) << "interval [" << e.ci->lo << ", " << e.ci->hi << "]";
    };
    for (int i = 0; i < 2; ++i) {
      near(s.indices->first[i], truth[i]);
      near(s.indices->total[i], truth[i]);  // additive: S_Ti = S_i
    }
    near(s.indices->seed_share, kNoise * kNoise / var);
    EXPECT_NEAR(s.distribution->mean, (a + b) / 2, 0.1);
  }
  // The dominant input moves from x1 at 5.5 to x2 at 6.5, as the coefficients say.
  EXPECT_GT(find(all, 5.5, "rms_excess_relative").indices->first[0].value,
            find(all, 5.5, "rms_excess_relative").indices->first[1].value);
  EXPECT_LT(find(all, 6.5, "rms_excess_relative").indices->first[0].value,
            find(all, 6.5, "rms_excess_relative").indices->first[1].value);
  // report.json's entry names the inputs.
  const json j = find(all, 5.5, "rms_excess_relative").toJson();
  EXPECT_TRUE(j["indices"]["first"].contains("particles.restitution"));
}

TEST(InputSensitivity, AStudyWithoutSaltelliPointsHasNone) {
  Made m = madeUp();
  for (auto& p : m.index.points) p.sample.reset();
  EXPECT_TRUE(inputSensitivity(m.index, m.result, SobolSettings{}).empty());
}

TEST(InputSensitivity, TheDominantFactorIsNamedOnlyWhenItsIntervalClearsTheOthers) {
  const Made m = madeUp();
  SobolSettings settings;
  settings.resamples = 500;
  const auto all = inputSensitivity(m.index, m.result, settings);
  // At 5.5 m/s x1 carries 78 % of the variance, x2 5 %, the seed 18 %; at 6.5 x2 66 %, the seed 27 %.
  const auto& a = find(all, 5.5, "rms_excess_relative");
  ASSERT_TRUE(a.dominant);
  EXPECT_EQ(a.dominant->factor, "particles.restitution");
  EXPECT_TRUE(a.dominant->resolved) << a.dominant->reading;
  const auto& b = find(all, 6.5, "rms_excess_relative");
  ASSERT_TRUE(b.dominant);
  EXPECT_EQ(b.dominant->factor, "particles.friction");
  EXPECT_TRUE(b.dominant->resolved) << b.dominant->reading;
  // The seed dominates with overlapping intervals: named, not resolved; apart: resolved.
  SobolResult r;
  r.total = {{0.2, Interval{0.1, 0.45}}, {0.05, Interval{0.0, 0.1}}};
  r.seed_share = {0.6, Interval{0.4, 0.8}};
  DominantFactor d = dominantFactor(r, {"x1", "x2"});
  EXPECT_EQ(d.factor, "seed");
  EXPECT_FALSE(d.resolved);
  EXPECT_NE(d.reading.find("x1"), std::string::npos) << d.reading;
  r.total[0].ci = Interval{0.1, 0.3};
  d = dominantFactor(r, {"x1", "x2"});
  EXPECT_TRUE(d.resolved) << d.reading;
}

TEST(InputSensitivity, LinearEffectsOverEveryRunRecoverTheStandardizedCoefficients) {
  // The additive model's SRC of the mean over r = 2 seeds: c_i sd(x_i) / sd(mean), sd(x_i) =
  // 1/sqrt(12), Var(mean) = (a^2 + b^2) / 12 + sigma^2 / 2. Every one of the N (d + 2) runs is used
  // (the run that lost a seed at 6.5 is left out).
  const Made m = madeUp();
  SobolSettings settings;
  settings.resamples = 0;
  const auto all = inputSensitivity(m.index, m.result, settings);
  for (double u : {5.5, 6.5}) {
    SCOPED_TRACE(u);
    const auto& s = find(all, u, "rms_excess_relative");
    ASSERT_TRUE(s.linear);
    ASSERT_EQ(s.linear->effects.size(), 2u) << s.linear->why_not;
    EXPECT_EQ(s.linear->n, u > 6 ? kRows * 4 - 1 : kRows * 4);
    const double a = u < 6 ? 4.0 : 1.0, b = u < 6 ? 1.0 : 3.0;
    const double sdMean = std::sqrt((a * a + b * b) / 12 + kNoise * kNoise / 2);
    const double truth[2] = {a / std::sqrt(12.0) / sdMean, b / std::sqrt(12.0) / sdMean};
    for (int i = 0; i < 2; ++i) {
      const auto& e = s.linear->effects[i];
      EXPECT_LE(e.src_ci.lo, truth[i]);
      EXPECT_GE(e.src_ci.hi, truth[i]);
    }
    EXPECT_NE(s.linear_dominant.find(u < 6 ? "particles.restitution dominates" : "particles.friction dominates"),
              std::string::npos)
        << s.linear_dominant;
  }
}
