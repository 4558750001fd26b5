#include "analysis/Study.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <cstdio>
#include <iostream>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "core/util/Errors.hpp"
#include "core/util/Hash.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

const std::vector<std::string>& pointMetricNames() {
  static const std::vector<std::string> names = {
      "rms_excess_relative", "dispersion_index", "rms_excess", "rms_abs", "rms_rel", "rms_profile_relative",
      "rms_fluctuation_excess_relative", "particles_per_cell", "particles_in_domain", "mean_c", "holdup_channel", "clusters_per_snapshot",
      "cluster_mean_area", "solids_in_clusters", "cluster_wall_share", "cluster_central_share",
      "wall_strands_per_snapshot", "v_shaped_per_snapshot", "cluster_mean_v_index",
      // cluster dynamics (per pair of consecutive snapshots) and velocities (ClusterDynamics.hpp)
      "cluster_births_per_pair", "cluster_vanishings_per_pair", "cluster_mergers_per_pair", "cluster_splits_per_pair",
      "cluster_continuations_per_pair", "cluster_growth_per_frame", "wall_cluster_vz", "wall_cluster_descending_share",
      "gas_uz_cluster", "gas_uz_wake", "gas_uz_dilute", "particle_vz_cluster", "particle_vz_wake", "particle_vz_dilute"};
  return names;
}

// The per-point metrics that can be negative: the velocities (downward < 0).
static bool signedMetric(const std::string& n) {
  static const std::set<std::string> names = {"wall_cluster_vz", "gas_uz_cluster", "gas_uz_wake", "gas_uz_dilute",
                                              "particle_vz_cluster", "particle_vz_wake", "particle_vz_dilute"};
  return names.count(n) > 0;
}

double metricValue(const RealizationMetrics& m, const std::string& n) {
  const auto& c = m.clusters;
  const double snaps = c.snapshots > 0 ? static_cast<double>(c.snapshots) : 1.0;
  if (n == "rms_excess_relative") return m.rms_excess_rel;
  if (n == "dispersion_index") return m.dispersion_index;
  if (n == "rms_excess") return m.rms_excess;
  if (n == "rms_profile_relative") return m.rms_profile_rel;
  if (n == "rms_fluctuation_excess_relative") return m.rms_fluct_excess_rel;
  if (n == "particles_per_cell") return m.developed.particles_per_cell;
  if (n == "particles_in_domain") return m.developed.window_mean_in_domain;
  if (n == "rms_abs") return m.rms_abs;
  if (n == "rms_rel") return m.rms_rel;
  if (n == "mean_c") return m.mean_c;
  if (n == "holdup_channel") return m.holdup_channel;
  if (n == "clusters_per_snapshot") return c.per_snapshot;
  if (n == "cluster_mean_area") return c.mean_area;
  if (n == "solids_in_clusters") return c.solids_in_clusters;
  if (n == "cluster_wall_share") return c.wall_share;
  if (n == "cluster_central_share") return c.central_share;
  if (n == "wall_strands_per_snapshot") return c.wall_strands / snaps;
  if (n == "v_shaped_per_snapshot") return c.v_shaped / snaps;
  if (n == "cluster_mean_v_index") return c.mean_v_index;
  const auto& d = m.dynamics;
  const double pairs = d.pairs > 0 ? static_cast<double>(d.pairs) : 1.0;
  if (n == "cluster_births_per_pair") return d.born / pairs;
  if (n == "cluster_vanishings_per_pair") return d.vanished / pairs;
  if (n == "cluster_mergers_per_pair") return d.merged / pairs;
  if (n == "cluster_splits_per_pair") return d.split / pairs;
  if (n == "cluster_continuations_per_pair") return d.continued / pairs;
  if (n == "cluster_growth_per_frame") return std::exp(d.growth_log_mean);
  if (n == "wall_cluster_vz") return d.wall_vz;
  if (n == "wall_cluster_descending_share") return d.wall_descending_share;
  if (n == "gas_uz_cluster") return d.gas_uz_cluster;
  if (n == "gas_uz_wake") return d.gas_uz_wake;
  if (n == "gas_uz_dilute") return d.gas_uz_dilute;
  if (n == "particle_vz_cluster") return d.part_vz_cluster;
  if (n == "particle_vz_wake") return d.part_vz_wake;
  if (n == "particle_vz_dilute") return d.part_vz_dilute;
  throw std::invalid_argument("unknown metric " + n);
}

