// The metric registry (analysis/MetricRegistry.hpp) is the one list of per-point metrics: its order
// fixes the bootstrap's draws (so it is pinned here), its order parameters are what
// `unstable.metric` accepts under their settings spellings, and each row reads its own field.
// Also the typed method of a critical-velocity result (Estimator, ucOf).
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/MetricRegistry.hpp"
#include "analysis/Metrics.hpp"
#include "analysis/Settings.hpp"
#include "analysis/Study.hpp"
#include "core/util/Errors.hpp"

using namespace riser::analysis;

TEST(MetricRegistry, TableOrderIsThePerPointOrder) {
  const std::vector<std::string> expected = {
      "rms_excess_relative", "dispersion_index", "rms_excess", "rms_abs", "rms_rel", "rms_profile_relative",
      "rms_fluctuation_excess_relative", "particles_per_cell", "particles_in_domain", "mean_c", "holdup_channel",
      "clusters_per_snapshot", "cluster_mean_area", "solids_in_clusters", "cluster_wall_share", "cluster_central_share",
      "wall_strands_per_snapshot", "v_shaped_per_snapshot", "cluster_mean_v_index", "cluster_births_per_pair",
      "cluster_vanishings_per_pair", "cluster_mergers_per_pair", "cluster_splits_per_pair",
      "cluster_continuations_per_pair", "cluster_growth_per_frame", "wall_cluster_vz", "wall_cluster_descending_share",
      "gas_uz_cluster", "gas_uz_wake", "gas_uz_dilute", "particle_vz_cluster", "particle_vz_wake", "particle_vz_dilute"};
  std::vector<std::string> names;
  std::set<std::string> spellings;
  for (const auto& d : metricTable()) {
    names.emplace_back(d.name);
    EXPECT_TRUE(spellings.insert(std::string(d.settingName())).second) << d.name;
    EXPECT_FALSE(d.label.empty()) << d.name;
    EXPECT_FALSE(d.unit.empty()) << d.name;
    EXPECT_NE(d.value, nullptr) << d.name;
    EXPECT_EQ(findMetric(d.name), &d);
  }
  EXPECT_EQ(names, expected);
  // Only the velocities may be negative.
  for (const auto& d : metricTable())
    EXPECT_EQ(d.is_signed, d.unit == "m/s") << d.name;
}

TEST(MetricRegistry, OrderParametersKeepTheirSettingsSpellings) {
  EXPECT_EQ(orderParameterNames(), "rms_excess_relative, rms_relative, rms_absolute, dispersion_index");
  for (const char* ok : {"rms_excess_relative", "rms_relative", "rms_absolute", "dispersion_index"})
    EXPECT_TRUE(isOrderParameter(ok)) << ok;
  // The per-point spellings and the other metrics are not order parameters.
  for (const char* no : {"rms_rel", "rms_abs", "rms_excess", "mean_c", ""}) EXPECT_FALSE(isOrderParameter(no)) << no;
  EXPECT_EQ(orderParameterMetric("rms_relative").name, "rms_rel");
  EXPECT_EQ(orderParameterMetric("rms_absolute").name, "rms_abs");
  EXPECT_THROW(orderParameterMetric("rms_rel"), std::invalid_argument);

  RealizationMetrics m;
  m.rms_excess_rel = 0.7;
  m.rms_rel = 0.9;
  m.rms_abs = 0.01;
  m.dispersion_index = 3.5;
  EXPECT_EQ(orderParameter(m, "rms_excess_relative"), 0.7);
  EXPECT_EQ(orderParameter(m, "rms_relative"), 0.9);
  EXPECT_EQ(orderParameter(m, "rms_absolute"), 0.01);
  EXPECT_EQ(orderParameter(m, "dispersion_index"), 3.5);
  EXPECT_EQ(metricValue(m, "rms_rel"), 0.9);
  EXPECT_THROW(metricValue(m, "rms_relative"), std::invalid_argument);

  // The labels the report prints for the order parameters.
  EXPECT_EQ(metricLabel("rms_excess_relative"), "relative excess RMS of c");
  EXPECT_EQ(metricLabel("rms_relative"), "relative RMS of c");
  EXPECT_EQ(metricLabel("rms_absolute"), "RMS of c");
  EXPECT_EQ(metricLabel("dispersion_index"), "dispersion index var(c)/(kappa mean c)");
  EXPECT_EQ(metricLabel("no_such_metric"), "no_such_metric");
}

TEST(MetricRegistry, SettingsNameTheValidOrderParameters) {
  try {
    parseSettings({{"unstable", {{"metric", "rms_rel"}}}}, nullptr, "spec.json");
    FAIL() << "accepted rms_rel";
  } catch (const riser::SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              "spec.json: /analysis/unstable/metric: unknown metric 'rms_rel' (valid: rms_excess_relative, rms_relative, "
              "rms_absolute, dispersion_index)");
  }
  EXPECT_EQ(parseSettings({{"unstable", {{"metric", "rms_absolute"}}}}, nullptr, "spec.json").unstable.metric,
            "rms_absolute");
}

TEST(Estimator, NamesAndPositions) {
  for (Estimator m : {Estimator::Level, Estimator::Logistic, Estimator::Onset}) EXPECT_EQ(riser::layout::estimatorFromName(toString(m)), m);
  EXPECT_EQ(toString(Estimator::Level), "level");
  EXPECT_EQ(toString(Estimator::Logistic), "logistic");
  EXPECT_EQ(toString(Estimator::Onset), "onset");
  EXPECT_FALSE(riser::layout::estimatorFromName("median"));
  std::vector<CriticalVelocity> uc(3);
  uc[kUcLevel].method = Estimator::Level;
  uc[kUcLogistic].method = Estimator::Logistic;
  uc[kUcOnset].method = Estimator::Onset;
  EXPECT_EQ(&ucOf(uc, Estimator::Logistic), &uc[1]);
  GroupResult g{nlohmann::json::object(), {}, uc, {}};
  EXPECT_EQ(g.ucOf(Estimator::Onset).method, Estimator::Onset);
  // A vector in another order is not misread.
  std::swap(uc[0], uc[1]);
  EXPECT_THROW(ucOf(uc, Estimator::Level), std::out_of_range);
  EXPECT_EQ(uc[0].toJson()["method"], "logistic");
}
