#include "analysis/Settings.hpp"

#include <cmath>
#include <set>

#include "analysis/MetricRegistry.hpp"
#include "core/util/Errors.hpp"
#include "core/util/Hash.hpp"

namespace riser::analysis {
namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& origin, const std::string& path, const std::string& what) {
  throw SceneError(origin + ": " + path + ": " + what);
}

void checkKeys(const json& obj, const std::set<std::string>& allowed, const std::string& origin,
               const std::string& path) {
  if (!obj.is_object()) bad(origin, path, "expected an object");
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!allowed.count(it.key())) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      bad(origin, path + "/" + it.key(), "unknown key (allowed: " + list + ")");
    }
  }
}

double getNumber(const json& obj, const std::string& key, double def, double lo, double hi,
                 const std::string& origin, const std::string& path) {
  if (!obj.contains(key)) return def;
  const json& v = obj.at(key);
  if (!v.is_number()) bad(origin, path + "/" + key, "expected a number");
  double x = v.get<double>();
  if (!(x >= lo && x <= hi))
    bad(origin, path + "/" + key, "expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                      "], got " + v.dump());
  return x;
}

long long getInt(const json& obj, const std::string& key, long long def, long long lo, long long hi,
                 const std::string& origin, const std::string& path) {
  if (!obj.contains(key)) return def;
  const json& v = obj.at(key);
  if (!v.is_number_integer()) bad(origin, path + "/" + key, "expected an integer");
  long long x = v.get<long long>();
  if (x < lo || x > hi)
    bad(origin, path + "/" + key,
        "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
  return x;
}

}  // namespace

