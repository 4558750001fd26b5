#include "analysis/InputSensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "analysis/MetricRegistry.hpp"
#include "analysis/Regression.hpp"
#include "analysis/Study.hpp"
#include "core/util/SampleDesign.hpp"

namespace riser::analysis {

using nlohmann::json;

namespace {

json estimateJson(const Estimate& e) {
  json j = {{"value", e.value}};
  j["ci"] = e.ci ? json::array({e.ci->lo, e.ci->hi}) : json(nullptr);
  return j;
}

}  // namespace

DominantFactor dominantFactor(const SobolResult& r, const std::vector<std::string>& inputs) {
  // The factors compared: each input by its total index, the seed by its share.
  std::vector<std::pair<std::string, const Estimate*>> f;
  for (std::size_t i = 0; i < inputs.size() && i < r.total.size(); ++i) f.push_back({inputs[i], &r.total[i]});
  f.push_back({"seed", &r.seed_share});
  std::size_t best = 0;
  for (std::size_t k = 1; k < f.size(); ++k)
    if (f[k].second->value > f[best].second->value) best = k;
  DominantFactor d;
  d.factor = f[best].first;
  const Estimate& b = *f[best].second;
  d.resolved = b.ci.has_value();
  std::string overlapping;
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (k == best) continue;
    const Estimate& o = *f[k].second;
    if (!b.ci || !o.ci || !(b.ci->lo > o.ci->hi)) {
      d.resolved = false;
      overlapping += (overlapping.empty() ? "" : ", ") + f[k].first;
    }
  }
  const std::string what = d.factor == "seed" ? "the seed (intrinsic noise)" : d.factor;
  if (!b.ci) d.reading = what + " has the largest share; no intervals (no bootstrap)";
  else if (d.resolved) d.reading = what + " dominates: its interval's lower end lies above every other factor's upper end";
  else d.reading = what + " has the largest share, but its interval overlaps those of " + overlapping + ": not resolved";
  return d;
}

std::string linearDominant(const LinearEffects& e, const std::vector<std::string>& inputs) {
  if (e.effects.empty()) return "";
  // By |SRC|: the interval of the largest effect's magnitude against the others'.
  auto lo = [](const LinearEffect& x) { return x.ci.lo > 0 ? x.ci.lo : (x.ci.hi < 0 ? -x.ci.hi : 0.0); };
  auto hi = [](const LinearEffect& x) { return std::max(std::abs(x.ci.lo), std::abs(x.ci.hi)); };
  std::size_t best = 0;
  for (std::size_t k = 1; k < e.effects.size(); ++k)
    if (std::abs(e.effects[k].per_sd) > std::abs(e.effects[best].per_sd)) best = k;
  std::string overlapping;
  for (std::size_t k = 0; k < e.effects.size(); ++k)
    if (k != best && !(lo(e.effects[best]) > hi(e.effects[k])))
      overlapping += (overlapping.empty() ? "" : ", ") + inputs[k];
  if (overlapping.empty())
    return inputs[best] + " dominates the linear effects: its |effect| interval lies above every other input's";
  return inputs[best] + " has the largest linear effect, but its |effect| interval overlaps those of " + overlapping;
}

std::vector<std::string> sensitivityOutputs(const AnalysisSettings& settings) {
  if (settings.sensitivity_outputs) return *settings.sensitivity_outputs;
  std::vector<std::string> out = {std::string(orderParameterMetric(settings.unstable.metric).name)};
  for (const char* m : {"dispersion_index", "clusters_per_snapshot", "cluster_wall_share", "cluster_mean_area"})
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  out.push_back("unstable");
  return out;
}

