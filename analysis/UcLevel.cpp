// U_L (docs/ANALYSIS.md, "Critical velocity"): the level crossing of LevelCrossing.cpp turned into
// the method's decision, set and validity.
#include "analysis/CriticalVelocity.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "analysis/LevelCrossing.hpp"
#include "analysis/ReportFormat.hpp"
#include "analysis/UcDetail.hpp"

namespace riser::analysis {

using nlohmann::json;
using uc_detail::finiteOrNull;
using uc_detail::fmt;
using uc_detail::kInf;

namespace {


}  // namespace

CriticalVelocity levelCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& stratum, const UcOptions& opt,
                                       const std::vector<Outcome>& outcome) {
  CriticalVelocity r;
  r.method = Estimator::Level;
  r.ci_method = "sign tests in two fixed sequences (whole grid gaps)";
  LevelOptions lo;
  lo.level = opt.level, lo.confidence = opt.confidence, lo.floor = opt.floor;
  lo.magnitude_min_seeds = opt.magnitude_min_seeds;
  LevelCrossing c = outcome.empty() ? levelCrossing(u, y, lo) : levelCrossing(u, y, outcome, lo);
  r.fit = toJson(c);
  r.crossing = c;
  const std::string lv = fmt("%g", opt.level);
  const std::string rules = "lower side: " + c.lo_side.text + "; upper side: " + c.hi_side.text;
  std::string point;
  if (c.interpolated)
    point = fmt("%.4g", *c.interpolated) + " m/s interpolated" + (c.outside_set ? ", outside the set" : "");
  if (c.crossing_first && c.crossing_last && *c.crossing_first != *c.crossing_last)
    point += std::string(point.empty() ? "" : "; ") + "the medians cross from " + fmt("%.4g", *c.crossing_first) +
             " to " + fmt("%.4g", *c.crossing_last) + " m/s";
  const std::string mag = "; the magnitude set (log-symmetric seeds) is " + rangeText(c.mag_lo, c.mag_hi);
  bool anyTested = false;
  for (const auto& p : c.points) anyTested = anyTested || p.sequence_tested;
  if (!std::isfinite(c.lo) && !std::isfinite(c.hi)) {
    // No velocity had the runs to be tested at all: say that in one clause, not twice.
    r.decision = anyTested ? "no crossing located: neither sequence of sign tests rejects at " +
                                 fmt("%.3g", c.alpha_side) + " (" + rules + ")"
                           : "no crossing located: no velocity has the runs to decide a side (" +
                                 std::to_string(signTestMinRuns(c.alpha_side)) + " on one side of " + lv +
                                 " for a sign test at " + fmt("%.3g", c.alpha_side) + ", or " +
                                 std::to_string(std::max<std::size_t>(c.magnitude_min_seeds, 2)) +
                                 " developed for the magnitude test)";
    r.decision += (point.empty() ? "" : "; " + point) + mag;
  } else {
    r.supported = true;
    if (std::isfinite(c.lo)) r.ci_lo = c.lo;
    if (std::isfinite(c.hi)) r.ci_hi = c.hi;
    if (c.closed()) {
      if (c.interpolated) r.estimate = c.interpolated;
      r.decision = "U_L between " + fmt("%g", c.lo) + " and " + fmt("%g", c.hi) + " m/s (whole grid gaps" +
                   (point.empty() ? "" : "; " + point) + "): " + rules;
    } else if (std::isfinite(c.hi)) {
      r.decision = "U_L at or below " + fmt("%g", c.hi) + " m/s, possibly below the sampled range (" + rules + ")" +
                   (point.empty() ? "" : "; " + point);
    } else {
      r.decision = "U_L at or above " + fmt("%g", c.lo) + " m/s, possibly above the sampled range (" + rules + ")" +
                   (point.empty() ? "" : "; " + point);
    }
    r.decision += mag;
  }
  for (const auto& n : c.notes) r.decision += "; " + n;
  // What the coverage rests on: a monotone median, and log-symmetric seeds only where the magnitude
  // test closed a side.
  std::string v = "valid for any distribution of the seeds under a median monotone in U (exact sign tests)";
  for (const SetSide* s : {&c.lo_side, &c.hi_side})
    if (s->rule == LevelRule::Magnitude)
      v = "one side closed by the magnitude test at " + fmt("%g", s->u) +
          " m/s: valid if the seeds there scatter log-symmetrically (checked: no straddle of L, " +
          std::to_string(c.magnitude_min_seeds) + " or more seeds)";
  if (c.unresolved) v += "; " + std::to_string(c.unresolved) + " unresolved realizations counted aside";
  r.validity = v;
  return r;
}

}  // namespace riser::analysis
