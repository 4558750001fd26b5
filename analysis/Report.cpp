#include "analysis/Report.hpp"

#include <filesystem>

#include "analysis/ReportFormat.hpp"
#include "analysis/ReportSections.hpp"
#include "analysis/Tables.hpp"
#include "core/util/Errors.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

ReportDocument reportDocument(const StudyResult& r, const Gnuplot& gp, const std::vector<Figure>& figures,
                              const std::vector<std::string>& plotNotes, const std::vector<ReportExtra>& extras) {
  ReportDocument doc{"riser report: " + r.name, {}};
  auto add = [&](std::vector<Block> blocks) {
    doc.blocks.insert(doc.blocks.end(), std::make_move_iterator(blocks.begin()), std::make_move_iterator(blocks.end()));
  };
  add(reportHeader(r));
  add(criticalVelocitySection(r));
  add(developedSection(r));
  add(pointsSection(r));
  add(riserProfilesSection(r));
  add(filterSpectrumSection(r));
  add(clusterDynamicsSection(r));
  add(inputSensitivitySection(r));
  add(ulUnderInputsSection(r));
  for (const auto& e : extras) add(e.blocks);
  add(plotsSection(gp, figures, plotNotes));
  add(exclusionsSection(r));
  add(methodsSection(r));
  return doc;
}

ReportOutcome writeReport(const StudyResult& r, const FigureInputs& in, const std::string& studyDir, std::ostream& log,
                          const std::vector<ReportExtra>& extras) {
  fs::path dir = fs::path(studyDir) / "report";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
  Plotter pl(r, dir);
  std::vector<std::string> notes = in.notes;
  // A nested design's groups are its input samples: their U plots (three per sample) give way to
  // the one plot of U_L per sample.
  const bool perSample = !r.ul_under_inputs.empty();
  if (perSample && !r.groups.empty())
    notes.push_back("the " + std::to_string(r.groups.size()) +
                    " groups are input samples of the uncertain inputs: their order-parameter and P(unstable) plots "
                    "against U are not drawn; ul_samples shows U_L per sample");
  if (r.counts.included > 0) {
    for (std::size_t gi = 0; gi < r.groups.size() && !perSample; ++gi) {
      pl.orderVsU(gi, false);
      pl.orderVsU(gi, true);
      pl.unstableFraction(gi);
    }
    if (!perSample) pl.ucVsGroupKey();
    pl.histograms();
    if (!perSample) pl.profiles();
    if (!perSample) pl.filterSpectrum();
    if (in.snapshots) pl.snapshots(*in.snapshots);
    if (in.sequence) pl.sequence(*in.sequence);
    if (in.closeup) pl.closeUp(*in.closeup);
    // Uncertain inputs: the order parameter's indices and scatter per group, its CDF, U_L per sample.
    const std::string op = r.input_sensitivity.empty() ? std::string() : r.input_sensitivity.front().output;
    for (std::size_t si = 0; si < r.input_sensitivity.size(); ++si)
      if (r.input_sensitivity[si].output == op) {
        pl.sobolBars(si);
        pl.inputScatter(si);
      }
    if (!op.empty()) pl.outputCdf(op);
    for (std::size_t qi = 0; qi < r.ul_under_inputs.size(); ++qi) pl.ulSamples(qi);
  }
  for (const auto& e : extras)
    for (const auto& c : e.charts) pl.rangeChart(c);

  ReportOutcome out;
  out.dir = dir.string();
  out.gnuplot = pl.gnuplot().available();
  json j = r.toJson();
  json plots = json::array();
  for (const auto& p : pl.figures()) {
    plots.push_back({{"file", p.file}, {"caption", p.caption}, {"made", p.made}, {"error", p.error}});
    p.made ? ++out.plots_made : ++out.plots_failed;
  }
  j["plots"] = plots;
  for (const auto& e : extras)
    if (!e.json_key.empty()) j[e.json_key] = e.json;
  j["plot_notes"] = notes;
  j["gnuplot"] = {{"available", pl.gnuplot().available()},
                  {"executable", pl.gnuplot().executable()},
                  {"terminal", pl.gnuplot().terminal()},
                  {"why_not", pl.gnuplot().why()}};
  writeText(dir / "report.json", j.dump(1) + "\n");
  writeTables(r, dir);  // the tables from the same walks as report.json

  const ReportDocument doc = reportDocument(r, pl.gnuplot(), pl.figures(), notes, extras);
  writeText(dir / "report.md", toMarkdown(doc));
  writeText(dir / "report.html", toHtml(doc));
  log << "analyze: report written to " << dir.string() << " (" << out.plots_made << " plots"
      << (out.plots_failed ? ", " + std::to_string(out.plots_failed) + " not produced" : std::string()) << ")\n";
  return out;
}

ReportOutcome writeReport(const StudyResult& r, const std::string& studyDir, std::ostream& log,
                          const std::vector<ReportExtra>& extras) {
  return writeReport(r, readFigureInputs(r, studyDir), studyDir, log, extras);
}

}  // namespace riser::analysis