double orderParameter(const RealizationMetrics& m, const std::string& metric) {
  if (metric == "rms_excess_relative") return m.rms_excess_rel;
  if (metric == "rms_relative") return m.rms_rel;
  if (metric == "rms_absolute") return m.rms_abs;
  if (metric == "dispersion_index") return m.dispersion_index;
  throw std::invalid_argument("unknown order parameter " + metric);
}

std::string developedReason(const RealizationMetrics& m, const DevelopedCheck& c) {
  std::vector<std::string> why;
  char b[320];
  const auto& d = m.developed;
  if (!(d.particles_per_cell >= c.min_particles_per_cell)) {
    std::snprintf(b, sizeof b, "%.3g simulated particles per developed cell (at least %.3g needed)",
                  d.particles_per_cell, c.min_particles_per_cell);
    why.push_back(b);
  }
  if (d.window_samples >= 2 && d.window_injected > 0) {
    double acc = static_cast<double>(d.window_gain) / static_cast<double>(d.window_injected);
    double bottom = static_cast<double>(d.window_left_bottom) / static_cast<double>(d.window_injected);
    if (bottom > c.max_bottom_outflow) {
      std::snprintf(b, sizeof b, "choking: %.0f %% of the solids injected over the window fell out of the bottom (at most %.0f %%)",
                    100 * bottom, 100 * c.max_bottom_outflow);
      why.push_back(b);
    }
    if (acc > c.max_accumulation) {
      std::snprintf(b, sizeof b,
                    "accumulating: the domain kept %.0f %% of the solids injected over the window (at most %.0f %%)",
                    100 * acc, 100 * c.max_accumulation);
      why.push_back(b);
    }
  }
  auto drift = [&](const char* what, double a, double bb, double z, double scale) {
    double rel = scale > 0 ? (bb - a) / scale : 0.0;
    if (std::fabs(z) > c.stationarity_z && std::fabs(rel) > c.max_relative_drift) {
      std::snprintf(b, sizeof b, "not stationary: %s %.3g in the first half of the window, %.3g in the second (%+.0f %%, z = %.2g)",
                    what, a, bb, 100 * rel, z);
      why.push_back(b);
    }
  };
  if (d.particles_per_cell > 0) {
    drift("hold-up", d.holdup_first, d.holdup_second, d.holdup_z, d.holdup_first);
    drift("relative excess RMS", d.order_first, d.order_second, d.order_z, std::max(d.order_first, d.order_second));
  }
  std::string out;
  for (const auto& w : why) out += (out.empty() ? "" : "; ") + w;
  return out;
}

namespace {

//! Progress of a long loop: one updating line on a terminal; off a terminal (a log file) a
//! newline-terminated line at most every 10 s and at the end.
class ProgressLine {
 public:
  ProgressLine(std::ostream& log, std::string who, std::string what)
      : log_(log), who_(std::move(who)), what_(std::move(what)),
        tty_(&log == &std::cerr && isatty(STDERR_FILENO)), last_(std::chrono::steady_clock::now()) {}
  void operator()(std::size_t k, std::size_t n) {
    n_ = n;
    k_ = k;
    if (tty_) {
      log_ << "\r" << who_ << ": " << k << "/" << n << " " << what_ << std::flush;
      return;
    }
    auto now = std::chrono::steady_clock::now();
    if (now - last_ >= std::chrono::seconds(10) && k < n) {
      last_ = now;
      log_ << who_ << ": " << k << "/" << n << " " << what_ << "\n" << std::flush;
    }
  }
  void finish() {
    if (n_ == 0) return;
    if (tty_) log_ << "\n";
    else log_ << who_ << ": " << k_ << "/" << n_ << " " << what_ << "\n";
    log_ << std::flush;
  }

