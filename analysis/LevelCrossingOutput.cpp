// U_L's level crossing as report.json / threshold.json write it and as the report's per-velocity
// table shows it (LevelCrossing.hpp); the computation is LevelCrossing.cpp.
#include "analysis/LevelCrossing.hpp"

#include <cmath>

#include "analysis/ReportFormat.hpp"

namespace riser::analysis {

using nlohmann::json;

namespace {
// A set's side: its value, or null when open.
json side(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
}  // namespace

json toJson(const LevelCrossing& c) {
  json pts = json::array();
  for (const auto& p : c.points)
    pts.push_back({{"u", p.u},
                   {"n", p.n},
                   {"dense", p.dense},
                   {"unresolved", p.unresolved},
                   {"above", p.above},
                   {"below", p.below},
                   {"p_above", p.p_above},
                   {"p_below", p.p_below},
                   {"median_log", p.median_log},
                   {"median_fitted_log", p.median_fitted},
                   {"sequence_tested", p.sequence_tested},
                   {"magnitude_allowed", p.magnitude_allowed},
                   {"class", levelClassName(p.cls)},
                   {"rule", levelRuleName(p.rule)},
                   {"mean_log", p.mean},
                   {"sd_log", p.sd},
                   {"moderated_var", p.var},
                   {"df", p.df},
                   {"se", p.se},
                   {"lower", side(p.lower)},
                   {"upper", side(p.upper)},
                   {"fitted_log", p.fitted},
                   {"median", std::exp(p.counted() ? p.median_log : p.mean)},
                   {"magnitude_class", p.tested ? levelClassName(p.mag_cls) : "untested"}});
  auto sideJson = [](const SetSide& s) {
    return json{{"u", std::isnan(s.u) ? json(nullptr) : json(s.u)}, {"rule", levelRuleName(s.rule)}, {"text", s.text}};
  };
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  return {{"estimand", "U_L: the velocity at which P(y > L) = 1/2, where the median over seeds of the order parameter "
                       "crosses the level"},
          {"method", "sign tests in two fixed sequences (alpha / 2 each); the magnitude test where checked"},
          {"level", c.level},
          {"log_level", c.log_level},
          {"confidence", c.confidence},
          {"alpha_side", c.alpha_side},
          {"magnitude_min_seeds", c.magnitude_min_seeds},
          {"set", json::array({side(c.lo), side(c.hi)})},
          {"set_lower", sideJson(c.lo_side)},
          {"set_upper", sideJson(c.hi_side)},
          {"interpolated", opt(c.interpolated)},
          {"interpolated_outside_set", c.outside_set},
          {"crossing_range", json::array({opt(c.crossing_first), opt(c.crossing_last)})},
          {"dense", c.dense},
          {"unresolved", c.unresolved},
          {"set_if_unresolved_above", json::array({side(c.lo_if_above), side(c.hi_if_above)})},
          {"set_if_unresolved_below", json::array({side(c.lo_if_below), side(c.hi_if_below)})},
          {"magnitude_set", json::array({side(c.mag_lo), side(c.mag_hi)})},
          {"alpha_each", c.alpha_each},
          {"tested_velocities", c.tested},
          {"variance_model",
           {{"log_var", "c0 + c1 (U - u0)"},
            {"c0", c.variance.c0},
            {"c1", c.variance.c1},
            {"u0", c.variance.u0},
            {"prior_df", c.variance.prior_df},
            {"velocities", c.variance.velocities}}},
          {"points", pts},
          {"notes", c.notes}};
}

LevelPointTable levelPointTable(const LevelCrossing& c) {
  LevelPointTable t;
  t.head = {"U [m/s]", "counted (dense)", "unresolved", "above / below L", "p above", "p below", "median",
            "class (rule)", "magnitude class"};
  for (const auto& p : c.points) {
    std::string cls = p.sequence_tested ? levelClassName(p.cls) : "not tested";
    if (p.rule != LevelRule::None) cls += std::string(" (") + levelRuleName(p.rule) + ")";
    t.rows.push_back({num(p.u), std::to_string(p.counted()) + " (" + std::to_string(p.dense) + ")",
                      std::to_string(p.unresolved), std::to_string(p.above) + " / " + std::to_string(p.below),
                      p.counted() ? pValueText(p.p_above) : "-", p.counted() ? pValueText(p.p_below) : "-",
                      p.counted() ? num(std::exp(p.median_log)) : "-", cls,
                      p.tested ? levelClassName(p.mag_cls) : "untested"});
  }
  return t;
}

}  // namespace riser::analysis
