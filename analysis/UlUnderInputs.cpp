// U_L under input uncertainty from a nested design (UlUnderInputs.hpp): one level crossing per
// input sample at a simultaneous level, their union, and the regression of the interpolated
// crossings on the inputs.
#include "analysis/UlUnderInputs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "analysis/LevelCrossing.hpp"
#include "analysis/MetricRegistry.hpp"
#include "analysis/Regression.hpp"
#include "analysis/Study.hpp"

namespace riser::analysis {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::optional<std::size_t> runOf(const layout::IndexPoint& p) {
  if (!p.sample) return std::nullopt;
  return p.sample->run;
}

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// The seed variance of log y per (sample, velocity), pooled into one variance model over the group:
// one sample has too few velocities and seeds to fit its own.
template <class Runs>
VarianceModel pooledVariance(const Runs& runs, double floor) {
  std::vector<double> u, s2, df;
  for (const auto& [run, g] : runs) {
    std::vector<double> du, dy;  // the developed realizations: the seed noise of the order parameter
    for (std::size_t i = 0; i < g.u.size(); ++i)
      if (g.outcome[i] == Outcome::Developed) du.push_back(g.u[i]), dy.push_back(g.y[i]);
    for (const auto& p : logPoints(du, dy, floor))
      if (p.n >= 2) {
        u.push_back(p.u);
        s2.push_back(p.var);
        df.push_back(p.n - 1.0);
      }
  }
  return varianceModel(u, s2, df, true);
}

}  // namespace

std::vector<UlUnderInputs> ulUnderInputs(const layout::StudyIndex& index, const StudyResult& r) {
  const std::string& vkey = r.settings.velocity_key;
  // The inputs in sorted key order (the report's columns), not the design's.
  std::vector<std::string> inputs = index.uncertain_inputs;
  std::sort(inputs.begin(), inputs.end());
  if (inputs.empty() || !r.velocity_in_grid) return {};
  // A nested design: the samples' points span two or more velocities (a Saltelli study at one
  // velocity is not one).
  std::set<double> planned;
  for (const auto& p : index.points)
    if (runOf(p) && p.values.is_object() && p.values.contains(vkey) && p.values[vkey].is_number())
      planned.insert(p.values[vkey].get<double>());
  if (planned.size() < 2) return {};
  const std::set<std::string> inputSet(inputs.begin(), inputs.end());
  std::map<std::string, std::size_t> runOfPoint;
  for (const auto& p : index.points)
    if (auto run = runOf(p)) runOfPoint[p.point_id] = *run;
  // Samples with a realization still to run (the study's not_done: missing or running): their
  // crossing would change when it lands, so they wait. Which samples ran first is the design's
  // order, not their outcome, so the complete ones are an outcome-blind subset. A failed or
  // undeveloped realization is an outcome and does not make a sample wait.
  std::set<std::size_t> waitingRuns;
  for (const auto& e : r.not_done)
    if (auto it = runOfPoint.find(e.point_id); it != runOfPoint.end()) waitingRuns.insert(it->second);

  // (other grid values) -> run -> the developed realizations' velocities and order parameters.
  struct Gathered {
    std::vector<double> x, u, y;
    std::vector<Outcome> outcome;
    std::set<double> velocities;
    std::size_t points = 0;  // the sample's velocities in the design
  };
  std::map<std::string, json> fixedOf;
  std::map<std::string, std::map<std::size_t, Gathered>> groups;
  for (const auto& p : r.points) {
    auto it = runOfPoint.find(p.point_id);
    if (it == runOfPoint.end() || !p.values.is_object()) continue;
    json fixed = json::object();
    std::vector<double> x(inputs.size(), std::nan(""));
    for (auto v = p.values.begin(); v != p.values.end(); ++v) {
      if (v.key() == vkey) continue;
      if (inputSet.count(v.key())) {
        const auto k = static_cast<std::size_t>(std::find(inputs.begin(), inputs.end(), v.key()) - inputs.begin());
        if (v.value().is_number()) x[k] = v.value().get<double>();
      } else {
        fixed[v.key()] = v.value();
      }
    }
    fixedOf[fixed.dump()] = fixed;
    Gathered& g = groups[fixed.dump()][it->second];
    g.x = x;
    ++g.points;
    // Every run is an outcome: developed, dense (above L) or unresolved (counted aside).
    for (const auto* set : {&p.members, &p.undeveloped})
      for (std::size_t i : *set) {
        const auto& inc = r.included[i];
        if (!std::isfinite(inc.velocity)) continue;
        g.u.push_back(inc.velocity);
        g.y.push_back(orderParameter(inc.metrics, r.settings.unstable.metric));
        g.outcome.push_back(inc.outcome);
        g.velocities.insert(inc.velocity);
      }
  }

  std::vector<UlUnderInputs> out;
  for (const auto& [key, runs] : groups) {
    UlUnderInputs q;
    q.fixed = fixedOf[key];
    q.inputs = inputs;
    q.confidence = r.settings.confidence;
    q.samples_planned = runs.size();
    auto waiting = [&](std::size_t run) { return waitingRuns.count(run) > 0; };
    std::size_t n = 0;
    for (const auto& [run, g] : runs) {
      if (waiting(run)) ++q.samples_waiting;
      else if (!g.u.empty()) ++n;
    }
    if (n == 0) {
      q.why_not = q.samples_waiting ? "no input sample has all its realizations run"
                                    : "no input sample has a developed realization";
      q.effects_why_not = q.why_not;
      q.lo = -kInf;
      q.hi = kInf;
      out.push_back(std::move(q));
      continue;
    }
    q.each_confidence = 1.0 - (1.0 - q.confidence) / static_cast<double>(n);
    LevelOptions opt;
    opt.level = r.settings.unstable.threshold;
    opt.confidence = q.each_confidence;
    opt.floor = r.settings.onset.floor;
    opt.magnitude_min_seeds = r.settings.unstable.magnitude_min_seeds;
    opt.variance = pooledVariance(runs, opt.floor);
    q.variance_prior_df = opt.variance->prior_df;
    q.lo = kInf;
    q.hi = -kInf;
    // Every complete sample with a developed realization, even at one velocity (the pooled variance
    // model lets one velocity be classified): it may bound the interval on one side. The waiting
    // samples' variances still inform the pooled model above: the seed noise is not an outcome.
    for (const auto& [run, g] : runs) {
      if (g.u.empty() || waiting(run)) continue;
      const LevelCrossing c = levelCrossing(g.u, g.y, g.outcome, opt);
      UlSample s;
      s.run = run;
      s.x = g.x;
      s.velocities = g.velocities.size();
      s.velocities_planned = g.points;
      s.realizations = g.u.size();
      // A sample none of whose velocities is classified bounds nothing: its set is the whole line.
      s.lo = c.lo;
      s.hi = c.hi;
      if (c.closed()) {
        s.interpolated = c.interpolated;
        ++q.closed;
      }
      q.lo = std::min(q.lo, s.lo);
      q.hi = std::max(q.hi, s.hi);
      q.samples.push_back(std::move(s));
    }
    // The closed samples only: an open sample's U_L lies outside the grid (censored), so with
    // open samples the quantiles and slopes describe the closed ones and the report says so.
    std::vector<double> interp;
    std::vector<std::vector<double>> xs;
    std::vector<double> ys;
    for (const auto& s : q.samples)
      if (s.interpolated) {
        interp.push_back(*s.interpolated);
        bool finite = true;
        for (double v : s.x) finite = finite && std::isfinite(v);
        if (finite) xs.push_back(s.x), ys.push_back(*s.interpolated);
      }
    if (!interp.empty()) {
      q.probabilities = {0.05, 0.25, 0.5, 0.75, 0.95};
      for (double p : q.probabilities) q.quantiles.push_back(quantile(interp, p));
    }
    // Simultaneous over the d inputs (Bonferroni), so "moves U_L" errs for any input at most alpha.
    const double effConf = 1.0 - (1.0 - q.confidence) / static_cast<double>(inputs.size());
    q.regression = standardizedEffects(xs, ys, effConf);
    q.effects_confidence = effConf;
    q.effects_why_not = q.regression.why_not;
    out.push_back(std::move(q));
  }
  return out;
}

