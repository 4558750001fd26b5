// U_L (docs/ANALYSIS.md, "Critical velocity"): the level crossing of LevelCrossing.cpp turned into
// the method's decision, set and validity.
#include "analysis/CriticalVelocity.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "analysis/LevelCrossing.hpp"
#include "analysis/UcDetail.hpp"

namespace riser::analysis {

using nlohmann::json;
using uc_detail::finiteOrNull;
using uc_detail::fmt;
using uc_detail::designNote;
using uc_detail::kInf;

CriticalVelocity levelCriticalVelocity(const std::vector<double>& u, const std::vector<double>& y,
                                       const std::vector<int>& stratum, const UcOptions& opt) {
  CriticalVelocity r;
  r.method = UcMethod::Level;
  r.ci_method = "test inversion (union of grid gaps)";
  LevelCrossing c = levelCrossing(u, y, {opt.level, opt.confidence, opt.floor});
  r.fit = toJson(c);
  r.crossing = c;
  const std::string lv = fmt("%g", opt.level);
  const std::string each = "one-sided bounds at " + fmt("%.3g", c.alpha_each) + " each, Bonferroni over " +
                           std::to_string(c.tested) + " velocities";
  std::vector<std::string> ambiguous;
  for (const auto& p : c.points)
    if (p.tested && p.cls == LevelClass::Ambiguous) ambiguous.push_back(fmt("%g", p.u));
  std::string amb;
  if (!ambiguous.empty()) {
    amb = "; class ambiguous at U = ";
    for (std::size_t i = 0; i < ambiguous.size(); ++i) amb += (i ? ", " : "") + ambiguous[i];
    amb += " m/s";
  }
  if (c.tested == 0 || (!std::isfinite(c.lo) && !std::isfinite(c.hi))) {
    r.decision = c.tested == 0 ? "no crossing located: no velocity has a variance estimate (every point has one seed)"
                               : "no crossing located: no velocity's median order parameter is significantly above or "
                                 "below the level " + lv + " (" + each + ")" + amb;
    return r;
  }
  r.supported = true;
  if (std::isfinite(c.lo)) r.ci_lo = c.lo;
  if (std::isfinite(c.hi)) r.ci_hi = c.hi;
  if (c.closed()) {
    r.estimate = c.interpolated;
    r.decision = "U_L between " + fmt("%g", c.lo) + " and " + fmt("%g", c.hi) + " m/s (whole grid gaps; " +
                 fmt("%.4g", *c.interpolated) + " m/s interpolated): the median order parameter is above " + lv +
                 " at " + fmt("%g", c.lo) + " m/s and below it at " + fmt("%g", c.hi) + " m/s (" + each + ")" + amb;
  } else if (std::isfinite(c.hi)) {
    r.decision = "U_L at or below " + fmt("%g", c.hi) + " m/s, possibly below the sampled range: no velocity's median is "
                 "significantly above " + lv + " (" + each + ")" + amb;
  } else {
    r.decision = "U_L at or above " + fmt("%g", c.lo) + " m/s, possibly above the sampled range: no velocity above it is "
                 "significantly below " + lv + " (" + each + ")" + amb;
  }
  for (const auto& n : c.violations) r.decision += "; " + n;
  r.validity = designNote(stratum, "level", 2);
  return r;
}

}  // namespace riser::analysis
