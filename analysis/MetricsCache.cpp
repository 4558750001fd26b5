//! The metrics' JSON form (RealizationMetrics::toJson / fromJson) and the per-file cache that
//! holds it (cachedMetrics): a cached runs/<id>.metrics.json is used only while its key (size,
//! mtime, settings hash, kMetricsVersion) matches the file.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "analysis/Metrics.hpp"

namespace riser::analysis {

using nlohmann::json;

namespace {

json corrJson(const Correlation& c) {
  return {{"n", c.n}, {"tau", c.tau}, {"n_eff", c.n_eff}, {"se_mean", c.se_mean}, {"se_batch", c.se_batch},
          {"batches", c.batches}};
}
Correlation corrFrom(const json& j) {
  Correlation c;
  c.n = j.at("n").get<std::size_t>();
  c.tau = j.at("tau").get<double>();
  c.n_eff = j.at("n_eff").get<double>();
  c.se_mean = j.at("se_mean").get<double>();
  c.se_batch = j.at("se_batch").get<double>();
  c.batches = j.at("batches").get<std::size_t>();
  return c;
}

}  // namespace

json RealizationMetrics::toJson() const {
  const auto& c = clusters;
  return {{"scene_hash", scene_hash},
          {"seed", seed},
          {"grid", {{"ny", ny}, {"nz", nz}, {"width", width}, {"height", height}}},
          {"frames_total", frames_total},
          {"frames_used", frames_used},
          {"rows", {row_begin, row_end}},
          {"t_first", t_first},
          {"t_last", t_last},
          {"mean_c", mean_c},
          {"holdup_channel", holdup_channel},
          {"rms_abs", rms_abs},
          {"rms_rel", rms_rel},
          {"variance_series", corrJson(variance_series)},
          {"rms_se", rms_se},
          {"rms_rel_se", rms_rel_se},
          {"rms_se_batch", rms_se_batch},
          {"kappa", kappa},
          {"dispersion_index", dispersion_index},
          {"dispersion_index_se", dispersion_index_se},
          {"rms_excess", rms_excess},
          {"rms_excess_se", rms_excess_se},
          {"rms_excess_relative", rms_excess_rel},
          {"rms_excess_relative_se", rms_excess_rel_se},
          {"rms_profile_relative", rms_profile_rel},
          {"rms_fluctuation_excess_relative", rms_fluct_excess_rel},
          {"developed_numbers",
           {{"particles_per_cell", developed.particles_per_cell},
            {"holdup_first", developed.holdup_first},
            {"holdup_second", developed.holdup_second},
            {"holdup_z", developed.holdup_z},
            {"order_first", developed.order_first},
            {"order_second", developed.order_second},
            {"order_z", developed.order_z},
            {"window_samples", developed.window_samples},
            {"window_injected", developed.window_injected},
            {"window_gain", developed.window_gain},
            {"window_left_top", developed.window_left_top},
            {"window_left_bottom", developed.window_left_bottom},
            {"window_mean_in_domain", developed.window_mean_in_domain}}},
          {"mass_balance",
           {{"ok", mass.ok},
            {"samples", mass.samples},
            {"max_discrepancy", mass.max_discrepancy},
            {"injected", mass.injected},
            {"particles_in_domain", mass.in_domain},
            {"left_top", mass.left_top},
            {"left_bottom", mass.left_bottom}}},
          {"clusters",
           {{"threshold", c.threshold},
            {"snapshots", c.snapshots},
            {"total", c.total},
            {"per_snapshot", c.per_snapshot},
            {"mean_cells", c.mean_cells},
            {"mean_area", c.mean_area},
            {"mean_solids", c.mean_solids},
            {"solids_in_clusters", c.solids_in_clusters},
            {"wall_share", c.wall_share},
            {"central_share", c.central_share},
            {"mean_y_over_w", c.mean_y_over_w},
            {"mean_aspect", c.mean_aspect},
            {"mean_v_index", c.mean_v_index},
            {"largest_area", c.largest_area},
            {"wall_strands", c.wall_strands},
            {"v_shaped", c.v_shaped},
            {"other", c.other},
            {"size_hist", c.size_hist},
            {"position_hist", c.position_hist}}},
          {"dynamics", analysis::toJson(dynamics)}};
}

RealizationMetrics RealizationMetrics::fromJson(const json& j) {
  RealizationMetrics m;
  m.scene_hash = j.at("scene_hash").get<std::string>();
  m.seed = j.at("seed").get<long long>();
  m.ny = j.at("grid").at("ny").get<int>();
  m.nz = j.at("grid").at("nz").get<int>();
  m.width = j.at("grid").at("width").get<double>();
  m.height = j.at("grid").at("height").get<double>();
  m.frames_total = j.at("frames_total").get<long long>();
  m.frames_used = j.at("frames_used").get<long long>();
  m.row_begin = j.at("rows").at(0).get<int>();
  m.row_end = j.at("rows").at(1).get<int>();
  m.t_first = j.at("t_first").get<double>();
  m.t_last = j.at("t_last").get<double>();
  m.mean_c = j.at("mean_c").get<double>();
  m.holdup_channel = j.at("holdup_channel").get<double>();
  m.rms_abs = j.at("rms_abs").get<double>();
  m.rms_rel = j.at("rms_rel").get<double>();
  m.variance_series = corrFrom(j.at("variance_series"));
  m.rms_se = j.at("rms_se").get<double>();
  m.rms_rel_se = j.at("rms_rel_se").get<double>();
  m.rms_se_batch = j.at("rms_se_batch").get<double>();
  m.kappa = j.at("kappa").get<double>();
  m.dispersion_index = j.at("dispersion_index").get<double>();
  m.dispersion_index_se = j.at("dispersion_index_se").get<double>();
  m.rms_excess = j.at("rms_excess").get<double>();
  m.rms_excess_se = j.at("rms_excess_se").get<double>();
  m.rms_excess_rel = j.at("rms_excess_relative").get<double>();
  m.rms_excess_rel_se = j.at("rms_excess_relative_se").get<double>();
  m.rms_profile_rel = j.at("rms_profile_relative").get<double>();
  m.rms_fluct_excess_rel = j.at("rms_fluctuation_excess_relative").get<double>();
  const json& dn = j.at("developed_numbers");
  auto& d = m.developed;
  d.particles_per_cell = dn.at("particles_per_cell").get<double>();
  d.holdup_first = dn.at("holdup_first").get<double>();
  d.holdup_second = dn.at("holdup_second").get<double>();
  d.holdup_z = dn.at("holdup_z").get<double>();
  d.order_first = dn.at("order_first").get<double>();
  d.order_second = dn.at("order_second").get<double>();
  d.order_z = dn.at("order_z").get<double>();
  d.window_samples = dn.at("window_samples").get<long long>();
  d.window_injected = dn.at("window_injected").get<long long>();
  d.window_gain = dn.at("window_gain").get<long long>();
  d.window_left_top = dn.at("window_left_top").get<long long>();
  d.window_left_bottom = dn.at("window_left_bottom").get<long long>();
  d.window_mean_in_domain = dn.at("window_mean_in_domain").get<double>();
  const json& mb = j.at("mass_balance");
  m.mass.ok = mb.at("ok").get<bool>();
  m.mass.samples = mb.at("samples").get<long long>();
  m.mass.max_discrepancy = mb.at("max_discrepancy").get<long long>();
  m.mass.injected = mb.at("injected").get<long long>();
  m.mass.in_domain = mb.at("particles_in_domain").get<long long>();
  m.mass.left_top = mb.at("left_top").get<long long>();
  m.mass.left_bottom = mb.at("left_bottom").get<long long>();
  const json& c = j.at("clusters");
  auto& s = m.clusters;
  s.threshold = c.at("threshold").get<double>();
  s.snapshots = c.at("snapshots").get<long long>();
  s.total = c.at("total").get<long long>();
  s.per_snapshot = c.at("per_snapshot").get<double>();
  s.mean_cells = c.at("mean_cells").get<double>();
  s.mean_area = c.at("mean_area").get<double>();
  s.mean_solids = c.at("mean_solids").get<double>();
  s.solids_in_clusters = c.at("solids_in_clusters").get<double>();
  s.wall_share = c.at("wall_share").get<double>();
  s.central_share = c.at("central_share").get<double>();
  s.mean_y_over_w = c.at("mean_y_over_w").get<double>();
  s.mean_aspect = c.at("mean_aspect").get<double>();
  s.mean_v_index = c.at("mean_v_index").get<double>();
  s.largest_area = c.at("largest_area").get<double>();
  s.wall_strands = c.at("wall_strands").get<long long>();
  s.v_shaped = c.at("v_shaped").get<long long>();
  s.other = c.at("other").get<long long>();
  s.size_hist = c.at("size_hist").get<std::vector<long long>>();
  s.position_hist = c.at("position_hist").get<std::vector<long long>>();
  if (s.size_hist.size() != kSizeBins || s.position_hist.size() != kPositionBins)
    throw std::runtime_error("histogram size mismatch");
  m.dynamics = dynamicsFromJson(j.at("dynamics"));
  return m;
}

namespace {
json fileKey(const std::string& path, const AnalysisSettings& settings) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw IoError(path + ": no such file");
  long long mtimeNs = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return {{"size", static_cast<long long>(st.st_size)}, {"mtime_ns", mtimeNs}, {"settings_hash", settings.hash()},
          {"metrics_version", kMetricsVersion}};
}
}  // namespace

RealizationMetrics cachedMetrics(const std::string& path, const std::string& cachePath,
                                 const AnalysisSettings& settings, bool* fromCache) {
  json key = fileKey(path, settings);
  if (fromCache) *fromCache = false;
  {
    std::ifstream in(cachePath);
    if (in) {
      try {
        json j = json::parse(in);
        if (j.at("key") == key) {
          auto m = RealizationMetrics::fromJson(j.at("metrics"));
          if (fromCache) *fromCache = true;
          return m;
        }
      } catch (const std::exception&) {
        // A damaged cache is recomputed, never trusted.
      }
    }
  }
  RealizationMetrics m = computeMetrics(path, settings);
  json j = {{"key", key}, {"file", path}, {"metrics", m.toJson()}};
  std::string tmp = cachePath + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw IoError(cachePath + ": cannot write the metrics cache");
    out << j.dump(1) << "\n";
    if (!out) throw IoError(cachePath + ": cannot write the metrics cache");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, cachePath, ec);
  if (ec) throw IoError(cachePath + ": cannot rename the metrics cache: " + ec.message());
  return m;
}

}  // namespace riser::analysis
