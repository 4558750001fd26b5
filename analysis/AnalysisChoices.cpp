#include "analysis/AnalysisChoices.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "analysis/Study.hpp"

namespace riser::analysis {

using nlohmann::json;

namespace {

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

json UcDifference::toJson() const {
  json d = {{"group", group}, {"reference", reference}, {"method", toString(method)}};
  d["difference"] = difference ? json(*difference) : json(nullptr);
  if (interpolated) d["difference_kind"] = "interpolated";
  d["range"] = range ? json::array({finiteOrNull(range->lo), finiteOrNull(range->hi)}) : json(nullptr);
  d["note"] = note;
  return d;
}

json toJson(const std::vector<UcDifference>& differences) {
  json out = json::array();
  for (const auto& d : differences) out.push_back(d.toJson());
  return out;
}

json ChoiceVariant::toJson() const {
  json entry = {{"variant", name}, {"description", description}};
  if (error) {
    entry["error"] = *error;
    return entry;
  }
  json gs = json::array();
  for (const auto& g : groups) {
    json m = json::array();
    for (const auto& c : g.uc) m.push_back(c.brief());
    gs.push_back({{"fixed", g.fixed}, {"critical_velocity", m}, {"developed_realizations", g.developed_realizations}});
  }
  entry["groups"] = gs;
  return entry;
}

json toJson(const std::vector<ChoiceVariant>& variants) {
  json out = json::array();
  for (const auto& v : variants) out.push_back(v.toJson());
  return out;
}

std::vector<ChoiceVariant> choiceVariants(const StudyResult& r, const std::string& studyDir,
                                                    const layout::StudyIndex& index, const AnalysisSettings& base,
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
  std::vector<ChoiceVariant> out;
  for (const auto& v : vs) {
    ChoiceVariant entry{v.name, v.description, std::nullopt, {}};
    try {
      std::ostringstream quiet;
      // Another region or window re-reads the files; another threshold or order parameter only
      // refits the groups of this analysis under the variant's rule.
      StudyResult reread;
      if (v.reread) reread = analyzeStudy(studyDir, index, v.s, quiet, false);
      const StudyResult& alt = v.reread ? reread : r;
      for (std::size_t gi = 0; gi < alt.groups.size(); ++gi) {
        ChoiceGroup g;
        g.fixed = alt.groups[gi].fixed;
        g.uc = v.reread ? alt.groups[gi].uc : groupCriticalVelocities(r, r.groups[gi], v.s, v.s.unstable, gi);
        for (std::size_t pi : alt.groups[gi].points) g.developed_realizations += alt.points[pi].members.size();
        entry.groups.push_back(std::move(g));
      }
    } catch (const std::exception& e) {
      entry.error = e.what();
      entry.groups.clear();  // a failed variant reports its error only, never part of its groups
    }
    out.push_back(std::move(entry));
  }
  log << "analyze: " << vs.size() << " analysis-choice variants done\n";
  return out;
}

std::vector<UcDifference> ucDifferences(const std::vector<GroupResult>& groups) {
  std::vector<UcDifference> out;
  if (groups.size() < 2) return out;
  const auto& ref = groups.front();
  for (std::size_t gi = 1; gi < groups.size(); ++gi)
    for (std::size_t m = 0; m < groups[gi].uc.size() && m < ref.uc.size() && m < kUcOnset; ++m) {
      const auto &a = groups[gi].uc[m], &b = ref.uc[m];
      UcDifference d;
      d.group = groups[gi].fixed;
      d.reference = ref.fixed;
      d.method = a.method;
      auto ra = a.range(), rb = b.range();
      if (!ra || !rb) {
        d.note = "not both supported";
      } else if (a.method == Estimator::Level) {
        // Sets of whole grid gaps: every difference the two sets allow, never finer than both
        // designs resolve; it holds whenever both sets do (confidence >= 1 - 2 alpha).
        if (a.estimate && b.estimate) d.difference = *a.estimate - *b.estimate;
        d.interpolated = true;
        d.range = Interval{ra->lo - rb->hi, ra->hi - rb->lo};
        d.note = "every difference the two sets allow (it holds when both sets do: confidence >= 1 - 2 alpha); the "
                 "difference of the interpolated points beside it";
      } else if (a.estimate && b.estimate) {
        // Independent groups: the interval half-widths combined in quadrature (approximate).
        double est = *a.estimate - *b.estimate;
        double lo = std::sqrt(std::pow(*a.estimate - ra->lo, 2) + std::pow(rb->hi - *b.estimate, 2));
        double hi = std::sqrt(std::pow(ra->hi - *a.estimate, 2) + std::pow(*b.estimate - rb->lo, 2));
        d.difference = est;
        // An open side stays open (an infinite half-width).
        d.range = Interval{std::isfinite(lo) ? est - lo : -lo, std::isfinite(hi) ? est + hi : hi};
        d.note = "estimate difference; interval: the two intervals' half-widths combined in quadrature (approximate)";
      } else {
        d.range = Interval{ra->lo - rb->hi, ra->hi - rb->lo};
        d.note = "range of differences between the two ranges (brackets or intervals)";
      }
      out.push_back(std::move(d));
    }
  return out;
}

}  // namespace riser::analysis
