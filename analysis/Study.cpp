#include "analysis/Study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "core/util/Errors.hpp"
#include "core/util/Hash.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

const std::vector<std::string>& pointMetricNames() {
  static const std::vector<std::string> names = {
      "rms_abs",          "rms_rel",           "mean_c",          "holdup_channel",  "clusters_per_snapshot",
      "cluster_mean_area", "solids_in_clusters", "cluster_wall_share", "wall_strands_per_snapshot",
      "v_shaped_per_snapshot", "cluster_mean_v_index"};
  return names;
}

double metricValue(const RealizationMetrics& m, const std::string& n) {
  const auto& c = m.clusters;
  const double snaps = c.snapshots > 0 ? static_cast<double>(c.snapshots) : 1.0;
  if (n == "rms_abs") return m.rms_abs;
  if (n == "rms_rel") return m.rms_rel;
  if (n == "mean_c") return m.mean_c;
  if (n == "holdup_channel") return m.holdup_channel;
  if (n == "clusters_per_snapshot") return c.per_snapshot;
  if (n == "cluster_mean_area") return c.mean_area;
  if (n == "solids_in_clusters") return c.solids_in_clusters;
  if (n == "cluster_wall_share") return c.wall_share;
  if (n == "wall_strands_per_snapshot") return c.wall_strands / snaps;
  if (n == "v_shaped_per_snapshot") return c.v_shaped / snaps;
  if (n == "cluster_mean_v_index") return c.mean_v_index;
  throw std::invalid_argument("unknown metric " + n);
}

namespace {

[[noreturn]] void bad(const std::string& origin, const std::string& path, const std::string& what) {
  throw SceneError(origin + ": " + path + ": " + what);
}

std::string str(const json& o, const std::string& key, const std::string& origin, const std::string& path,
                bool required = true) {
  if (!o.contains(key)) {
    if (required) bad(origin, path + "/" + key, "missing");
    return "";
  }
  if (!o[key].is_string()) bad(origin, path + "/" + key, "expected a string");
  return o[key].get<std::string>();
}

json optNum(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json intervalJson(const std::optional<Interval>& i) {
  if (!i) return nullptr;
  return json::array({optNum(i->lo), optNum(i->hi)});
}

json summaryJson(const Summary& s) {
  return {{"n", s.n}, {"mean", optNum(s.mean)}, {"sd", optNum(s.sd)}, {"se", optNum(s.se)},
          {"t_ci", intervalJson(s.t_ci)}, {"bootstrap_ci", intervalJson(s.boot_ci)}};
}

json entryJson(const IndexEntry& e) {
  json j = {{"id", e.id}, {"point_id", e.point_id}, {"seed_index", e.seed_index}, {"seed", e.seed},
            {"values", e.values}, {"scene_hash", e.scene_hash}, {"path", e.path}, {"status", e.status}};
  if (!e.error.empty()) j["error"] = e.error;
  return j;
}

}  // namespace

std::vector<IndexEntry> parseIndexRealizations(const json& index, const std::string& origin) {
  if (!index.is_object()) bad(origin, "", "expected a JSON object");
  if (!index.contains("realizations") || !index["realizations"].is_array())
    bad(origin, "/realizations", "missing or not an array");
  std::vector<IndexEntry> out;
  const json& rs = index["realizations"];
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const std::string p = "/realizations/" + std::to_string(i);
    const json& r = rs[i];
    if (!r.is_object()) bad(origin, p, "expected an object");
    IndexEntry e;
    e.id = str(r, "id", origin, p);
    e.point_id = str(r, "point_id", origin, p);
    e.path = str(r, "path", origin, p);
    e.status = str(r, "status", origin, p);
    e.scene_hash = str(r, "scene_hash", origin, p);
    e.error = str(r, "error", origin, p, false);
    if (r.contains("seed_index")) {
      if (!r["seed_index"].is_number_integer()) bad(origin, p + "/seed_index", "expected an integer");
      e.seed_index = r["seed_index"].get<int>();
    }
    if (r.contains("seed")) {
      if (!r["seed"].is_number_integer()) bad(origin, p + "/seed", "expected an integer");
      e.seed = r["seed"].get<long long>();
    }
    e.values = r.value("values", json::object());
    if (!e.values.is_object()) bad(origin, p + "/values", "expected an object");
    static const std::vector<std::string> statuses = {"done", "failed", "missing", "running"};
    if (std::find(statuses.begin(), statuses.end(), e.status) == statuses.end())
      bad(origin, p + "/status", "unknown status '" + e.status + "' (valid: done, failed, missing, running)");
    out.push_back(std::move(e));
  }
  return out;
}

