// The report's section on the critical velocity under the uncertain inputs (UlUnderInputs.hpp).
#include <cmath>

#include "analysis/ReportFormat.hpp"
#include "analysis/ReportSections.hpp"

namespace riser::analysis {

namespace {

std::string bound(double v) { return std::isfinite(v) ? num(v, 4) : (v < 0 ? "below range" : "above range"); }

}  // namespace

std::vector<Block> ulUnderInputsSection(const StudyResult& r) {
  std::vector<Block> out;
  if (r.ul_under_inputs.empty()) return out;
  auto para = [&](const std::string& t) { out.push_back(Paragraph{t, Paragraph::Style::Plain}); };
  out.push_back(Heading{"Uncertain inputs: the critical velocity", 2});
  para("Form: nested. Every input sample has its own velocity grid, and U_L(x) is the study's level crossing "
       "(docs/ANALYSIS.md, \"Critical velocity\") of that sample's realizations alone, its set at the simultaneous "
       "level 1 - alpha / n (Bonferroni over the n samples). The interval is the union of the samples' sets: it holds "
       "the U_L of every sampled input at once with probability >= " + num(100 * r.settings.confidence, 3) +
       " %, so it carries both the spread over the inputs and each sample's estimation error, and like every set it "
       "is made of whole grid gaps. Not a joint design with a model in (U, x): the order parameter falls steeply "
       "across the transition, which no smooth monotone model in U fits, while the per-sample crossing needs no "
       "model. The interpolated crossings inside the sets are descriptive; their regression on the inputs (each "
       "input in units of its sample sd) says which inputs move U_L.");
  std::vector<std::vector<std::string>> rows;
  for (const auto& q : r.ul_under_inputs) {
    std::string quant = "-";
    if (q.quantiles.size() == 5)
      quant = num(q.quantiles[0], 4) + " / " + num(q.quantiles[2], 4) + " / " + num(q.quantiles[4], 4);
    rows.push_back({groupLabel(q.fixed), std::to_string(q.samples.size()), std::to_string(q.closed),
                    num(100 * q.each_confidence, 4) + " %",
                    q.why_not.empty() ? "[" + bound(q.lo) + ", " + bound(q.hi) + "]" : q.why_not, quant});
  }
  out.push_back(TableBlock{{"group", "input samples", "closed sets", "each sample's level",
                            "U_L interval [m/s] (inputs + estimation)", "interpolated U_L 5 / 50 / 95 % [m/s]"},
                           rows,
                           {}});
  for (const auto& q : r.ul_under_inputs) {
    if (!q.effects_why_not.empty() || q.effects.empty()) {
      if (!q.effects_why_not.empty()) para(groupLabel(q.fixed) + ": no effects: " + q.effects_why_not + ".");
      continue;
    }
    para(groupLabel(q.fixed) + ": least squares of the interpolated U_L on the standardized inputs, R^2 = " +
         num(q.r2, 3) + ", residual df " + std::to_string(q.df) + "; " + num(100 * q.confidence, 3) +
         " % t intervals. An input whose interval excludes 0 moves U_L.");
    std::vector<std::vector<std::string>> er;
    for (const auto& e : q.effects) {
      const bool moves = e.ci.lo > 0 || e.ci.hi < 0;
      er.push_back({e.input, num(e.sd, 3), num(e.per_sd, 3), "[" + num(e.ci.lo, 3) + ", " + num(e.ci.hi, 3) + "]",
                    moves ? (e.per_sd > 0 ? "raises U_L" : "lowers U_L") : "not resolved"});
    }
    out.push_back(TableBlock{{"input", "sample sd", "U_L change per sd [m/s]", "interval", "reading"}, er, {}});
  }
  return out;
}

}  // namespace riser::analysis
