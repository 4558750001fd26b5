// The report's section on the critical velocity under the uncertain inputs (UlUnderInputs.hpp).
#include <cmath>

#include "analysis/ReportFormat.hpp"
#include "analysis/ReportSections.hpp"

namespace riser::analysis {

std::vector<Block> ulUnderInputsSection(const StudyResult& r) {
  std::vector<Block> out;
  if (r.ul_under_inputs.empty()) return out;
  auto para = [&](const std::string& t) { out.push_back(Paragraph{t, Paragraph::Style::Plain}); };
  out.push_back(Heading{"Uncertain inputs: the critical velocity", 2});
  para("Form: nested. Every input sample has its own velocity grid, and U_L(x) is the study's level crossing "
       "(docs/ANALYSIS.md, \"Critical velocity\") of that sample's realizations alone, its set at the simultaneous "
       "level 1 - alpha / n (Bonferroni over the n samples). The interval is the union of the samples' sets: it holds "
       "the U_L of every sampled input at once with probability >= " + num(100 * r.settings.confidence, 3) +
       " %: it covers the sampled inputs' own U_L values, not a quantile range of U_L over the input distribution; "
       "it carries both the spread over the inputs and each sample's estimation error, and like every set it "
       "is made of whole grid gaps. Each sample's set follows the study's rules: sign tests at alpha / (2 n) per side, "
       "so a sample needs about 10 seeds on one side of the level at a velocity to close a side there (2 seeds a "
       "velocity close nothing). Not a joint design with a model in (U, x): the order parameter falls steeply "
       "across the transition, which no smooth monotone model in U fits, while the per-sample crossing needs no "
       "model. The interpolated crossings are descriptive; their regression on the inputs (each input in units of "
       "its sample sd) gives effects on the interpolant (the antitonic median fit's crossing), not on a measured "
       "quantity.");
  std::vector<std::vector<std::string>> rows;
  for (const auto& q : r.ul_under_inputs) {
    std::string quant = "-";
    if (q.quantiles.size() == 5)
      quant = num(q.quantiles[0], 4) + " / " + num(q.quantiles[2], 4) + " / " + num(q.quantiles[4], 4);
    rows.push_back({groupLabel(q.fixed), std::to_string(q.samples.size()) + " of " + std::to_string(q.samples_planned),
                    std::to_string(q.closed), num(100 * q.each_confidence, 4) + " %",
                    q.why_not.empty() ? rangeText(q.lo, q.hi) : q.why_not, quant});
  }
  out.push_back(TableBlock{{"group", "input samples used", "closed sets", "each sample's level",
                            "U_L interval [m/s] (inputs + estimation)", "interpolated U_L 5 / 50 / 95 % (closed sets) [m/s]"},
                           rows,
                           {}});
  for (const auto& q : r.ul_under_inputs) {
    const std::string g = groupLabel(q.fixed);
    if (q.samples_waiting > 0)
      out.push_back(Paragraph{g + ": " + std::to_string(q.samples_waiting) + " of " + std::to_string(q.samples_planned) +
                                  " input samples have realizations still to run and are left out: the sets, the "
                                  "interval, the quantiles and the effects are over the complete samples (the design's "
                                  "order decides which ran first, not their outcome)",
                              Paragraph::Style::Warning});
    if (q.why_not.empty() && q.closed < q.samples.size()) {
      std::size_t lacking = 0;  // open because a velocity of the grid has no developed realization
      for (const auto& s : q.samples) lacking += !s.interpolated && s.velocities < s.velocities_planned;
      out.push_back(Paragraph{g + ": " + std::to_string(q.samples.size() - q.closed) + " of " +
                                  std::to_string(q.samples.size()) +
                                  " samples have an open set (their U_L outside the grid, or a velocity not classified" +
                                  (lacking ? "; " + std::to_string(lacking) +
                                                 " of them have no developed realization at some velocity of their grid"
                                           : std::string()) +
                                  "): the interval is open on that side, and the quantiles and effects describe the "
                                  "closed samples only (censored)",
                              Paragraph::Style::Warning});
    }
    const auto& reg = q.regression;
    if (reg.effects.empty()) {
      if (!q.effects_why_not.empty()) para(g + ": no effects: " + q.effects_why_not + ".");
      continue;
    }
    para(g + ": least squares of the interpolated U_L on the standardized inputs over " + std::to_string(reg.n) +
         " closed samples, R^2 = " + num(reg.r2, 3) + ", residual df " + std::to_string(reg.df) + "; t intervals at " +
         num(100 * q.effects_confidence, 4) + " % each (" + num(100 * q.confidence, 3) +
         " % simultaneous over the inputs, Bonferroni). These are effects on the interpolated crossing: an input "
         "whose interval excludes 0 moves the interpolant, and U_L with it as far as the interpolation between the "
         "grid's velocities holds.");
    std::vector<std::vector<std::string>> er;
    for (std::size_t k = 0; k < reg.effects.size(); ++k) {
      const auto& e = reg.effects[k];
      const bool moves = e.ci.lo > 0 || e.ci.hi < 0;
      er.push_back({q.inputs[k], num(e.sd, 3), num(e.per_sd, 3), rangeText(e.ci.lo, e.ci.hi, 3),
                    moves ? (e.per_sd > 0 ? "raises the interpolant" : "lowers the interpolant") : "not resolved"});
    }
    out.push_back(
        TableBlock{{"input", "sample sd", "interpolated U_L change per sd [m/s]", "interval", "reading"}, er, {}});
  }
  return out;
}

}  // namespace riser::analysis
