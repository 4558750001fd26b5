#include "adaptive/DesignReport.hpp"

#include "analysis/ReportFormat.hpp"

namespace riser::adaptive {

using analysis::num;
using nlohmann::json;

analysis::ReportExtra designReport(const DesignState& state) {
  analysis::ReportExtra x;
  x.json_key = "design";
  const json file = designStateJson(state);
  x.json = {{"settings", file.value("settings", json::object())}, {"history", json::array()}, {"stopped", file["stopped"]}};
  for (std::size_t k = 0; k < state.batches.size(); ++k) {
    const Batch& b = state.batches[k];
    const json& f = file["batches"][k];
    x.json["history"].push_back({{"batch", b.index},
                                 {"phase", f["phase"]},
                                 {"why", b.why},
                                 {"velocities", f["add"]},
                                 {"realizations", b.realizations.size()},
                                 {"state", f["state"]},
                                 {"core_hours", b.after ? json(b.after->core_hours) : json(nullptr)},
                                 {"uc", b.after ? f["after"]["uc"] : json(nullptr)}});
  }

  x.blocks.push_back(analysis::Heading{"Adaptive design", 2});
  x.blocks.push_back(analysis::Paragraph{
      state.stopped ? "Stopped after " + std::to_string(state.batches.size()) + " batches, " +
                          num(state.stopped->core_hours, 3) + " core-hours: " + stopReasonName(state.stopped->reason) +
                          " (" + state.stopped->why + ")."
                    : std::string("The design has not stopped yet (`riser study run` continues it)."),
      analysis::Paragraph::Style::Plain});
  analysis::TableBlock t{{"batch", "phase", "velocities x new seeds", "core-hours after", "range after", "why"}, {}, {}};
  for (const auto& b : state.batches) {
    std::string us;
    for (const auto& a : b.add) us += (us.empty() ? "" : ", ") + num(a.u) + " x" + std::to_string(a.seeds);
    std::string range = "-";
    if (b.after && b.after->uc && b.after->uc->located) {
      const auto& uc = *b.after->uc;
      range = "[" + (uc.lo ? num(*uc.lo) : std::string("below")) + ", " + (uc.hi ? num(*uc.hi) : std::string("above")) +
              "]" + (uc.kind == analysis::RangeKind::Bracket ? " bracket" : "");
    }
    t.rows.push_back({std::to_string(b.index), phaseName(b.phase), us, b.after ? num(b.after->core_hours, 3) : "-", range,
                      b.why});
  }
  x.blocks.push_back(t);

  // The range after each batch against the core-hours spent; open sides drawn at the range's edge.
  if (state.settings) {
    const auto& d = state.settings->design;
    analysis::RangeChart c;
    c.name = "design_history";
    c.caption = "The adaptive design's range (U_L set, or U_50 interval or bracket) after each batch against the "
                "core-hours spent; labels are batch numbers.";
    c.xlabel = "core-hours spent";
    c.ylabel = "critical velocity range [m/s]";
    c.title = "adaptive design: the " + std::string(layout::toString(d.estimator)) + " range after each batch (open sides drawn at the edge of u_range)";
    c.series = "range after the batch";
    for (const auto& b : state.batches) {
      if (!b.after || !b.after->uc || !b.after->uc->located) continue;
      const auto& uc = *b.after->uc;
      const double lo = uc.lo ? *uc.lo : d.u_lo, hi = uc.hi ? *uc.hi : d.u_hi;
      c.rows.push_back({b.after->core_hours, uc.estimate ? *uc.estimate : 0.5 * (lo + hi), lo, hi, b.index});
    }
    x.charts.push_back(c);
  }
  return x;
}

}  // namespace riser::adaptive
