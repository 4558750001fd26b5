// Per-realization metrics on constructed fields with known answers, rejection of corrupt or
// inconsistent files, the effective sample size, and the metrics cache.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <type_traits>

#include "analysis/Metrics.hpp"
#include "analysis/Stats.hpp"
#include "support_synthetic.hpp"

using namespace riser::analysis;
namespace fs = std::filesystem;

namespace {

// Developed rows [10, 30) of 40 (dz = 0.05 m, z in [0.5, 1.5]); developed frames t >= 0.5 (7 of 9).
// Inside: c = 0.02 +- a_t on a checkerboard (exactly balanced), a_t = 0.01 or 0.02 alternating;
// outside: c = 0.5, which must not enter anything but the channel hold-up.
synth::Run constructed() {
  synth::Run r;
  for (int k = 0; k <= 8; ++k) r.times.push_back(0.25 * k);
  r.field = [](int t, int iz, int iy) {
    bool inside = t >= 2 && iz >= 10 && iz < 30;
    if (!inside) return 0.5;
    double a = (t % 2) ? 0.02 : 0.01;
    return 0.02 + (((iz + iy) % 2) ? a : -a);
  };
  return r;
}

AnalysisSettings settings() {
  return parseSettings(nullptr, {{"t_discard", 0.5}, {"z_min", 0.5}, {"z_max", 1.5}}, "test");
}

}  // namespace

TEST(Metrics, RmsOfConstructedField) {
  synth::TempDir d;
  std::string p = (d.path / "r.h5").string();
  synth::writeRealization(p, constructed());
  RealizationMetrics m = computeMetrics(p, settings());
  EXPECT_EQ(m.row_begin, 10);
  EXPECT_EQ(m.row_end, 30);
  EXPECT_EQ(m.frames_total, 9);
  EXPECT_EQ(m.frames_used, 7);
  EXPECT_DOUBLE_EQ(m.t_first, 0.5);
  EXPECT_NEAR(m.mean_c, 0.02, 1e-15);
  // Frames t = 2..8: amplitudes 0.01 (4 frames) and 0.02 (3 frames).
  double expected = std::sqrt((4 * 1e-4 + 3 * 4e-4) / 7.0);
  EXPECT_NEAR(m.rms_abs, expected, 1e-14);
  EXPECT_NEAR(m.rms_rel, expected / 0.02, 1e-12);
  EXPECT_NEAR(m.holdup_channel, (20 * 0.5 + 20 * 0.02) / 40.0, 1e-14);
  EXPECT_TRUE(m.mass.ok);
  EXPECT_EQ(m.mass.injected, 1000);
  EXPECT_EQ(m.mass.in_domain + m.mass.left_top + m.mass.left_bottom, 1000);
  // Threshold 2 x 0.02 = 0.04 exceeds every developed cell (max 0.04, strict): no clusters.
  EXPECT_NEAR(m.clusters.threshold, 0.04, 1e-15);
  EXPECT_EQ(m.clusters.total, 0);
  EXPECT_GT(m.rms_se, 0.0);
  EXPECT_EQ(m.variance_series.n, 7u);
}

TEST(Metrics, AbsoluteClusterThreshold) {
  synth::TempDir d;
  std::string p = (d.path / "r.h5").string();
  synth::writeRealization(p, constructed());
  AnalysisSettings s = parseSettings({{"cluster", {{"threshold", 0.035}, {"connectivity", 4}}}},
                                     {{"t_discard", 0.5}, {"z_min", 0.5}, {"z_max", 1.5}}, "test");
  RealizationMetrics m = computeMetrics(p, s);
  // Frames with a = 0.02 (t = 3, 5, 7) have checkerboard cells at 0.04 > 0.035: with 4-connectivity
  // every such cell is its own cluster, 100 per frame.
  EXPECT_EQ(m.clusters.total, 300);
  EXPECT_NEAR(m.clusters.per_snapshot, 300.0 / 7, 1e-12);
  EXPECT_EQ(m.clusters.size_hist[0], 300);
  // Near-wall columns: band 0.1 W = 8 mm, dy = 8 mm -> column 0 and column 9 of 10.
  EXPECT_NEAR(m.clusters.wall_share, 20.0 / 100.0, 1e-12);
}