 private:
  std::ostream& log_;
  std::string who_, what_;
  bool tty_;
  std::chrono::steady_clock::time_point last_;
  std::size_t k_ = 0, n_ = 0;
};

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

std::vector<CriticalVelocity> criticalVelocities(const std::vector<double>& u, const std::vector<double>& y,
                                                 const std::vector<int>& stratum, const AnalysisSettings& settings,
                                                 const UnstableRule& rule, std::size_t gi) {
  std::vector<int> unstable;
  for (double v : y) unstable.push_back(v > rule.threshold ? 1 : 0);
  UcOptions opt;
  opt.confidence = settings.confidence;
  opt.significance = settings.significance;
  opt.level = rule.threshold;
  opt.floor = settings.onset.floor;
  opt.prior_df = settings.onset.prior_df;
  opt.seed = settings.bootstrap_seed + 7919 * (gi + 1);
  // The headline first: U_L, then U_50, then the onset description (kUcLevel, kUcLogistic, kUcOnset).
  return {levelCriticalVelocity(u, y, stratum, opt), logisticCriticalVelocity(u, unstable, stratum, opt),
          onsetCriticalVelocity(u, y, stratum, opt)};
}

namespace {

std::vector<CriticalVelocity> groupCriticalVelocity(const StudyResult& r, const GroupResult& g,
                                                    const AnalysisSettings& settings, const UnstableRule& rule,
                                                    std::size_t gi) {
  std::vector<double> u, y;
  std::vector<int> stratum;
  for (std::size_t pi : g.points)
    for (std::size_t i : r.points[pi].members) {  // developed realizations only
      const auto& inc = r.included[i];
      if (!std::isfinite(inc.velocity)) continue;
      u.push_back(inc.velocity);
      y.push_back(orderParameter(inc.metrics, rule.metric));
      stratum.push_back(static_cast<int>(pi));
    }
  return criticalVelocities(u, y, stratum, settings, rule, gi);
}

std::string rangeText(const Interval& i) {
  char b[96];
  std::snprintf(b, sizeof b, "[%s, %s]", std::isfinite(i.lo) ? std::to_string(i.lo).substr(0, 6).c_str() : "below range",
                std::isfinite(i.hi) ? std::to_string(i.hi).substr(0, 6).c_str() : "above range");
  return b;
}

//! A note when the supported methods' ranges (interval or bracket) do not overlap.
std::vector<std::string> disagreement(const std::vector<CriticalVelocity>& uc) {
  std::vector<std::string> notes;
  for (std::size_t a = 0; a < uc.size(); ++a)
    for (std::size_t b = a + 1; b < uc.size(); ++b) {
      auto ra = uc[a].range(), rb = uc[b].range();
      if (!ra || !rb) continue;
      if (ra->hi < rb->lo || rb->hi < ra->lo)
        notes.push_back("the " + toString(uc[a].method) + " range " + rangeText(*ra) + " and the " + toString(uc[b].method) + " range " +
                        rangeText(*rb) + " do not overlap: the two answer different questions (where the median "
                        "order parameter crosses the level, and where half the realizations exceed it); read both");
    }
  return notes;
}

}  // namespace

void sensitivity(StudyResult& r, const std::string& studyDir, const json& index, const AnalysisSettings& base,
                 std::ostream& log);
void groupDifferences(StudyResult& r);

StudyResult analyzeStudy(const std::string& studyDir, const json& index, const AnalysisSettings& settings,
                         std::ostream& log, bool withSensitivity) {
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

  ProgressLine progress(log, "analyze", "realizations read");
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
    // The main analysis caches in runs/<id>.metrics.json; an alternative region or window (the
    // sensitivity analyses) in a file of its own settings hash, so neither evicts the other.
    fs::path cache = fs::path(studyDir) / "runs" /
                     (id + (settings.cache_tag.empty() ? "" : "." + settings.cache_tag) + ".metrics.json");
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
      inc.unstable = orderParameter(inc.metrics, settings.unstable.metric) > settings.unstable.threshold;
      inc.developed_reason = developedReason(inc.metrics, settings.check);
      inc.developed = inc.developed_reason.empty();
      if (inc.from_cache) ++r.counts.from_cache;
      auto& pt = r.points[pointIndex[e.point_id]];
      (inc.developed ? pt.members : pt.undeveloped).push_back(r.included.size());
      if (!inc.developed) ++r.counts.undeveloped;
      r.included.push_back(std::move(inc));
    } catch (const std::exception& ex) {
      // Corrupt, foreign or rejected files are listed with the reason and never averaged in.
      r.excluded.push_back({e, ex.what()});
    }
    progress(k, entries.size());
  }
  progress.finish();
  r.counts.included = r.included.size();
  r.counts.excluded = r.excluded.size();

  // Per point: summaries over seeds and pooled histograms.
  for (auto& p : r.points) {
    Rng rng(settings.bootstrap_seed ^ fnv1a64(p.point_id));
    for (const auto& name : pointMetricNames()) {
      std::vector<double> x;
      for (std::size_t i : p.members) x.push_back(metricValue(r.included[i].metrics, name));
      Summary sm = summarize(x, settings.confidence, settings.bootstrap_resamples, rng);
      // Every per-point metric but the velocities is non-negative: its interval never reaches below 0.
      if (!signedMetric(name)) {
        if (sm.t_ci) sm.t_ci->lo = std::max(sm.t_ci->lo, 0.0);
        if (sm.boot_ci) sm.boot_ci->lo = std::max(sm.boot_ci->lo, 0.0);
      }
      p.metrics.push_back({name, sm});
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
    // The lowest seed index among the developed members (else among the undeveloped: a choked
    // point still gets its snapshot, marked as such).
    for (const auto* set : {&p.members, &p.undeveloped}) {
      for (std::size_t i : *set)
        if (!p.representative || r.included[i].entry.seed_index < r.included[*p.representative].entry.seed_index)
          p.representative = i;
      if (p.representative) break;
    }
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
        r.groups.push_back({fixed, {}, {}, {}});
      }
      r.groups[groupIndex[gk]].points.push_back(pi);
    }
    for (std::size_t gi = 0; gi < r.groups.size(); ++gi) {
      auto& g = r.groups[gi];
      g.uc = groupCriticalVelocity(r, g, settings, settings.unstable, gi);
      g.notes = disagreement(g.uc);
    }
    if (withSensitivity) sensitivity(r, studyDir, index, settings, log);
    groupDifferences(r);
  }
  return r;
}

