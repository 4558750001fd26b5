//! The spec's `design` key: a sequential threshold design (docs/ADAPTIVE.md), and the names of its
//! estimands.
#include <cmath>
#include <optional>
#include <string>

#include "ensemble/SpecCheck.hpp"

namespace riser::ensemble {

}  // namespace riser::ensemble

namespace riser::ensemble::speccheck {

// `design`: {"adaptive": {...}} (docs/ADAPTIVE.md). Checked at load like every key; the scenes at
// both ends of u_range are resolved by expand(), so an out-of-range velocity is found before a run.
void parseDesign(const Ctx& c, const ordered_json& d, const std::string& fixed, StudySpec& s) {
  requireObject(c, "/design", d);
  checkKeys(c, "/design", d, {"adaptive"});
  if (!d.contains("adaptive")) c.fail("/design/adaptive", "missing; expected the adaptive design's settings");
  const auto& a = d["adaptive"];
  const std::string P = "/design/adaptive";
  requireObject(c, P, a);
  checkKeys(c, P, a, {"target", "estimator", "u_range", "interval_width", "budget_core_hours", "batch",
                      "initial_velocities", "resolution", "max_batches"});
  AdaptiveDesign& x = s.design;
  x.enabled = true;
  if (a.contains("target")) {
    if (!a["target"].is_string() || a["target"].get<std::string>() != "critical_velocity")
      c.fail(P + "/target", "expected \"critical_velocity\", got " + dumpForMessage(toJson(a["target"])));
  }
  if (a.contains("estimator")) {
    const auto& e = a["estimator"];
    auto estimand = e.is_string() ? layout::estimatorFromName(e.get<std::string>()) : std::nullopt;
    if (estimand == Estimator::Onset) estimand.reset();  // descriptive: nothing to stop on
    if (!estimand)
      c.fail(P + "/estimator", std::string("expected \"level\" (U_L) or \"logistic\" (U_50), got ") +
                                   dumpForMessage(toJson(e)) +
                                   (e == "onset" ? " (the onset breakpoint is descriptive: it has no interval to stop on)"
                                                 : ""));
    x.estimator = *estimand;
  }
  for (const char* k : {"u_range", "interval_width", "budget_core_hours"})
    if (!a.contains(k)) c.fail(P + "/" + k, "missing; expected " + std::string(k == std::string("u_range") ? "[U_lo, U_hi] in m/s" : "a number > 0"));
  const auto& r = a["u_range"];
  if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number() ||
      !std::isfinite(r[0].get<double>()) || !std::isfinite(r[1].get<double>()) || r[0].get<double>() <= 0 ||
      r[1].get<double>() <= r[0].get<double>())
    c.fail(P + "/u_range", "expected [U_lo, U_hi] with 0 < U_lo < U_hi [m/s], got " + dumpForMessage(toJson(r)));
  x.u_lo = r[0].get<double>();
  x.u_hi = r[1].get<double>();
  auto positive = [&](const char* k, double& out, const std::string& unit) {
    out = readNumber(c, P + "/" + k, a[k], 0.0, "a number > 0 " + unit);
    if (out <= 0) c.fail(P + "/" + k, "expected a number > 0 " + unit + ", got " + dumpForMessage(toJson(a[k])));
  };
  positive("interval_width", x.interval_width, "[m/s]");
  if (x.interval_width >= x.u_hi - x.u_lo)
    c.fail(P + "/interval_width", "expected less than the width of /design/adaptive/u_range (" +
                                      json(x.u_hi - x.u_lo).dump() + " m/s), got " + json(x.interval_width).dump());
  positive("budget_core_hours", x.budget_core_hours, "[core-hours]");
  if (a.contains("batch")) x.batch = static_cast<int>(readUnsigned(c, P + "/batch", a["batch"], 1, 10000));
  if (a.contains("initial_velocities"))
    x.initial_velocities = static_cast<int>(readUnsigned(c, P + "/initial_velocities", a["initial_velocities"], 3, 1000));
  if (a.contains("resolution")) {
    positive("resolution", x.resolution, "[m/s]");
    if (x.resolution > 0.5 * x.interval_width)
      c.fail(P + "/resolution", "expected at most half of /design/adaptive/interval_width (" +
                                    json(0.5 * x.interval_width).dump() + " m/s), got " + json(x.resolution).dump());
  }
  if (a.contains("max_batches")) x.max_batches = static_cast<int>(readUnsigned(c, P + "/max_batches", a["max_batches"], 1, 100000));
  if (!fixed.empty())
    c.fail(fixed,
           "not allowed with /design/adaptive: the design chooses the velocities (one design per spec; "
           "fixed keys go in /set)");
  if (s.analysis.contains("velocity_key")) {
    if (!s.analysis["velocity_key"].is_string()) c.fail("/analysis/velocity_key", "expected a scene key (a string)");
    x.velocity_key = s.analysis["velocity_key"].get<std::string>();
  }
  requireSceneKey(c, s.analysis.contains("velocity_key") ? "/analysis/velocity_key" : P, x.velocity_key);
  for (auto& [k, v] : s.set)
    if (k == x.velocity_key)
      c.fail("/set/" + esc(k), "the adaptive design chooses '" + k + "'; remove it from /set");
}

}  // namespace riser::ensemble::speccheck