TEST(Metrics, RejectsBadFiles) {
  synth::TempDir d;
  auto s = settings();
  synth::Run r = constructed();
  r.status = "failed";
  synth::writeRealization((d.path / "failed.h5").string(), r);
  EXPECT_THROW(computeMetrics((d.path / "failed.h5").string(), s), RealizationRejected);
  r = constructed();
  r.mass_ok = false;
  synth::writeRealization((d.path / "mass.h5").string(), r);
  try {
    computeMetrics((d.path / "mass.h5").string(), s);
    FAIL() << "mass imbalance accepted";
  } catch (const RealizationRejected& e) {
    EXPECT_NE(std::string(e.what()).find("mass balance"), std::string::npos);
  }
  r = constructed();
  r.with_fields = false;
  synth::writeRealization((d.path / "nofields.h5").string(), r);
  EXPECT_THROW(computeMetrics((d.path / "nofields.h5").string(), s), riser::IoError);
  synth::writeRealization((d.path / "trunc.h5").string(), constructed());
  fs::resize_file(d.path / "trunc.h5", fs::file_size(d.path / "trunc.h5") / 2);
  EXPECT_THROW(computeMetrics((d.path / "trunc.h5").string(), s), riser::Error);
  AnalysisSettings late = parseSettings(nullptr, {{"t_discard", 5.0}}, "test");
  synth::writeRealization((d.path / "short.h5").string(), constructed());
  EXPECT_THROW(computeMetrics((d.path / "short.h5").string(), late), RealizationRejected);
}

TEST(Metrics, CacheKeyedBySizeMtimeAndSettings) {
  synth::TempDir d;
  std::string p = (d.path / "r.h5").string(), c = (d.path / "r.metrics.json").string();
  synth::writeRealization(p, constructed());
  bool cached = true;
  auto m1 = cachedMetrics(p, c, settings(), &cached);
  EXPECT_FALSE(cached);
  auto m2 = cachedMetrics(p, c, settings(), &cached);
  EXPECT_TRUE(cached);
  EXPECT_EQ(m1.rms_abs, m2.rms_abs);
  EXPECT_EQ(m1.toJson(), m2.toJson());
  AnalysisSettings other = parseSettings({{"cluster", {{"threshold_factor", 1.5}}}},
                                         {{"t_discard", 0.5}, {"z_min", 0.5}, {"z_max", 1.5}}, "test");
  cachedMetrics(p, c, other, &cached);
  EXPECT_FALSE(cached);
  // Settings that do not change per-realization metrics (bootstrap size) keep the cache.
  AnalysisSettings boot = parseSettings({{"cluster", {{"threshold_factor", 1.5}}}, {"bootstrap", {{"resamples", 100}}}},
                                        {{"t_discard", 0.5}, {"z_min", 0.5}, {"z_max", 1.5}}, "test");
  cachedMetrics(p, c, boot, &cached);
  EXPECT_TRUE(cached);
  // A rewritten file (different content, size or mtime) is recomputed.
  synth::Run r = constructed();
  r.times.push_back(2.25);
  synth::writeRealization(p, r);
  auto m3 = cachedMetrics(p, c, boot, &cached);
  EXPECT_FALSE(cached);
  EXPECT_EQ(m3.frames_total, 10);
  // A damaged cache is recomputed, not trusted.
  { std::ofstream(c) << "{not json"; }
  cachedMetrics(p, c, boot, &cached);
  EXPECT_FALSE(cached);
}

TEST(Stats, EffectiveSampleSizeOfAr1) {
  // AR(1) with phi = 0.5: tau = (1 + phi) / (1 - phi) = 3.
  Rng rng(42);
  std::vector<double> x(20000);
  double v = 0;
  for (auto& e : x) {
    v = 0.5 * v + rng.gaussian(1.0);
    e = v;
  }
  Correlation c = correlation(x);
  EXPECT_NEAR(c.tau, 3.0, 0.3);
  EXPECT_NEAR(c.n_eff, 20000 / c.tau, 1e-9);
  // Batch means agree with the autocorrelation estimate of the standard error to ~20 %.
  EXPECT_NEAR(c.se_batch / c.se_mean, 1.0, 0.2);
  std::vector<double> w(20000);
  for (auto& e : w) e = rng.gaussian(1.0);
  EXPECT_NEAR(correlation(w).tau, 1.0, 0.1);
}