void sensitivity(StudyResult& r, const std::string& studyDir, const json& index, const AnalysisSettings& base,
                 std::ostream& log) {
  struct Variant {
    std::string name, description;
    AnalysisSettings s;
    bool reread;
  };
  std::vector<Variant> vs;
  auto add = [&](std::string n, std::string d, AnalysisSettings s, bool reread) {
    vs.push_back({std::move(n), std::move(d), std::move(s), reread});
  };
  {
    AnalysisSettings s = base;
    s.unstable.threshold = base.unstable.threshold / 1.5;
    add("threshold_low", "unstable threshold / 1.5 (" + std::to_string(s.unstable.threshold).substr(0, 5) + ")", s, false);
    s.unstable.threshold = base.unstable.threshold * 1.5;
    add("threshold_high", "unstable threshold x 1.5 (" + std::to_string(s.unstable.threshold).substr(0, 5) + ")", s, false);
  }
  if (base.unstable.metric != "rms_relative") {
    AnalysisSettings s = base;
    s.unstable.metric = "rms_relative";
    s.unstable.threshold = 0.5;
    add("raw_rms", "raw relative RMS (sampling floor not removed), threshold 0.5", s, false);
  }
  double tLast = 0;
  for (const auto& inc : r.included) tLast = std::max(tLast, inc.metrics.t_last);
  if (tLast > base.developed.t_discard) {
    AnalysisSettings s = base;
    s.developed.t_discard = base.developed.t_discard + (tLast - base.developed.t_discard) / 3;
    s.cache_tag = "w" + s.hash();
    add("later_window", "developed window starting a third later (t >= " + std::to_string(s.developed.t_discard).substr(0, 5) +
                            " s)", s, true);
  }
  {
    double zmax = base.developed.z_max;
    for (const auto& inc : r.included) zmax = std::min(zmax, inc.metrics.height);
    if (std::isfinite(zmax) && zmax > base.developed.z_min) {
      AnalysisSettings s = base;
      s.developed.z_min = (base.developed.z_min + zmax) / 2;
      s.cache_tag = "z" + s.hash();
      add("upper_region", "upper half of the developed region (z >= " + std::to_string(s.developed.z_min).substr(0, 5) +
                              " m)", s, true);
    }
  }
  for (const auto& v : vs) {
    json entry = {{"variant", v.name}, {"description", v.description}};
    json groups = json::array();
    try {
      std::ostringstream quiet;
      // Another region or window re-reads the files; another threshold or order parameter only
      // refits the groups of this analysis under the variant's rule.
      StudyResult reread;
      if (v.reread) reread = analyzeStudy(studyDir, index, v.s, quiet, false);
      const StudyResult& alt = v.reread ? reread : r;
      for (std::size_t gi = 0; gi < alt.groups.size(); ++gi) {
        auto uc = v.reread ? alt.groups[gi].uc : groupCriticalVelocity(r, r.groups[gi], v.s, v.s.unstable, gi);
        json gj = {{"fixed", alt.groups[gi].fixed}};
        json m = json::array();
        for (const auto& c : uc) m.push_back(c.brief());
        gj["critical_velocity"] = m;
        std::size_t dev = 0;
        for (std::size_t pi : alt.groups[gi].points) dev += alt.points[pi].members.size();
        gj["developed_realizations"] = dev;
        groups.push_back(gj);
      }
      entry["groups"] = groups;
    } catch (const std::exception& e) {
      entry["error"] = e.what();
    }
    r.sensitivity.push_back(entry);
  }
  log << "analyze: " << vs.size() << " sensitivity variants done\n";
}

