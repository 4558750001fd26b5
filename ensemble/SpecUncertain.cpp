// `uncertain`: distributions of scene inputs and the design that samples them (docs/ENSEMBLE.md,
// "Uncertain inputs"). The samples become explicit points, so everything downstream (ids, seeds,
// make, the pool, MPI, Slurm, kill and resume) treats them as any point.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/scene/Scene.hpp"
#include "ensemble/SpecCheck.hpp"

namespace riser::ensemble {

using sampling::InputDistribution;

std::size_t UncertainInputs::runs() const {
  return design == Design::Saltelli ? sampling::saltelliRuns(inputs.size(), samples) : samples;
}

const char* uncertainDesignName(UncertainInputs::Design d) {
  switch (d) {
    case UncertainInputs::Design::MonteCarlo: return "monte_carlo";
    case UncertainInputs::Design::LatinHypercube: return "latin_hypercube";
    case UncertainInputs::Design::Sobol: return "sobol";
    case UncertainInputs::Design::Saltelli: return "saltelli";
  }
  return "?";
}

namespace speccheck {

namespace {

std::string rangeText(double lo, double hi) {
  std::string s = "[";  // appended: GCC 12's -Wrestrict misfires on "[" + std::string&&
  s += dumpForMessage(json(lo));
  s += ", ";
  s += dumpForMessage(json(hi));
  s += "]";
  return s;
}

// [lo, hi] of `range` (finite, lo < hi), inside the key's valid range.
std::pair<double, double> readRange(const Ctx& c, const std::string& path, const ordered_json& v,
                                    const SceneNumberRange& valid) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    c.fail(path, "expected [lo, hi], two numbers, got " + dumpForMessage(toJson(v)));
  const double lo = v[0].get<double>(), hi = v[1].get<double>();
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
    c.fail(path, "expected finite lo < hi, got " + rangeText(lo, hi));
  if (!valid.contains(lo) || !valid.contains(hi))
    c.fail(path, "expected a range inside the key's valid values (" + std::string(valid.description) + "), got " +
                     rangeText(lo, hi));
  return {lo, hi};
}

double readParameter(const Ctx& c, const std::string& path, const ordered_json& obj, const char* key, bool positive) {
  if (!obj.contains(key)) c.fail(path + "/" + key, positive ? "missing; expected a positive number" : "missing; expected a number");
  const auto& v = obj[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()) || (positive && !(v.get<double>() > 0)))
    c.fail(path + "/" + key, std::string(positive ? "expected a positive number" : "expected a finite number") + ", got " +
                                 dumpForMessage(toJson(v)));
  return v.get<double>();
}

// The share of a normal (in log for the lognormal) distribution's mass outside [lo, hi].
double massOutside(double mu, double sd, double lo, double hi) {
  auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - mu) / (sd * std::sqrt(2.0))); };
  return (std::isfinite(lo) ? cdf(lo) : 0.0) + (std::isfinite(hi) ? 1.0 - cdf(hi) : 0.0);
}

