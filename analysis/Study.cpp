#include "analysis/Study.hpp"
#include "core/util/Errors.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <filesystem>
#include <limits>
#include <map>

#include "core/util/Hash.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

//! A realization's index fields as report.json lists them (docs/ANALYSIS.md), into `row`: identity,
//! then the path and hashes; `error` only when set. Not the index's own spelling (layout::toJson),
//! which also carries the runner's wall time and rejections.
void entryFields(const layout::IndexRealization& e, TableRow& row) {
  row.add("id", e.id, Column::Identity);
  row.add("point_id", e.point_id, Column::Identity);
  row.add("seed_index", e.seed_index, Column::Identity);
  row.add("seed", e.seed, Column::Identity);
  row.add("scene_hash", e.scene_hash);
  row.add("path", e.path);
  row.add("status", layout::statusName(e.status));
  if (!e.error.empty()) row.add("error", e.error);
  if (e.t_discard) row.add("t_discard", *e.t_discard);
  if (!e.result_hash.empty()) row.add("result_hash", e.result_hash);
  row.values = e.values;
}

//! The entry alone (excluded, failed and not-done lists): its fields and values, no metrics.
json entryJson(const layout::IndexRealization& e) {
  TableRow row;
  entryFields(e, row);
  json j = row.toJson();
  j.erase("metrics");
  return j;
}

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

json optNum(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json intervalJson(const std::optional<Interval>& i) {
  if (!i) return nullptr;
  return json::array({optNum(i->lo), optNum(i->hi)});
}

//! A summary's fields in column order (points.csv: NAME.n, NAME.mean, ...).
std::vector<std::pair<std::string, json>> summaryFields(const Summary& s) {
  return {{"n", s.n},          {"mean", optNum(s.mean)},           {"sd", optNum(s.sd)},
          {"se", optNum(s.se)}, {"t_ci", intervalJson(s.t_ci)}, {"bootstrap_ci", intervalJson(s.boot_ci)}};
}

}  // namespace

Outcome outcomeOf(const DevelopedVerdict& v) {
  if (v.passed()) return Outcome::Developed;
  if (v.has(DevelopedFailure::Choking) || v.has(DevelopedFailure::Accumulating)) return Outcome::Dense;
  return Outcome::Unresolved;
}

std::vector<CriticalVelocity> criticalVelocities(const std::vector<double>& u, const std::vector<double>& y,
                                                 const std::vector<int>& stratum, const AnalysisSettings& settings,
                                                 const UnstableRule& rule, std::size_t gi,
                                                 const std::vector<Outcome>& outcome) {
  // U_50 and the onset description see the counted realizations: developed ones with their y, dense
  // ones as unstable (the onset, a fit of log y, sees only the developed).
  std::vector<double> lu, dv, dy;
  std::vector<int> unstable, ls, ds;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const Outcome o = i < outcome.size() ? outcome[i] : Outcome::Developed;
    if (o == Outcome::Developed || o == Outcome::Dense) {
      lu.push_back(u[i]);
      unstable.push_back(o == Outcome::Dense || y[i] > rule.threshold ? 1 : 0);
      ls.push_back(stratum[i]);
    }
    if (o == Outcome::Developed) dv.push_back(u[i]), dy.push_back(y[i]), ds.push_back(stratum[i]);
  }
  UcOptions opt;
  opt.confidence = settings.confidence;
  opt.significance = settings.significance;
  opt.level = rule.threshold;
  opt.floor = settings.onset.floor;
  opt.prior_df = settings.onset.prior_df;
  opt.seed = settings.bootstrap_seed + 7919 * (gi + 1);
  opt.magnitude_min_seeds = settings.unstable.magnitude_min_seeds;
  // The headline first: U_L, then U_50, then the onset description (kUcLevel, kUcLogistic, kUcOnset).
  return {levelCriticalVelocity(u, y, stratum, opt, outcome), logisticCriticalVelocity(lu, unstable, ls, opt),
          onsetCriticalVelocity(dv, dy, ds, opt)};
}