StudyResult analyzeStudy(const std::string& studyDir, const json& index, const AnalysisSettings& settings,
                         std::ostream& log) {
  const std::string origin = (fs::path(studyDir) / "index.json").string();
  StudyResult r;
  r.settings = settings;
  r.name = index.value("name", fs::path(studyDir).filename().string());
  r.program_version = index.contains("program_version") && index["program_version"].is_string()
                          ? index["program_version"].get<std::string>()
                          : "";
  if (index.contains("grid_keys")) {
    if (!index["grid_keys"].is_array()) bad(origin, "/grid_keys", "expected an array of strings");
    for (const auto& k : index["grid_keys"]) {
      if (!k.is_string()) bad(origin, "/grid_keys", "expected an array of strings");
      r.grid_keys.push_back(k.get<std::string>());
    }
  }
  r.velocity_in_grid = std::find(r.grid_keys.begin(), r.grid_keys.end(), settings.velocity_key) != r.grid_keys.end();
  if (!settings.developed.given)
    r.warnings.push_back("no developed region in index.json or the spec: all snapshots and heights were used");

  auto entries = parseIndexRealizations(index, origin);
  r.counts.planned = entries.size();

  // Points in index order (then any point only named by realizations).
  std::map<std::string, std::size_t> pointIndex;
  if (index.contains("points") && index["points"].is_array()) {
    for (std::size_t i = 0; i < index["points"].size(); ++i) {
      const json& p = index["points"][i];
      const std::string path = "/points/" + std::to_string(i);
      if (!p.is_object()) bad(origin, path, "expected an object");
      PointResult pr;
      pr.point_id = str(p, "point_id", origin, path);
      pr.scene_hash = str(p, "scene_hash", origin, path, false);
      pr.values = p.value("values", json::object());
      pointIndex[pr.point_id] = r.points.size();
      r.points.push_back(std::move(pr));
    }
  }
  for (const auto& e : entries) {
    if (!pointIndex.count(e.point_id)) {
      PointResult pr;
      pr.point_id = e.point_id;
      pr.scene_hash = e.scene_hash;
      pr.values = e.values;
      pointIndex[e.point_id] = r.points.size();
      r.points.push_back(std::move(pr));
    }
    ++r.points[pointIndex[e.point_id]].planned;
  }
  for (auto& p : r.points) {
    auto it = p.values.find(settings.velocity_key);
    p.velocity = (it != p.values.end() && it->is_number()) ? it->get<double>()
                                                           : std::numeric_limits<double>::quiet_NaN();
  }

  std::size_t k = 0;
  for (const auto& e : entries) {
    ++k;
    if (e.status == "failed") {
      ++r.counts.failed;
      r.failed.push_back(e);
      continue;
    }
    if (e.status != "done") {
      if (e.status == "running") ++r.counts.running;
      else ++r.counts.missing;
      r.not_done.push_back(e);
      continue;
    }
    ++r.counts.done;
    fs::path file = fs::path(studyDir) / e.path;
    std::string id = e.id.empty() ? file.stem().string() : e.id;
    fs::path cache = fs::path(studyDir) / "runs" / (id + ".metrics.json");
    try {
      if (!fs::exists(file)) throw RealizationRejected(file.string() + ": file missing although the index says done");
      fs::create_directories(cache.parent_path());
      IncludedRealization inc;
      inc.entry = e;
      inc.metrics = cachedMetrics(file.string(), cache.string(), settings, &inc.from_cache);
      if (inc.metrics.scene_hash != e.scene_hash)
        throw RealizationRejected(file.string() + ": scene_hash " + inc.metrics.scene_hash + " differs from the index's " +
                                  e.scene_hash + " (a foreign or stale file)");
      if (e.seed != 0 && inc.metrics.seed != e.seed)
        throw RealizationRejected(file.string() + ": seed " + std::to_string(inc.metrics.seed) +
                                  " differs from the index's " + std::to_string(e.seed));
      auto it = e.values.find(settings.velocity_key);
      inc.velocity = (it != e.values.end() && it->is_number()) ? it->get<double>()
                                                               : r.points[pointIndex[e.point_id]].velocity;
      double um = settings.unstable.metric == "rms_absolute" ? inc.metrics.rms_abs : inc.metrics.rms_rel;
      inc.unstable = um > settings.unstable.threshold;
      if (inc.from_cache) ++r.counts.from_cache;
      r.points[pointIndex[e.point_id]].members.push_back(r.included.size());
      r.included.push_back(std::move(inc));
    } catch (const std::exception& ex) {
      // Corrupt, foreign or rejected files are listed with the reason and never averaged in.
      r.excluded.push_back({e, ex.what()});
    }
    log << "\ranalyze: " << k << "/" << entries.size() << " realizations read" << std::flush;
  }
  if (!entries.empty()) log << "\n";
  r.counts.included = r.included.size();
  r.counts.excluded = r.excluded.size();

  // Per point: summaries over seeds and pooled histograms.
  for (auto& p : r.points) {
    Rng rng(settings.bootstrap_seed ^ fnv1a64(p.point_id));
    for (const auto& name : pointMetricNames()) {
      std::vector<double> x;
      for (std::size_t i : p.members) x.push_back(metricValue(r.included[i].metrics, name));
      p.metrics.push_back({name, summarize(x, settings.confidence, settings.bootstrap_resamples, rng)});
    }
    std::size_t nu = 0;
    for (std::size_t i : p.members) nu += r.included[i].unstable ? 1 : 0;
    p.unstable_fraction = p.members.empty() ? 0.0 : static_cast<double>(nu) / p.members.size();
    auto pool = [&](bool size, std::vector<double>& mean_, std::vector<double>& se, std::vector<long long>& tot) {
      int bins = size ? kSizeBins : kPositionBins;
      mean_.assign(bins, 0.0);
      se.assign(bins, 0.0);
      tot.assign(bins, 0);
      for (int b = 0; b < bins; ++b) {
        std::vector<double> f;
        for (std::size_t i : p.members) {
          const auto& c = r.included[i].metrics.clusters;
          long long cnt = size ? c.size_hist[b] : c.position_hist[b];
          tot[b] += cnt;
          f.push_back(c.snapshots > 0 ? static_cast<double>(cnt) / c.snapshots : 0.0);
        }
        mean_[b] = mean(f);
        se[b] = f.size() > 1 ? sampleSd(f) / std::sqrt(static_cast<double>(f.size())) : 0.0;
      }
    };
    pool(true, p.size_mean, p.size_se, p.size_total);
    pool(false, p.position_mean, p.position_se, p.position_total);
    for (std::size_t i : p.members)
      if (!p.representative || r.included[i].entry.seed_index < r.included[*p.representative].entry.seed_index)
        p.representative = i;
  }

  // Critical velocity per group of points sharing the other grid keys.
  if (r.velocity_in_grid) {
    std::map<std::string, std::size_t> groupIndex;
    for (std::size_t pi = 0; pi < r.points.size(); ++pi) {
      json fixed = json::object();
      for (const auto& key : r.grid_keys)
        if (key != settings.velocity_key && r.points[pi].values.contains(key)) fixed[key] = r.points[pi].values[key];
      std::string gk = fixed.dump();
      if (!groupIndex.count(gk)) {
        groupIndex[gk] = r.groups.size();
        r.groups.push_back({fixed, {}, {}});
      }
      r.groups[groupIndex[gk]].points.push_back(pi);
    }
    for (std::size_t gi = 0; gi < r.groups.size(); ++gi) {
      auto& g = r.groups[gi];
      std::vector<double> u, y;
      std::vector<int> unstable, stratum;
      for (std::size_t pi : g.points)
        for (std::size_t i : r.points[pi].members) {
          const auto& inc = r.included[i];
          if (!std::isfinite(inc.velocity)) continue;
          u.push_back(inc.velocity);
          y.push_back(settings.unstable.metric == "rms_absolute" ? inc.metrics.rms_abs : inc.metrics.rms_rel);
          unstable.push_back(inc.unstable ? 1 : 0);
          stratum.push_back(static_cast<int>(pi));
        }
      UcOptions opt{settings.confidence, settings.significance, settings.uc_resamples,
                    settings.bootstrap_seed + 7919 * (gi + 1)};
      g.uc.push_back(hingeCriticalVelocity(u, y, stratum, opt));
      g.uc.push_back(logisticCriticalVelocity(u, unstable, stratum, opt));
    }
  }
  return r;
}