void groupDifferences(StudyResult& r) { r.differences = ucDifferences(r.groups); }

json ucDifferences(const std::vector<GroupResult>& groups) {
  json out = json::array();
  if (groups.size() < 2) return out;
  const auto& ref = groups.front();
  for (std::size_t gi = 1; gi < groups.size(); ++gi)
    for (std::size_t m = 0; m < groups[gi].uc.size() && m < ref.uc.size() && m < kUcOnset; ++m) {
      const auto &a = groups[gi].uc[m], &b = ref.uc[m];
      json d = {{"group", groups[gi].fixed}, {"reference", ref.fixed}, {"method", toString(a.method)}};
      auto ra = a.range(), rb = b.range();
      if (!ra || !rb) {
        d["difference"] = nullptr;
        d["range"] = nullptr;
        d["note"] = "not both supported";
      } else if (a.method == UcMethod::Level) {
        // Sets of whole grid gaps: every difference the two sets allow, never finer than both
        // designs resolve; it holds whenever both sets do (confidence >= 1 - 2 alpha).
        double lo = ra->lo - rb->hi, hi = ra->hi - rb->lo;
        d["difference"] = a.estimate && b.estimate ? json(*a.estimate - *b.estimate) : json(nullptr);
        d["difference_kind"] = "interpolated";
        d["range"] = json::array({std::isfinite(lo) ? json(lo) : json(nullptr), std::isfinite(hi) ? json(hi) : json(nullptr)});
        d["note"] = "every difference the two sets allow (it holds when both sets do: confidence >= 1 - 2 alpha); the "
                    "difference of the interpolated points beside it";
      } else if (a.estimate && b.estimate) {
        // Independent groups: the interval half-widths combined in quadrature (approximate).
        double est = *a.estimate - *b.estimate;
        double lo = std::sqrt(std::pow(*a.estimate - ra->lo, 2) + std::pow(rb->hi - *b.estimate, 2));
        double hi = std::sqrt(std::pow(ra->hi - *a.estimate, 2) + std::pow(*b.estimate - rb->lo, 2));
        d["difference"] = est;
        d["range"] = json::array({std::isfinite(lo) ? json(est - lo) : json(nullptr),
                                  std::isfinite(hi) ? json(est + hi) : json(nullptr)});
        d["note"] = "estimate difference; interval: the two intervals' half-widths combined in quadrature (approximate)";
      } else {
        double lo = ra->lo - rb->hi, hi = ra->hi - rb->lo;
        d["difference"] = nullptr;
        d["range"] = json::array({std::isfinite(lo) ? json(lo) : json(nullptr), std::isfinite(hi) ? json(hi) : json(nullptr)});
        d["note"] = "range of differences between the two ranges (brackets or intervals)";
      }
      out.push_back(d);
    }
  return out;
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
                 {"included", counts.included}, {"metrics_from_cache", counts.from_cache},
                 {"not_developed", counts.undeveloped}};
  j["warnings"] = warnings;
  j["order_parameter"] = settings.unstable.metric;
  json inc = json::array();
  for (const auto& i : included) {
    json e = entryJson(i.entry);
    e["velocity"] = optNum(i.velocity);
    e["unstable"] = i.unstable;
    e["developed"] = i.developed;
    e["developed_reason"] = i.developed_reason;
    e["order_parameter"] = orderParameter(i.metrics, settings.unstable.metric);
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
               {"not_developed", p.undeveloped.size()},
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
    gj["notes"] = g.notes;
    gs.push_back(gj);
  }
  j["groups"] = gs;
  j["sensitivity"] = sensitivity;
  j["differences"] = differences;
  j["critical_velocity_applicable"] = velocity_in_grid;
  return j;
}

}  // namespace riser::analysis