std::vector<CriticalVelocity> groupCriticalVelocities(const StudyResult& r, const GroupResult& g,
                                                      const AnalysisSettings& settings, const UnstableRule& rule,
                                                      std::size_t gi) {
  std::vector<double> u, y;
  std::vector<int> stratum;
  std::vector<Outcome> outcome;
  // Every run is an outcome: the developed members and the undeveloped ones (dense or unresolved).
  for (std::size_t pi : g.points)
    for (const auto* set : {&r.points[pi].members, &r.points[pi].undeveloped})
      for (std::size_t i : *set) {
        const auto& inc = r.included[i];
        if (!std::isfinite(inc.velocity)) continue;
        u.push_back(inc.velocity);
        y.push_back(orderParameter(inc.metrics, rule.metric));
        stratum.push_back(static_cast<int>(pi));
        outcome.push_back(inc.outcome);
      }
  return criticalVelocities(u, y, stratum, settings, rule, gi, outcome);
}

namespace {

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
                        rangeText(*rb) + " do not overlap: both estimate U_L, the velocity where P(order parameter > level) = 1/2, so "
                        "one estimator's assumption has failed on this design (the headline set assumes only a "
                        "monotone median; U_50 a logistic P in U)");
    }
  return notes;
}

}  // namespace

StudyResult analyzeStudy(const std::string& studyDir, const layout::StudyIndex& index, const AnalysisSettings& settings,
                         std::ostream& log, bool withVariants) {
  StudyResult r;
  r.settings = settings;
  r.name = index.name ? *index.name : fs::path(studyDir).filename().string();
  r.program_version = index.program_version;
  r.grid_keys = index.grid_keys;
  r.velocity_in_grid = std::find(r.grid_keys.begin(), r.grid_keys.end(), settings.velocity_key) != r.grid_keys.end();
  for (const auto& w : index.warnings) r.warnings.push_back("spec: " + w);
  if (!settings.developed.given)
    r.warnings.push_back("no developed region in index.json or the spec: all snapshots and heights were used");

  const auto& entries = index.realizations;
  r.counts.planned = entries.size();

  // Points in index order (then any point only named by realizations).
  std::map<std::string, std::size_t> pointIndex;
  for (const auto& ip : index.points) {
    PointResult pr;
    pr.point_id = ip.point_id;
    pr.scene_hash = ip.scene_hash;
    pr.values = ip.values;
    pointIndex[pr.point_id] = r.points.size();
    r.points.push_back(std::move(pr));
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
    if (e.status == layout::RunStatus::Failed) {
      ++r.counts.failed;
      r.failed.push_back(e);
      continue;
    }
    if (e.status != layout::RunStatus::Done) {
      if (e.status == layout::RunStatus::Running) ++r.counts.running;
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
      // A continued run is checked on the study's window length ending at its own end.
      // The index gives that window's start for the study's own t_discard; an alternative window
      // (the sensitivity analyses) moves by the same shift.
      AnalysisSettings own = settings;
      if (e.t_discard) {
        const double base = index.developedStart().value_or(settings.developed.t_discard);
        own.developed.t_discard = settings.developed.t_discard + (*e.t_discard - base);
        if (*e.t_discard > base) {
          ++r.counts.continued;
          r.counts.continued_seconds += *e.t_discard - base;
        }
      }
      inc.metrics = cachedMetrics(file.string(), cache.string(), e.t_discard ? own : settings, &inc.from_cache);
      if (inc.metrics.scene_hash != e.fileHash())
        throw RealizationRejected(file.string() + ": scene_hash " + inc.metrics.scene_hash + " differs from the index's " +
                                  e.fileHash() + " (a foreign or stale file)");
      if (e.seed != 0 && static_cast<std::uint64_t>(inc.metrics.seed) != e.seed)
        throw RealizationRejected(file.string() + ": seed " + std::to_string(inc.metrics.seed) +
                                  " differs from the index's " + std::to_string(e.seed));
      auto it = e.values.find(settings.velocity_key);
      inc.velocity = (it != e.values.end() && it->is_number()) ? it->get<double>()
                                                               : r.points[pointIndex[e.point_id]].velocity;
      inc.unstable = orderParameter(inc.metrics, settings.unstable.metric) > settings.unstable.threshold;
      inc.developed = developedVerdict(inc.metrics, settings.check);
      inc.outcome = outcomeOf(inc.developed);
      inc.t_end = inc.metrics.t_last;
      if (inc.from_cache) ++r.counts.from_cache;
      auto& pt = r.points[pointIndex[e.point_id]];
      (inc.developed ? pt.members : pt.undeveloped).push_back(r.included.size());
      if (!inc.developed) ++r.counts.undeveloped;
      r.included.push_back(std::move(inc));
    } catch (const SceneError&) {
      throw;  // the settings do not apply to this study (a filter its grid does not refine): exit 2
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
    // In table order: the bootstrap draws of one point follow each other from one generator.
    for (const MetricDef& def : metricTable()) {
      std::vector<double> x;
      for (std::size_t i : p.members) x.push_back(def.value(r.included[i].metrics));
      Summary sm = summarize(x, settings.confidence, settings.bootstrap_resamples, rng);
      // Every per-point metric but the velocities is non-negative: its interval never reaches below 0.
      if (!def.is_signed) {
        if (sm.t_ci) sm.t_ci->lo = std::max(sm.t_ci->lo, 0.0);
        if (sm.boot_ci) sm.boot_ci->lo = std::max(sm.boot_ci->lo, 0.0);
      }
      p.metrics.push_back({std::string(def.name), sm});
    }
    // The filter spectrum: the box sizes of the first member that every member has (one grid per point).
    if (!p.members.empty()) {
      const RealizationMetrics& first = r.included[p.members.front()].metrics;
      for (std::size_t q = 0; q < first.spectrum_cells.size(); ++q) {
        SpectrumSummary ss;
        ss.cells = first.spectrum_cells[q];
        ss.width = ss.cells * first.width / first.ny;
        ss.height = ss.cells * first.height / first.nz;
        std::vector<double> ex, di;
        for (std::size_t i : p.members) {
          const RealizationMetrics& mi = r.included[i].metrics;
          if (q < mi.spectrum_cells.size() && mi.spectrum_cells[q] == ss.cells)
            ex.push_back(mi.spectrum_excess_rel[q]), di.push_back(mi.spectrum_dispersion[q]);
        }
        if (ex.size() != p.members.size()) continue;
        for (auto [x, out] : {std::pair{&ex, &ss.excess_relative}, std::pair{&di, &ss.dispersion_index}}) {
          *out = studentSummary(*x, settings.confidence);
          if (out->t_ci) out->t_ci->lo = std::max(out->t_ci->lo, 0.0);
        }
        p.filter_spectrum.push_back(ss);
      }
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
      g.uc = groupCriticalVelocities(r, g, settings, settings.unstable, gi);
      g.notes = disagreement(g.uc);
    }
    if (withVariants) r.choice_variants = choiceVariants(r, studyDir, index, settings, log);
    r.differences = ucDifferences(r.groups);
  }
  // The riser profiles re-read the fields of the developed runs: the main analysis only.
  if (withVariants) addProfiles(r, studyDir, settings.confidence);
  SobolSettings sobol;
  sobol.confidence = settings.confidence;
  r.input_sensitivity = inputSensitivity(index, r, sobol);
  r.ul_under_inputs = ulUnderInputs(index, r);
  return r;
}

TableRow includedRow(const IncludedRealization& i, const AnalysisSettings& settings) {
  TableRow row;
  entryFields(i.entry, row);
  row.add("velocity", optNum(i.velocity), Column::Leading);
  row.add("order_parameter", orderParameter(i.metrics, settings.unstable.metric), Column::Leading);
  row.add("unstable", i.unstable, Column::Leading);
  row.add("developed", i.developed.passed(), Column::Leading);
  row.add("developed_reason", i.developed.text(), Column::Leading);
  row.add("outcome", outcomeName(i.outcome), Column::Leading);
  row.add("t_end", i.t_end, Column::Leading);
  row.add("metrics_from_cache", i.from_cache);
  row.metrics_json = i.metrics.toJson();
  flattenMetrics(row.metrics_json, "", row.metrics);
  return row;
}

TableRow pointRow(const PointResult& p, const std::vector<IncludedRealization>& included) {
  TableRow row;
  row.add("point_id", p.point_id, Column::Identity);
  row.add("velocity", optNum(p.velocity), Column::Leading);
  row.add("n", p.members.size(), Column::Leading);
  row.add("planned", p.planned, Column::Leading);
  row.add("unstable_fraction", p.unstable_fraction, Column::Leading);
  row.add("not_developed", p.undeveloped.size());
  row.values = p.values.is_null() ? json::object() : p.values;
  json ids = json::array();
  for (std::size_t i : p.members) ids.push_back(included[i].entry.id);
  row.add("realizations", ids);
  json edges = json::array();
  for (int b = 0; b < kSizeBins; ++b) edges.push_back(1LL << b);
  row.add("cluster_size_histogram", {{"bin_lower_cells", edges},
                                     {"per_snapshot_mean", p.size_mean},
                                     {"per_snapshot_se", p.size_se},
                                     {"total", p.size_total}});
  json pe = json::array();
  for (int b = 0; b < kPositionBins; ++b) pe.push_back(static_cast<double>(b) / kPositionBins);
  row.add("cluster_position_histogram", {{"bin_lower_y_over_w", pe},
                                         {"per_snapshot_mean", p.position_mean},
                                         {"per_snapshot_se", p.position_se},
                                         {"total", p.position_total}});
  row.add("representative", p.representative ? json(included[*p.representative].entry.id) : json(nullptr));
  if (p.profiles) row.add("profiles", p.profiles->toJson());
  if (!p.filter_spectrum.empty()) {
    json spectrum = json::array();
    for (const SpectrumSummary& ss : p.filter_spectrum) {
      json e = {{"cells", ss.cells}, {"width", ss.width}, {"height", ss.height}};
      for (auto [name, sm] : {std::pair{"rms_excess_relative", &ss.excess_relative}, std::pair{"dispersion_index", &ss.dispersion_index}}) {
        json f = json::object();
        for (auto& [k, v] : summaryFields(*sm))
          if (k != "bootstrap_ci") f[k] = v;
        e[name] = f;
      }
      spectrum.push_back(e);
    }
    row.add("filter_spectrum", spectrum);
  }
  // The metrics by name (report.json's object order), each summary's fields in their column order.
  std::map<std::string, const Summary*> byName;
  for (const auto& m : p.metrics) byName.emplace(m.name, &m.s);
  for (const auto& [name, s] : byName) {
    json summary = json::object();
    for (auto& [k, v] : summaryFields(*s)) {
      flattenMetrics(json{{k, v}}, name, row.metrics);
      summary[k] = v;
    }
    row.metrics_json[name] = summary;
  }
  return row;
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
                 {"not_developed", counts.undeveloped}, {"continued", counts.continued},
                 {"continued_seconds", counts.continued_seconds}};
  j["warnings"] = warnings;
  j["order_parameter"] = settings.unstable.metric;
  if (!input_sensitivity.empty()) {
    json s = json::array();
    for (const auto& x : input_sensitivity) s.push_back(x.toJson());
    j["input_sensitivity"] = s;
  }
  if (!ul_under_inputs.empty()) {
    json s = json::array();
    for (const auto& x : ul_under_inputs) s.push_back(x.toJson());
    j["ul_under_inputs"] = s;
  }
  json inc = json::array();
  for (const auto& i : included) inc.push_back(includedRow(i, settings).toJson());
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
  for (const auto& p : points) pts.push_back(pointRow(p, included).toJson());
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
  j["sensitivity"] = analysis::toJson(choice_variants);
  j["differences"] = analysis::toJson(differences);
  j["critical_velocity_applicable"] = velocity_in_grid;
  return j;
}

}  // namespace riser::analysis