json UlUnderInputs::toJson() const {
  json j = {{"form", "nested"}, {"fixed", fixed}, {"inputs", inputs}, {"confidence", confidence},
            {"each_confidence", each_confidence}, {"closed", closed}, {"variance_prior_df", variance_prior_df}, {"why_not", why_not}};
  j["interval"] = json::array({finiteOrNull(lo), finiteOrNull(hi)});
  j["interpolated_quantiles"] = {{"probabilities", probabilities}, {"values", quantiles}};
  json ss = json::array();
  for (const auto& s : samples) {
    json x = json::object();
    for (std::size_t k = 0; k < inputs.size(); ++k) x[inputs[k]] = finiteOrNull(s.x[k]);
    ss.push_back({{"run", s.run}, {"inputs", x}, {"velocities", s.velocities},
                  {"velocities_planned", s.velocities_planned}, {"realizations", s.realizations},
                  {"set", json::array({finiteOrNull(s.lo), finiteOrNull(s.hi)})},
                  {"interpolated", s.interpolated ? json(*s.interpolated) : json(nullptr)}});
  }
  j["samples"] = ss;
  json eff = json::array();
  for (std::size_t k = 0; k < regression.effects.size(); ++k) {
    const auto& e = regression.effects[k];
    eff.push_back({{"input", inputs[k]}, {"sd", e.sd}, {"per_sd", e.per_sd}, {"se", e.se},
                   {"ci", json::array({e.ci.lo, e.ci.hi})}, {"src", e.src}});
  }
  j["effects"] = {{"per_sd", eff}, {"r2", regression.r2}, {"df", regression.df}, {"n", regression.n},
                  {"confidence", effects_confidence}, {"why_not", effects_why_not}};
  j["samples_planned"] = samples_planned;
  j["samples_waiting"] = samples_waiting;
  return j;
}

}  // namespace riser::analysis