std::vector<InputSensitivity> inputSensitivity(const layout::StudyIndex& index, const StudyResult& r,
                                               const SobolSettings& settings) {
  // The design's shape from the index (layout/StudyIndex.hpp): the inputs in A_B^(i) order, the
  // rows from the points' roles.
  const std::vector<std::string>& inputs = index.uncertain_inputs;
  const std::size_t d = inputs.size();
  std::map<std::string, const layout::DesignSample*> sampleOf;
  std::size_t rows = 0;
  for (const auto& p : index.points) {
    if (!p.sample || !p.sample->saltelli) continue;
    sampleOf[p.point_id] = &*p.sample;
    rows = std::max(rows, p.sample->saltelli->row + 1);
  }
  if (sampleOf.empty() || d == 0) return {};
  const std::set<std::string> inputKeys(inputs.begin(), inputs.end());

  // Points by (other grid values, run).
  std::map<std::string, json> fixedOf;
  std::map<std::string, std::map<std::size_t, const PointResult*>> runs;
  std::size_t seeds = 0;
  for (const auto& p : r.points) {
    auto it = sampleOf.find(p.point_id);
    if (it == sampleOf.end()) continue;
    json fixed = json::object();
    for (auto v = p.values.begin(); v != p.values.end(); ++v)
      if (!inputKeys.count(v.key())) fixed[v.key()] = v.value();
    fixedOf[fixed.dump()] = fixed;
    runs[fixed.dump()][it->second->run] = &p;
    seeds = std::max(seeds, p.planned);
  }

  std::vector<InputSensitivity> out;
  for (const auto& [key, byRun] : runs)
    for (const auto& output : sensitivityOutputs(r.settings)) {
      InputSensitivity s;
      s.fixed = fixedOf[key];
      s.output = output;
      s.inputs = inputs;
      s.rows_planned = rows;
      SaltelliOutputs o;
      o.inputs = d;
      o.seeds = seeds;
      for (std::size_t j = 0; j < rows; ++j) {
        std::vector<double> row;
        bool complete = true;
        for (std::size_t b = 0; b < sampling::blockAB(d) && complete; ++b) {
          auto it = byRun.find(sampling::saltelliRun(d, {.row = j, .block = b}));
          if (it == byRun.end() || it->second->members.size() < seeds) {
            complete = false;
            break;
          }
          for (std::size_t k = 0; k < seeds; ++k) {
            const auto& inc = r.included[it->second->members[k]];
            row.push_back(output == "unstable" ? (inc.unstable ? 1.0 : 0.0) : metricValue(inc.metrics, output));
          }
        }
        if (!complete) continue;
        o.y.insert(o.y.end(), row.begin(), row.end());
        ++o.rows;
      }
      s.rows_used = o.rows;
      // Linear effects over every run with all its seeds developed, in any row: the mean over the
      // seeds against the run's inputs, Bonferroni over the inputs.
      {
        std::vector<std::vector<double>> xs;
        std::vector<double> ys;
        for (const auto& [run, pr] : byRun) {
          if (pr->members.size() < seeds) continue;
          std::vector<double> x;
          bool finite = true;
          for (const auto& k : inputs) {
            const double v = pr->values.contains(k) && pr->values[k].is_number() ? pr->values[k].get<double>() : std::nan("");
            finite = finite && std::isfinite(v);
            x.push_back(v);
          }
          double m = 0;
          for (std::size_t k = 0; k < seeds; ++k) {
            const auto& inc = r.included[pr->members[k]];
            m += (output == "unstable" ? (inc.unstable ? 1.0 : 0.0) : metricValue(inc.metrics, output)) / seeds;
          }
          if (finite && std::isfinite(m)) xs.push_back(x), ys.push_back(m);
        }
        s.linear = standardizedEffects(xs, ys, 1.0 - (1.0 - settings.confidence) / static_cast<double>(d));
        s.linear_dominant = linearDominant(*s.linear, inputs);
      }
      if (o.rows < 2 || seeds < 2) {
        s.why_not = std::to_string(o.rows) + " of " + std::to_string(rows) +
                    " rows have every run developed in every seed (at least 2 rows and 2 seeds needed)";
      } else if (std::all_of(o.y.begin(), o.y.end(), [&](double v) { return v == o.y.front(); })) {
        s.why_not = "the output takes one value (" + std::to_string(o.y.front()) + ") in every realization used";
      } else {
        try {
          s.indices = sobolIndices(o, settings);
          s.dominant = dominantFactor(*s.indices, inputs);
          s.distribution = outputDistribution(o);
        } catch (const std::invalid_argument& e) {
          s.why_not = e.what();
        }
      }
      out.push_back(std::move(s));
    }
  return out;
}

json InputSensitivity::toJson() const {
  json j = {{"fixed", fixed}, {"output", output}, {"inputs", inputs}, {"rows_planned", rows_planned},
            {"rows_used", rows_used}, {"why_not", why_not}};
  if (indices) {
    const auto& x = *indices;
    json first = json::object(), total = json::object();
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      first[inputs[i]] = estimateJson(x.first[i]);
      total[inputs[i]] = estimateJson(x.total[i]);
    }
    j["indices"] = {{"first", first}, {"total", total}, {"seed_share", estimateJson(x.seed_share)},
                    {"mean", estimateJson(x.mean)}, {"var_total", estimateJson(x.var_total)},
                    {"var_seed", estimateJson(x.var_seed)}, {"seeds", x.seeds}};
  }
  if (dominant)
    j["dominant"] = {{"factor", dominant->factor}, {"resolved", dominant->resolved}, {"reading", dominant->reading}};
  if (linear) {
    json eff = json::object();
    for (std::size_t k = 0; k < linear->effects.size() && k < inputs.size(); ++k) {
      const auto& e = linear->effects[k];
      eff[inputs[k]] = {{"per_sd", e.per_sd}, {"ci", json::array({e.ci.lo, e.ci.hi})}, {"src", e.src},
                        {"src_ci", json::array({e.src_ci.lo, e.src_ci.hi})}};
    }
    j["linear"] = {{"effects", eff}, {"r2", linear->r2}, {"n", linear->n}, {"df", linear->df},
                   {"sd", linear->sd_y}, {"why_not", linear->why_not}, {"reading", linear_dominant}};
  }
  if (distribution)
    j["distribution"] = {{"n", distribution->n}, {"mean", distribution->mean}, {"sd", distribution->sd},
                         {"probabilities", distribution->probabilities}, {"quantiles", distribution->quantiles}};
  return j;
}

}  // namespace riser::analysis