AnalysisSettings parseSettings(const json& analysis, const json& developed, const std::string& origin) {
  AnalysisSettings s;
  const double inf = std::numeric_limits<double>::infinity();
  if (!developed.is_null()) {
    // extend_to / extend_step: the ensemble's continuation rule (docs/ENSEMBLE.md), not the region.
    checkKeys(developed, {"t_discard", "z_min", "z_max", "extend_to", "extend_step"}, origin, "/developed");
    s.developed.given = true;
    s.developed.t_discard = getNumber(developed, "t_discard", 0.0, 0.0, inf, origin, "/developed");
    s.developed.z_min = getNumber(developed, "z_min", 0.0, 0.0, inf, origin, "/developed");
    s.developed.z_max = getNumber(developed, "z_max", inf, 0.0, inf, origin, "/developed");
    if (s.developed.z_max <= s.developed.z_min) bad(origin, "/developed/z_max", "must be greater than z_min");
  }
  if (analysis.is_null()) return s;
  const std::string a = "/analysis";
  checkKeys(analysis,
            {"velocity_key", "confidence", "significance", "cluster", "unstable", "bootstrap", "sequence_frames", "sequence_interval",
             "exclude_mass_imbalance", "developed_check", "onset", "sensitivity_outputs", "filter"},
            origin, a);
  if (analysis.contains("velocity_key")) {
    if (!analysis["velocity_key"].is_string()) bad(origin, a + "/velocity_key", "expected a string");
    s.velocity_key = analysis["velocity_key"].get<std::string>();
  }
  s.confidence = getNumber(analysis, "confidence", s.confidence, 0.5, 0.999, origin, a);
  s.significance = getNumber(analysis, "significance", s.significance, 1e-6, 0.5, origin, a);
  s.sequence_frames = static_cast<int>(getInt(analysis, "sequence_frames", s.sequence_frames, 1, 64, origin, a));
  s.sequence_interval = getNumber(analysis, "sequence_interval", s.sequence_interval, 0.0, 1e6, origin, a);
  if (analysis.contains("exclude_mass_imbalance")) {
    if (!analysis["exclude_mass_imbalance"].is_boolean()) bad(origin, a + "/exclude_mass_imbalance", "expected a boolean");
    s.exclude_mass_imbalance = analysis["exclude_mass_imbalance"].get<bool>();
  }
  if (analysis.contains("sensitivity_outputs")) {
    const json& v = analysis["sensitivity_outputs"];
    const std::string p = a + "/sensitivity_outputs";
    if (!v.is_array() || v.empty())
      bad(origin, p, "expected a non-empty array of per-point metric names or \"unstable\", got " + v.dump());
    std::vector<std::string> names;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string pi = p + "/" + std::to_string(i);
      if (!v[i].is_string()) bad(origin, pi, "expected a string, got " + v[i].dump());
      std::string name = v[i].get<std::string>();
      if (name != "unstable" && !findMetric(name)) {
        std::string valid;
        for (const auto& d : metricTable()) valid += std::string(d.name) + ", ";
        bad(origin, pi, "unknown output '" + name + "' (valid: " + valid + "unstable)");
      }
      for (const auto& n : names)
        if (n == name) bad(origin, pi, "'" + name + "' is listed twice");
      names.push_back(std::move(name));
    }
    s.sensitivity_outputs = std::move(names);
  }
  if (analysis.contains("cluster")) {
    const json& c = analysis["cluster"];
    const std::string p = a + "/cluster";
    checkKeys(c,
              {"threshold_factor", "threshold", "connectivity", "min_cells", "wall_band", "wall_share_min",
               "central_band", "v_index_min"},
              origin, p);
    auto& cs = s.cluster;
    cs.threshold_factor = getNumber(c, "threshold_factor", cs.threshold_factor, 1e-9, 1e9, origin, p);
    if (c.contains("threshold") && !c["threshold"].is_null())
      cs.threshold = getNumber(c, "threshold", cs.threshold, 0.0, 1.0, origin, p);
    cs.connectivity = static_cast<int>(getInt(c, "connectivity", cs.connectivity, 4, 8, origin, p));
    if (cs.connectivity != 4 && cs.connectivity != 8) bad(origin, p + "/connectivity", "expected 4 or 8");
    cs.min_cells = static_cast<int>(getInt(c, "min_cells", cs.min_cells, 1, 1000000, origin, p));
    cs.wall_band = getNumber(c, "wall_band", cs.wall_band, 0.0, 0.5, origin, p);
    cs.wall_share_min = getNumber(c, "wall_share_min", cs.wall_share_min, 0.0, 1.0, origin, p);
    cs.central_band = getNumber(c, "central_band", cs.central_band, 0.0, 0.5, origin, p);
    cs.v_index_min = getNumber(c, "v_index_min", cs.v_index_min, -1e9, 1e9, origin, p);
  }
  if (analysis.contains("unstable")) {
    const json& u = analysis["unstable"];
    const std::string p = a + "/unstable";
    checkKeys(u, {"metric", "threshold", "magnitude_min_seeds"}, origin, p);
    if (u.contains("metric")) {
      if (!u["metric"].is_string()) bad(origin, p + "/metric", "expected a string");
      s.unstable.metric = u["metric"].get<std::string>();
      if (!isOrderParameter(s.unstable.metric))
        bad(origin, p + "/metric",
            "unknown metric '" + s.unstable.metric + "' (valid: " + orderParameterNames() + ")");
    }
    s.unstable.threshold = getNumber(u, "threshold", s.unstable.threshold, 0.0, inf, origin, p);
    s.unstable.magnitude_min_seeds = static_cast<std::size_t>(
        getInt(u, "magnitude_min_seeds", static_cast<long long>(s.unstable.magnitude_min_seeds), 1, 1000000, origin, p));
  }
  if (analysis.contains("developed_check")) {
    const json& d = analysis["developed_check"];
    const std::string p = a + "/developed_check";
    checkKeys(d, {"min_particles_per_cell", "stationarity_z", "max_relative_drift", "max_accumulation", "max_bottom_outflow"},
              origin, p);
    auto& dc = s.check;
    dc.min_particles_per_cell = getNumber(d, "min_particles_per_cell", dc.min_particles_per_cell, 0.0, 1e9, origin, p);
    dc.stationarity_z = getNumber(d, "stationarity_z", dc.stationarity_z, 0.0, 1e9, origin, p);
    dc.max_relative_drift = getNumber(d, "max_relative_drift", dc.max_relative_drift, 0.0, 1e9, origin, p);
    dc.max_accumulation = getNumber(d, "max_accumulation", dc.max_accumulation, 0.0, 1.0, origin, p);
    dc.max_bottom_outflow = getNumber(d, "max_bottom_outflow", dc.max_bottom_outflow, 0.0, 1.0, origin, p);
  }
  if (analysis.contains("filter")) {
    const json& fb = analysis["filter"];
    const std::string p = a + "/filter";
    if (!fb.is_object()) bad(origin, p, "expected an object {\"width\": metres, \"height\": metres}, got " + fb.dump());
    checkKeys(fb, {"width", "height"}, origin, p);
    if (!fb.contains("width") || !fb.contains("height"))
      bad(origin, p, "expected both \"width\" and \"height\" (the box in metres, e.g. {\"width\": 0.004, \"height\": 0.02})");
    s.filter.width = getNumber(fb, "width", s.filter.width, 1e-9, inf, origin, p);
    s.filter.height = getNumber(fb, "height", s.filter.height, 1e-9, inf, origin, p);
    s.filter.given = true;
  }
  if (analysis.contains("onset")) {
    const json& o = analysis["onset"];
    const std::string p = a + "/onset";
    checkKeys(o, {"floor", "prior_df"}, origin, p);
    s.onset.floor = getNumber(o, "floor", s.onset.floor, 1e-12, 1e9, origin, p);
    s.onset.prior_df = getNumber(o, "prior_df", s.onset.prior_df, 0.0, 1e6, origin, p);
  }
  if (analysis.contains("bootstrap")) {
    const json& b = analysis["bootstrap"];
    const std::string p = a + "/bootstrap";
    checkKeys(b, {"resamples", "seed"}, origin, p);
    s.bootstrap_resamples = static_cast<int>(getInt(b, "resamples", s.bootstrap_resamples, 50, 1000000, origin, p));
    s.bootstrap_seed = static_cast<std::uint64_t>(
        getInt(b, "seed", static_cast<long long>(s.bootstrap_seed), 0, (1LL << 62), origin, p));
  }
  return s;
}