InputDistribution parseInput(const Ctx& c, const std::string& path, const std::string& key, const ordered_json& v,
                             const json& leaf, std::vector<std::string>& warnings) {
  requireObject(c, path, v);
  if (!leaf.is_number())
    c.fail(path, "'" + key + "' is not a number (" + expectedOf(leaf, false) + "); only numeric scene keys can be uncertain");
  const auto valid = sceneNumberRange(pointerOf(key));
  if (!valid) c.fail(path, "'" + key + "' has no numeric range in the scene");
  if (!v.contains("distribution"))
    c.fail(path + "/distribution", "missing; expected one of \"uniform\", \"normal\", \"lognormal\", \"choice\"");
  const auto& kind = v["distribution"];
  const std::string k = kind.is_string() ? kind.get<std::string>() : "";
  InputDistribution d;
  if (leaf.is_number_integer() && k != "choice")
    c.fail(path + "/distribution", "'" + key + "' takes integers; expected \"choice\" with integer values");
  if (k == "uniform") {
    checkKeys(c, path, v, {"distribution", "range"});
    if (!v.contains("range")) c.fail(path + "/range", "missing; expected [lo, hi]");
    auto [lo, hi] = readRange(c, path + "/range", v["range"], *valid);
    d = sampling::uniformInput(lo, hi);
  } else if (k == "normal" || k == "lognormal") {
    const bool logn = k == "lognormal";
    checkKeys(c, path, v, {"distribution", logn ? "mu" : "mean", logn ? "sigma" : "sd", "range"});
    const double mu = readParameter(c, path, v, logn ? "mu" : "mean", false);
    const double sd = readParameter(c, path, v, logn ? "sigma" : "sd", true);
    // Truncated to the range given, else to the key's valid range; a truncation end must be a
    // value the key takes, and an unbounded end of the key stays unbounded.
    double lo = valid->lo, hi = valid->hi;
    if (logn) lo = std::max(lo, 0.0);
    if (v.contains("range")) {
      std::tie(lo, hi) = readRange(c, path + "/range", v["range"], *valid);
    } else {
      // Truncated by the key's own range, which the spec did not ask for: said, with how much.
      const double out = logn ? massOutside(mu, sd, lo > 0 ? std::log(lo) : -HUGE_VAL, std::log(hi))
                              : massOutside(mu, sd, lo, hi);
      if (out > 1e-6) {
        char share[32];
        std::snprintf(share, sizeof share, "%.3g", 100 * out);
        warnings.push_back(path + ": the " + k + " distribution has " + share + " % of its mass outside what '" +
                           key + "' takes (" + valid->description + ") and is truncated to it; give " + path +
                           "/range to state the truncation");
      }
    }
    try {
      d = logn ? sampling::logNormalInput(mu, sd, lo, hi) : sampling::normalInput(mu, sd, lo, hi);
      sampling::validate(d);
    } catch (const std::invalid_argument& e) {
      c.fail(path, std::string("expected a distribution with mass in its range: ") + e.what());
    }
  } else if (k == "choice") {
    checkKeys(c, path, v, {"distribution", "values", "weights"});
    if (!v.contains("values") || !v["values"].is_array() || v["values"].empty())
      c.fail(path + "/values", "expected a non-empty array of values");
    std::vector<double> values, weights;
    for (std::size_t i = 0; i < v["values"].size(); ++i) {
      const json x = toJson(v["values"][i]);
      if (!matchesLeaf(leaf, x) || !valid->contains(x.get<double>()))
        c.fail(path + "/values/" + std::to_string(i), "expected " + std::string(valid->description) + ", got " + dumpForMessage(x));
      values.push_back(x.get<double>());
    }
    if (v.contains("weights")) {
      const auto& w = v["weights"];
      if (!w.is_array() || w.size() != values.size())
        c.fail(path + "/weights", "expected " + std::to_string(values.size()) + " positive numbers, one per value");
      for (std::size_t i = 0; i < w.size(); ++i) {
        if (!w[i].is_number() || !(w[i].get<double>() > 0) || !std::isfinite(w[i].get<double>()))
          c.fail(path + "/weights/" + std::to_string(i), "expected a positive number, got " + dumpForMessage(toJson(w[i])));
        weights.push_back(w[i].get<double>());
      }
    }
    d = sampling::choiceInput(values, weights);
  } else {
    c.fail(path + "/distribution", "expected one of \"uniform\", \"normal\", \"lognormal\", \"choice\", got " +
                                       dumpForMessage(toJson(kind)));
  }
  return d;
}

}  // namespace