json StudyResult::toJson() const {
  json j;
  j["study"] = name;
  j["program_version"] = program_version;
  j["analysis_metrics_version"] = kMetricsVersion;
  j["settings"] = settings.toJson();
  j["settings_hash"] = settings.hash();
  j["grid_keys"] = grid_keys;
  j["counts"] = {{"planned", counts.planned},   {"done", counts.done},         {"failed", counts.failed},
                 {"missing", counts.missing},   {"running", counts.running},   {"excluded", counts.excluded},
                 {"included", counts.included}, {"metrics_from_cache", counts.from_cache}};
  j["warnings"] = warnings;
  j["rms_used_for_uc"] = settings.unstable.metric;
  json inc = json::array();
  for (const auto& i : included) {
    json e = entryJson(i.entry);
    e["velocity"] = optNum(i.velocity);
    e["unstable"] = i.unstable;
    e["metrics_from_cache"] = i.from_cache;
    e["metrics"] = i.metrics.toJson();
    inc.push_back(e);
  }
  j["realizations"] = inc;
  json exc = json::array();
  for (const auto& e : excluded) {
    json x = entryJson(e.entry);
    x["reason"] = e.reason;
    exc.push_back(x);
  }
  j["excluded"] = exc;
  json fl = json::array(), nd = json::array();
  for (const auto& e : failed) fl.push_back(entryJson(e));
  for (const auto& e : not_done) nd.push_back(entryJson(e));
  j["failed"] = fl;
  j["not_done"] = nd;
  json pts = json::array();
  for (const auto& p : points) {
    json pj = {{"point_id", p.point_id},
               {"values", p.values},
               {"velocity", optNum(p.velocity)},
               {"planned", p.planned},
               {"n", p.members.size()},
               {"unstable_fraction", p.unstable_fraction}};
    json ids = json::array();
    for (std::size_t i : p.members) ids.push_back(included[i].entry.id);
    pj["realizations"] = ids;
    json ms = json::object();
    for (const auto& m : p.metrics) ms[m.name] = summaryJson(m.s);
    pj["metrics"] = ms;
    json edges = json::array();
    for (int b = 0; b < kSizeBins; ++b) edges.push_back(1LL << b);
    pj["cluster_size_histogram"] = {{"bin_lower_cells", edges},
                                    {"per_snapshot_mean", p.size_mean},
                                    {"per_snapshot_se", p.size_se},
                                    {"total", p.size_total}};
    json pe = json::array();
    for (int b = 0; b < kPositionBins; ++b) pe.push_back(static_cast<double>(b) / kPositionBins);
    pj["cluster_position_histogram"] = {{"bin_lower_y_over_w", pe},
                                        {"per_snapshot_mean", p.position_mean},
                                        {"per_snapshot_se", p.position_se},
                                        {"total", p.position_total}};
    pj["representative"] = p.representative ? json(included[*p.representative].entry.id) : json(nullptr);
    pts.push_back(pj);
  }
  j["points"] = pts;
  json gs = json::array();
  for (const auto& g : groups) {
    json gj = {{"fixed", g.fixed}};
    json pids = json::array();
    for (std::size_t pi : g.points) pids.push_back(points[pi].point_id);
    gj["points"] = pids;
    json ucs = json::array();
    for (const auto& u : g.uc) ucs.push_back(u.toJson());
    gj["critical_velocity"] = ucs;
    gs.push_back(gj);
  }
  j["groups"] = gs;
  j["critical_velocity_applicable"] = velocity_in_grid;
  return j;
}

}  // namespace riser::analysis