nlohmann::json AnalysisSettings::toJson() const {
  json j;
  j["developed"] = {{"t_discard", developed.t_discard},
                    {"z_min", developed.z_min},
                    {"z_max", std::isfinite(developed.z_max) ? json(developed.z_max) : json(nullptr)},
                    {"given", developed.given}};
  j["cluster"] = {{"threshold_factor", cluster.threshold_factor},
                  {"threshold", cluster.threshold >= 0 ? json(cluster.threshold) : json(nullptr)},
                  {"connectivity", cluster.connectivity},
                  {"min_cells", cluster.min_cells},
                  {"wall_band", cluster.wall_band},
                  {"wall_share_min", cluster.wall_share_min},
                  {"central_band", cluster.central_band},
                  {"v_index_min", cluster.v_index_min}};
  j["unstable"] = {{"metric", unstable.metric}, {"threshold", unstable.threshold}};
  // Only when not the default: the settings hash keys the metrics cache, which this does not change.
  if (unstable.magnitude_min_seeds != UnstableRule{}.magnitude_min_seeds)
    j["unstable"]["magnitude_min_seeds"] = unstable.magnitude_min_seeds;
  j["developed_check"] = {{"min_particles_per_cell", check.min_particles_per_cell},
                          {"stationarity_z", check.stationarity_z},
                          {"max_relative_drift", check.max_relative_drift},
                          {"max_accumulation", check.max_accumulation},
                          {"max_bottom_outflow", check.max_bottom_outflow}};
  j["onset"] = {{"floor", onset.floor}, {"prior_df", onset.prior_df}};
  // Only when given: the default box is the solver cell on the paper's grid, where nothing changes;
  // the metrics cache records the box each file was analysed on (MetricsCache.cpp).
  if (filter.given) j["filter"] = {{"width", filter.width}, {"height", filter.height}};
  j["velocity_key"] = velocity_key;
  j["confidence"] = confidence;
  j["significance"] = significance;
  j["bootstrap"] = {{"resamples", bootstrap_resamples}, {"seed", bootstrap_seed}};
  j["sequence_frames"] = sequence_frames;
  j["sequence_interval"] = sequence_interval;
  j["exclude_mass_imbalance"] = exclude_mass_imbalance;
  if (sensitivity_outputs) j["sensitivity_outputs"] = *sensitivity_outputs;
  return j;
}

std::string AnalysisSettings::hash() const {
  // Only what changes per-realization metrics enters the cache key.
  json j = toJson();
  json k = {{"developed", j["developed"]}, {"cluster", j["cluster"]}, {"version", kMetricsVersion}};
  k["developed"].erase("given");
  return hex16(fnv1a64(k.dump()));
}

}  // namespace riser::analysis
