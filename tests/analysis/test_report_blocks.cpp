// The report from data, with no realization file anywhere: a study's results built in memory go
// through the sections and both renderers (analysis/ReportSections.hpp, analysis/ReportDoc.hpp) and
// through writeReport with empty figure inputs. The reference is the report's own contract
// (docs/ANALYSIS.md, "The report"): the sections in their order, the per-point table by increasing
// U, the same text in markdown and HTML, a section a layer above adds placed before the plots.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/Report.hpp"
#include "analysis/ReportSections.hpp"
#include "analysis/MetricRegistry.hpp"
#include "analysis/Study.hpp"

namespace fs = std::filesystem;
using namespace riser::analysis;
using nlohmann::json;

namespace {

// A study of four velocities (listed out of order) x three seeds whose order parameter falls through
// the level 0.6 between 5.5 and 6 m/s; one realization not developed, one excluded.
StudyResult madeUpStudy() {
  StudyResult r;
  r.name = "blocks";
  r.program_version = "test";
  r.grid_keys = {r.settings.velocity_key};
  r.velocity_in_grid = true;
  const std::vector<double> us = {6.0, 5.0, 7.0, 5.5};
  const std::vector<double> level = {0.45, 1.4, 0.3, 0.8};
  GroupResult g;
  g.fixed = json::object();
  std::vector<double> u, y;
  std::vector<int> stratum;
  for (std::size_t k = 0; k < us.size(); ++k) {
    PointResult p;
    p.point_id = "p" + std::to_string(k);
    p.values = {{r.settings.velocity_key, us[k]}};
    p.velocity = us[k];
    p.planned = 3;
    p.size_mean.assign(kSizeBins, 0.0), p.size_se.assign(kSizeBins, 0.0);
    p.position_mean.assign(kPositionBins, 0.0), p.position_se.assign(kPositionBins, 0.0);
    std::vector<double> ys;
    for (int s = 0; s < 3; ++s) {
      IncludedRealization inc;
      inc.entry.id = "r" + std::to_string(k) + std::to_string(s);
      inc.entry.point_id = p.point_id;
      inc.entry.seed_index = s;
      inc.entry.values = p.values;
      inc.velocity = us[k];
      inc.metrics.rms_excess_rel = level[k] * (1.0 + 0.05 * (s - 1));
      if (k == 2 && s == 2)
        inc.developed.failures.push_back({DevelopedFailure::Accumulating, "accumulating: the domain kept 30 % of the solids"});
      inc.unstable = inc.metrics.rms_excess_rel > r.settings.unstable.threshold;
      (inc.developed ? p.members : p.undeveloped).push_back(r.included.size());
      if (inc.developed) {
        u.push_back(us[k]), y.push_back(inc.metrics.rms_excess_rel), stratum.push_back(static_cast<int>(k));
        ys.push_back(inc.metrics.rms_excess_rel);
      }
      r.included.push_back(inc);
    }
    p.representative = p.members.front();
    for (const auto& def : metricTable()) {
      const std::string name(def.name);
      MetricSummary m{name, {}};
      m.s.n = p.members.size();
      m.s.mean = name == "rms_excess_relative" ? (ys[0] + ys[1] + (ys.size() > 2 ? ys[2] : 0.0)) / ys.size() : 1.0;
      p.metrics.push_back(m);
    }
    g.points.push_back(r.points.size());
    r.points.push_back(p);
  }
  g.uc = criticalVelocities(u, y, stratum, r.settings, r.settings.unstable, 0);
  r.groups.push_back(g);
  ExcludedRealization ex;
  ex.entry.id = "bad";
  ex.entry.values = {{r.settings.velocity_key, 5.0}};
  ex.reason = "scene_hash differs from the index";
  r.excluded.push_back(ex);
  r.counts = {13, 13, 0, 0, 0, 1, 12, 0, 1};
  return r;
}

std::vector<std::string> headings(const ReportDocument& d) {
  std::vector<std::string> out;
  for (const auto& b : d.blocks)
    if (const auto* h = std::get_if<Heading>(&b)) out.push_back(h->text);
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(ReportBlocks, SectionsComeInTheReportsOrderWithAnAddedSectionBeforeThePlots) {
  ReportExtra extra;
  extra.blocks = {Heading{"Added section", 2}, Paragraph{"from a layer above", Paragraph::Style::Plain}};
  const ReportDocument d = reportDocument(madeUpStudy(), Gnuplot{}, {}, {}, {extra});
  const std::vector<std::string> want = {"Study report: blocks",
                                         "Critical superficial velocity",
                                         "Developed-state check",
                                         "Per grid point (developed realizations, mean over seeds)",
                                         "Cluster dynamics and velocities (developed realizations, mean over seeds)",
                                         "Added section",
                                         "Plots",
                                         "Excluded, failed and missing realizations",
                                         "How the numbers were obtained"};
  EXPECT_EQ(headings(d), want);
}

TEST(ReportBlocks, PerPointTableRunsByIncreasingVelocity) {
  const auto blocks = pointsSection(madeUpStudy());
  const TableBlock* t = nullptr;
  for (const auto& b : blocks)
    if (const auto* x = std::get_if<TableBlock>(&b); x && !t) t = x;
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->rows.size(), 4u);
  EXPECT_EQ(t->rows[0][0], "U=5");
  EXPECT_EQ(t->rows[1][0], "U=5.5");
  EXPECT_EQ(t->rows[2][0], "U=6");
  EXPECT_EQ(t->rows[3][0], "U=7");
  EXPECT_EQ(t->rows[3][1], "2 / 3 (1 not developed)");
}

TEST(ReportBlocks, MarkdownAndHtmlSayTheSameThings) {
  const ReportDocument d = reportDocument(madeUpStudy(), Gnuplot{}, {Figure{"a.png", "caption <a>", true, ""}}, {"a note"});
  const std::string md = toMarkdown(d), html = toHtml(d);
  std::size_t cells = 0;
  auto both = [&](const std::string& text) {
    EXPECT_NE(md.find(text), std::string::npos) << "markdown lacks: " << text;
    EXPECT_NE(html.find(htmlText(text)), std::string::npos) << "HTML lacks: " << text;
  };
  for (const auto& b : d.blocks) {
    if (const auto* h = std::get_if<Heading>(&b)) both(h->text);
    if (const auto* p = std::get_if<Paragraph>(&b)) both(p->text);
    if (const auto* f = std::get_if<Figure>(&b)) both(f->caption);
    if (const auto* l = std::get_if<BulletList>(&b))
      for (const auto& i : l->items) both(i);
    if (const auto* t = std::get_if<TableBlock>(&b))
      for (const auto& row : t->rows)
        for (const auto& c : row) both(c), ++cells;
  }
  EXPECT_GT(cells, 50u);
  // The U_L row names the set the made-up data give: above L at 5.5, below at 6.
  EXPECT_NE(md.find("| all points | U_L (level 0.6) |"), std::string::npos);
  EXPECT_NE(md.find("not developed: accumulating"), std::string::npos);
  EXPECT_NE(html.find("<figure><img src=\"a.png\""), std::string::npos);
  EXPECT_NE(md.find("Note: a note"), std::string::npos);
}

TEST(ReportBlocks, WriteReportNeedsNoRealizationFile) {
  const fs::path dir = fs::temp_directory_path() / ("riser_report_blocks_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  ::setenv("RISER_GNUPLOT", "", 1);  // plots off: the test is about the files, not gnuplot
  std::ostringstream log;
  ReportExtra extra;
  extra.json_key = "added";
  extra.json = {{"n", 3}};
  const ReportOutcome out = writeReport(madeUpStudy(), FigureInputs{}, dir.string(), log, {extra});
  EXPECT_FALSE(out.gnuplot);
  for (const char* f : {"report.md", "report.html", "report.json", "realizations.csv", "points.csv"})
    EXPECT_TRUE(fs::exists(dir / "report" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "runs"));
  const json j = json::parse(slurp(dir / "report" / "report.json"));
  EXPECT_EQ(j["added"]["n"], 3);
  // Every plot of the study's results is listed as not made, with why; with no frames read there
  // is no field plot at all.
  ASSERT_GT(j["plots"].size(), 0u);
  for (const auto& p : j["plots"]) {
    EXPECT_FALSE(p["made"].get<bool>());
    EXPECT_FALSE(p["error"].get<std::string>().empty());
    for (const char* field : {"snapshots.png", "sequence.png", "closeup.png"}) EXPECT_NE(p["file"], field);
  }
  EXPECT_EQ(j["realizations"].size(), 12u);
  const std::string md = slurp(dir / "report" / "report.md");
  EXPECT_NE(md.find("No plots: "), std::string::npos);
  EXPECT_EQ(md, toMarkdown(reportDocument(madeUpStudy(), Gnuplot::locate(), {}, {}, {extra})));
  fs::remove_all(dir);
}
