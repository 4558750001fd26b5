#include "analysis/MetricRegistry.hpp"

#include <cmath>
#include <stdexcept>

#include "analysis/Metrics.hpp"

namespace riser::analysis {

namespace {

double perSnapshot(const RealizationMetrics& m, long long count) {
  return count / (m.clusters.snapshots > 0 ? static_cast<double>(m.clusters.snapshots) : 1.0);
}
double perPair(const RealizationMetrics& m, long long count) {
  return count / (m.dynamics.pairs > 0 ? static_cast<double>(m.dynamics.pairs) : 1.0);
}

using M = const RealizationMetrics&;

// clang-format off
constexpr MetricDef kMetricTable[] = {
    // name, label, unit, signed, order parameter (its place), settings spelling, value
    {"rms_excess_relative", "relative excess RMS of c", "-", false, 1, "", [](M m) { return m.rms_excess_rel; }},
    {"dispersion_index", "dispersion index var(c)/(kappa mean c)", "-", false, 4, "", [](M m) { return m.dispersion_index; }},
    {"rms_excess", "excess RMS of c", "-", false, 0, "", [](M m) { return m.rms_excess; }},
    {"rms_abs", "RMS of c", "-", false, 3, "rms_absolute", [](M m) { return m.rms_abs; }},
    {"rms_rel", "relative RMS of c", "-", false, 2, "rms_relative", [](M m) { return m.rms_rel; }},
    {"rms_profile_relative", "steady-profile relative RMS of c", "-", false, 0, "", [](M m) { return m.rms_profile_rel; }},
    {"rms_fluctuation_excess_relative", "relative excess RMS of c about its time mean per cell", "-", false, 0, "",
     [](M m) { return m.rms_fluct_excess_rel; }},
    {"particles_per_cell", "simulated particles per developed cell", "particles", false, 0, "",
     [](M m) { return m.developed.particles_per_cell; }},
    {"particles_in_domain", "simulated particles in the domain (window mean)", "particles", false, 0, "",
     [](M m) { return m.developed.window_mean_in_domain; }},
    {"mean_c", "hold-up mean c of the developed region", "-", false, 0, "", [](M m) { return m.mean_c; }},
    {"holdup_channel", "hold-up of the whole channel", "-", false, 0, "", [](M m) { return m.holdup_channel; }},
    {"clusters_per_snapshot", "clusters per snapshot", "count", false, 0, "", [](M m) { return m.clusters.per_snapshot; }},
    {"cluster_mean_area", "mean cluster area", "m^2", false, 0, "", [](M m) { return m.clusters.mean_area; }},
    {"solids_in_clusters", "share of the solids in clusters", "-", false, 0, "", [](M m) { return m.clusters.solids_in_clusters; }},
    {"cluster_wall_share", "near-wall share of the clusters' solids", "-", false, 0, "", [](M m) { return m.clusters.wall_share; }},
    {"cluster_central_share", "central-band share of the clusters' solids", "-", false, 0, "",
     [](M m) { return m.clusters.central_share; }},
    {"wall_strands_per_snapshot", "wall strands per snapshot", "count", false, 0, "",
     [](M m) { return perSnapshot(m, m.clusters.wall_strands); }},
    {"v_shaped_per_snapshot", "V-shaped clusters per snapshot", "count", false, 0, "",
     [](M m) { return perSnapshot(m, m.clusters.v_shaped); }},
    {"cluster_mean_v_index", "mean V-index of the clusters", "-", false, 0, "", [](M m) { return m.clusters.mean_v_index; }},
    // Cluster dynamics (per pair of consecutive snapshots) and velocities (ClusterDynamics.hpp).
    {"cluster_births_per_pair", "cluster births per snapshot pair", "count", false, 0, "",
     [](M m) { return perPair(m, m.dynamics.born); }},
    {"cluster_vanishings_per_pair", "cluster vanishings per snapshot pair", "count", false, 0, "",
     [](M m) { return perPair(m, m.dynamics.vanished); }},
    {"cluster_mergers_per_pair", "cluster mergers per snapshot pair", "count", false, 0, "",
     [](M m) { return perPair(m, m.dynamics.merged); }},
    {"cluster_splits_per_pair", "cluster splits per snapshot pair", "count", false, 0, "",
     [](M m) { return perPair(m, m.dynamics.split); }},
    {"cluster_continuations_per_pair", "cluster continuations per snapshot pair", "count", false, 0, "",
     [](M m) { return perPair(m, m.dynamics.continued); }},
    {"cluster_growth_per_frame", "cluster area growth factor per frame interval", "-", false, 0, "",
     [](M m) { return std::exp(m.dynamics.growth_log_mean); }},
    {"wall_cluster_vz", "mean vertical velocity of the wall clusters", "m/s", true, 0, "", [](M m) { return m.dynamics.wall_vz; }},
    {"wall_cluster_descending_share", "share of the wall clusters moving down", "-", false, 0, "",
     [](M m) { return m.dynamics.wall_descending_share; }},
    {"gas_uz_cluster", "vertical gas velocity in clusters", "m/s", true, 0, "", [](M m) { return m.dynamics.gas_uz_cluster; }},
    {"gas_uz_wake", "vertical gas velocity in the clusters' wakes", "m/s", true, 0, "", [](M m) { return m.dynamics.gas_uz_wake; }},
    {"gas_uz_dilute", "vertical gas velocity in the dilute phase", "m/s", true, 0, "", [](M m) { return m.dynamics.gas_uz_dilute; }},
    {"particle_vz_cluster", "vertical particle velocity in clusters", "m/s", true, 0, "",
     [](M m) { return m.dynamics.part_vz_cluster; }},
    {"particle_vz_wake", "vertical particle velocity in the clusters' wakes", "m/s", true, 0, "",
     [](M m) { return m.dynamics.part_vz_wake; }},
    {"particle_vz_dilute", "vertical particle velocity in the dilute phase", "m/s", true, 0, "",
     [](M m) { return m.dynamics.part_vz_dilute; }},
};
// clang-format on

}  // namespace

std::span<const MetricDef> metricTable() { return kMetricTable; }

const MetricDef* findMetric(std::string_view name) {
  for (const auto& d : kMetricTable)
    if (d.name == name) return &d;
  return nullptr;
}

const MetricDef* findOrderParameter(std::string_view metric) {
  for (const auto& d : kMetricTable)
    if (d.order_parameter > 0 && d.settingName() == metric) return &d;
  return nullptr;
}

bool isOrderParameter(const std::string& metric) { return findOrderParameter(metric) != nullptr; }

const MetricDef& orderParameterMetric(const std::string& metric) {
  if (const MetricDef* d = findOrderParameter(metric)) return *d;
  throw std::invalid_argument("unknown order parameter " + metric);
}

std::string orderParameterNames() {
  std::string out;
  for (int k = 1;; ++k) {
    const MetricDef* found = nullptr;
    for (const auto& d : kMetricTable)
      if (d.order_parameter == k) found = &d;
    if (!found) return out;
    out += (out.empty() ? "" : ", ") + std::string(found->settingName());
  }
}

double metricValue(const RealizationMetrics& m, const std::string& name) {
  if (const MetricDef* d = findMetric(name)) return d->value(m);
  throw std::invalid_argument("unknown metric " + name);
}

double orderParameter(const RealizationMetrics& m, const std::string& metric) {
  return orderParameterMetric(metric).value(m);
}

std::string metricLabel(const std::string& name) {
  const MetricDef* d = findOrderParameter(name);
  if (!d) d = findMetric(name);
  return d ? std::string(d->label) : name;
}

}  // namespace riser::analysis