TEST(Stats, StudentAndBootstrapIntervals) {
  std::vector<double> x = {1, 2, 3, 4, 5};
  auto t = studentInterval(x, 0.95);
  ASSERT_TRUE(t);
  // mean 3, sd sqrt(2.5), t_{4, 0.975} = 2.776445
  double half = 2.7764451051977987 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_NEAR(t->lo, 3 - half, 1e-9);
  EXPECT_NEAR(t->hi, 3 + half, 1e-9);
  Rng rng(1);
  auto b = bootstrapMeanInterval(x, 0.95, 4000, rng);
  ASSERT_TRUE(b);
  EXPECT_GT(b->lo, 1.0);
  EXPECT_LT(b->lo, 3.0);
  EXPECT_GT(b->hi, 3.0);
  EXPECT_LT(b->hi, 5.0);
  EXPECT_FALSE(studentInterval({1.0}, 0.95));
}

TEST(Settings, BadKeysNameThePath) {
  try {
    parseSettings({{"cluster", {{"treshold", 0.1}}}}, nullptr, "spec.json");
    FAIL();
  } catch (const riser::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.json: /analysis/cluster/treshold"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseSettings({{"cluster", {{"connectivity", 6}}}}, nullptr, "x"), riser::SceneError);
  EXPECT_THROW(parseSettings({{"unstable", {{"metric", "rms"}}}}, nullptr, "x"), riser::SceneError);
  EXPECT_THROW(parseSettings(nullptr, {{"z_min", 1.0}, {"z_max", 0.5}}, "x"), riser::SceneError);
}

namespace {
// Gives every field of the walk its own value (its position in the walk), so a field written
// under one pointer and read under another, or two fields sharing a pointer, shows up.
struct DistinctValues {
  int k = 0;
  std::vector<std::string> pointers;
  template <class T>
  void field(const char* ptr, T& x) {
    pointers.push_back(ptr);
    ++k;
    if constexpr (std::is_same_v<T, std::string>) x = "s" + std::to_string(k);
    else if constexpr (std::is_same_v<T, bool>) x = k % 2 == 0;
    else if constexpr (std::is_same_v<T, std::vector<long long>>) {
      for (auto& e : x) e = k++;
    } else x = static_cast<T>(k);
  }
  void dynamics(const char* ptr, riser::analysis::ClusterDynamics& d) {
    pointers.push_back(ptr);
    d.pairs = ++k;
  }
};
}  // namespace

// The cache and report.json hold every field of the one walk (visitMetricFields), each under its
// own pointer, and read each back unchanged.
TEST(Metrics, EveryFieldOfTheWalkRoundTripsUnderItsOwnPointer) {
  riser::analysis::RealizationMetrics m;
  DistinctValues fill;
  riser::analysis::visitMetricFields(m, fill);
  const std::set<std::string> unique(fill.pointers.begin(), fill.pointers.end());
  EXPECT_EQ(unique.size(), fill.pointers.size());
  const nlohmann::json j = m.toJson();
  for (const auto& p : fill.pointers) EXPECT_TRUE(j.contains(nlohmann::json::json_pointer(p))) << p;
  const auto back = riser::analysis::RealizationMetrics::fromJson(j);
  EXPECT_EQ(back.toJson(), j);
  EXPECT_EQ(back.rms_excess_rel, m.rms_excess_rel);
  EXPECT_EQ(back.clusters.size_hist, m.clusters.size_hist);
  EXPECT_EQ(back.row_end, m.row_end);
  nlohmann::json broken = j;
  broken["clusters"].erase("wall_share");
  EXPECT_ANY_THROW(riser::analysis::RealizationMetrics::fromJson(broken));
}