void parseUncertain(const Ctx& c, const ordered_json& block, StudySpec& s) {
  requireObject(c, "/uncertain", block);
  checkKeys(c, "/uncertain", block, {"inputs", "design", "base", "samples", "seed"});
  if (!s.points.empty()) c.fail("/uncertain", "a study draws its points from /uncertain or lists them in /points, not both");
  if (s.design.enabled) c.fail("/uncertain", "an adaptive design chooses the velocities only; /uncertain needs a /grid");
  auto& u = s.uncertain;
  u.enabled = true;
  if (!block.contains("inputs") || !block["inputs"].is_object() || block["inputs"].empty())
    c.fail("/uncertain/inputs", "expected an object of scene key -> distribution, with at least one key");
  for (auto it = block["inputs"].begin(); it != block["inputs"].end(); ++it) {
    const std::string path = "/uncertain/inputs/" + esc(it.key());
    const json& leaf = requireSceneKey(c, path, it.key());
    for (auto& [k, v] : s.grid)
      if (k == it.key()) c.fail(path, "'" + it.key() + "' is also a grid key; use one or the other");
    for (auto& [k, v] : s.set)
      if (k == it.key()) c.fail(path, "'" + it.key() + "' is also set in /set; use one or the other");
    u.inputs.push_back({it.key(), parseInput(c, path, it.key(), it.value(), leaf, s.warnings), leaf});
  }
  const std::size_t d = u.inputs.size();
  const std::string design = block.contains("design") && block["design"].is_string() ? block["design"].get<std::string>() : "";
  bool known = false;
  for (auto k : {UncertainInputs::Design::MonteCarlo, UncertainInputs::Design::LatinHypercube,
                 UncertainInputs::Design::Sobol, UncertainInputs::Design::Saltelli})
    if (design == uncertainDesignName(k)) u.design = k, known = true;
  if (!known)
    c.fail("/uncertain/design", "expected one of \"monte_carlo\", \"latin_hypercube\", \"sobol\", \"saltelli\", got " +
                                    (block.contains("design") ? dumpForMessage(toJson(block["design"])) : std::string("nothing")));
  if (block.contains("base")) {
    if (u.design != UncertainInputs::Design::Saltelli) c.fail("/uncertain/base", "only the saltelli design has a base sequence");
    const auto& b = block["base"];
    if (b == "sobol") u.base = sampling::DesignKind::Sobol;
    else if (b == "monte_carlo") u.base = sampling::DesignKind::MonteCarlo;
    else c.fail("/uncertain/base", "expected \"sobol\" or \"monte_carlo\", got " + dumpForMessage(toJson(b)));
  }
  if (!block.contains("samples")) c.fail("/uncertain/samples", "missing; expected the number of input samples");
  u.samples = static_cast<std::size_t>(readUnsigned(c, "/uncertain/samples", block["samples"], 1, kMaxPoints));
  if (block.contains("seed")) u.seed = readUnsigned(c, "/uncertain/seed", block["seed"], 0, 0x7fffffffffffffffULL);
  if (u.design == UncertainInputs::Design::Saltelli) {
    // The indices rest on the variance between rows and on each run's seed variance: too few of
    // either and the intervals mean nothing (docs/SENSITIVITY.md).
    if (u.samples < 8)
      c.fail("/uncertain/samples", "the saltelli design needs at least 8 rows for its indices' intervals, got " +
                                       std::to_string(u.samples));
    if (s.seed_count < 2)
      c.fail("/seeds/count", "the saltelli design needs at least 2 seeds per input sample (the seed's share of the "
                             "variance), got " + std::to_string(s.seed_count));
    const std::size_t baseDim = 2 * d;
    if (u.base == sampling::DesignKind::Sobol && baseDim > sampling::kSobolMaxDim)
      c.fail("/uncertain/inputs", "a Sobol' base holds at most " + std::to_string(sampling::kSobolMaxDim / 2) +
                                      " inputs, got " + std::to_string(d));
  } else if (u.design == UncertainInputs::Design::Sobol && d > sampling::kSobolMaxDim) {
    c.fail("/uncertain/inputs", "a Sobol' design holds at most " + std::to_string(sampling::kSobolMaxDim) + " inputs");
  }
  if (u.runs() > kMaxPoints)
    c.fail("/uncertain/samples", "expected at most " + std::to_string(kMaxPoints) + " input samples in one study, got " +
                                     std::to_string(u.runs()));
}

void drawUncertainSamples(StudySpec& s) {
  const auto& u = s.uncertain;
  const std::size_t d = u.inputs.size();
  // The samples: unit points of the design, through each input's transform, as explicit points.
  sampling::DesignSettings ds;
  ds.seed = u.seed;
  sampling::PointSet unit;
  if (u.design == UncertainInputs::Design::Saltelli) {
    ds.kind = u.base;
    unit = sampling::saltelliPoints(ds, d, u.samples);
  } else {
    ds.kind = u.design == UncertainInputs::Design::MonteCarlo ? sampling::DesignKind::MonteCarlo
              : u.design == UncertainInputs::Design::Sobol    ? sampling::DesignKind::Sobol
                                                               : sampling::DesignKind::LatinHypercube;
    ds.lhs_points = u.samples;
    unit = sampling::unitPoints(ds, d, 0, u.samples);
  }
  std::vector<InputDistribution> dists;
  for (const auto& in : u.inputs) dists.push_back(in.distribution);
  const sampling::PointSet x = sampling::toInputs(dists, unit);
  std::vector<std::string> keys;
  for (const auto& in : u.inputs) keys.push_back(in.key);
  std::sort(keys.begin(), keys.end());
  s.point_keys = keys;
  for (std::size_t run = 0; run < x.count; ++run) {
    std::vector<Assignment> point;
    for (std::size_t k = 0; k < d; ++k) point.emplace_back(u.inputs[k].key, canonical(u.inputs[k].leaf, json(x(run, k))));
    layout::DesignSample meta;
    meta.run = run;
    if (u.design == UncertainInputs::Design::Saltelli) meta.saltelli = sampling::saltelliRole(d, run);
    s.points.push_back(std::move(point));
    s.point_samples.push_back(std::move(meta));
  }
}

}  // namespace speccheck

}  // namespace riser::ensemble
