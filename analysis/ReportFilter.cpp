// The report's filter spectrum (docs/ANALYSIS.md, "Filter"): the order parameter against the box it
// is taken on, per point: a table of the relative excess RMS (and D) on boxes of 1, 2, 4 and 8 solver
// cells a side, and its plot, one curve per point.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "analysis/Filter.hpp"
#include "analysis/ReportFormat.hpp"
#include "analysis/ReportPlots.hpp"
#include "analysis/ReportSections.hpp"

namespace riser::analysis {

namespace fs = std::filesystem;

namespace {

// The points with a spectrum, by increasing velocity; none for a nested design (input samples).
std::vector<std::size_t> spectrumPoints(const StudyResult& r) {
  std::vector<std::size_t> idx;
  if (!r.ul_under_inputs.empty()) return idx;
  for (std::size_t i = 0; i < r.points.size(); ++i)
    if (!r.points[i].filter_spectrum.empty()) idx.push_back(i);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return r.points[a].velocity < r.points[b].velocity; });
  return idx;
}


}  // namespace

std::vector<Block> filterSpectrumSection(const StudyResult& r) {
  Blocks b;
  const auto idx = spectrumPoints(r);
  if (idx.empty()) return b.out;
  b.heading("Filter spectrum");
  b.para("The order parameter depends on the box it is taken on: the relative excess RMS of the solid fraction "
         "(and the dispersion index D) with the solid fraction averaged and the simulated-particle counts summed "
         "over boxes of k x k solver cells, k = 1, 2, 4, 8 where the grid is a whole number of them; mean over the "
         "developed seeds with the Student-t interval at " + num(100 * r.settings.confidence, 3) +
         " %. The headline order parameter is at the declared filter, " + boxText(r.settings.filter.width, r.settings.filter.height) +
         (r.groups.size() > 1 ? ". Plots: filter_spectrum_g*.png, one per group." : ". Plot: filter_spectrum.png."));
  // Columns: the box sizes any point has, by cells per side.
  std::set<int> ks;
  for (std::size_t pi : idx)
    for (const auto& ss : r.points[pi].filter_spectrum) ks.insert(ss.cells);
  std::vector<std::string> head = {"point", "runs"};
  for (int k : ks) head.push_back(std::to_string(k) + " x " + std::to_string(k) + " cells");
  std::vector<std::vector<std::string>> rows;
  for (std::size_t pi : idx) {
    const PointResult& p = r.points[pi];
    std::vector<std::string> row = {valuesLabel(p.values), std::to_string(p.members.size())};
    for (int k : ks) {
      std::string cell = "-";
      for (const auto& ss : p.filter_spectrum)
        if (ss.cells == k)
          cell = boxText(ss.width, ss.height) + ": " + meanCi(ss.excess_relative, 3) + " (D " + num(ss.dispersion_index.mean, 3) + ")";
      row.push_back(cell);
    }
    rows.push_back(row);
  }
  b.table(head, rows);
  return b.out;
}

void Plotter::filterSpectrum() {
  const auto all = spectrumPoints(r_);
  if (all.empty()) return;
  // One plot per group of the study (its points by velocity), as the profiles: the curves of one
  // plot differ in U only.
  std::vector<std::pair<std::string, std::vector<std::size_t>>> groups;
  if (r_.groups.size() <= 1) {
    groups.push_back({"", all});
  } else {
    for (const auto& g : r_.groups) {
      std::vector<std::size_t> idx;
      for (std::size_t pi : all)
        if (std::find(g.points.begin(), g.points.end(), pi) != g.points.end()) idx.push_back(pi);
      if (!idx.empty()) groups.push_back({groupLabel(g.fixed), idx});
    }
  }
  for (std::size_t gi = 0; gi < groups.size(); ++gi)
    filterSpectrumPlot(groups.size() > 1 ? "_g" + std::to_string(gi) : "", groups[gi].first, groups[gi].second);
}

void Plotter::filterSpectrumPlot(const std::string& tag, const std::string& group, const std::vector<std::size_t>& idx) {
  const fs::path dat = data_ / ("filter_spectrum" + tag + ".dat");
  {
    std::ofstream o(dat);
    for (std::size_t pi : idx) {
      o << "# " << valuesLabel(r_.points[pi].values) << "\n";
      for (const auto& ss : r_.points[pi].filter_spectrum) {
        const Summary& s = ss.excess_relative;
        const double lo = s.t_ci ? s.t_ci->lo : s.mean, hi = s.t_ci ? s.t_ci->hi : s.mean;
        o << ss.width * 1e3 << " " << num(s.mean, 6) << " " << num(lo, 6) << " " << num(hi, 6) << "\n";
      }
      o << "\n\n";
    }
  }
  // The boxes drawn, labelled by width x height at their widths (a log axis labels only its powers
  // otherwise), with room beside the first and the last.
  std::map<double, std::string> boxes;
  for (std::size_t pi : idx)
    for (const auto& ss : r_.points[pi].filter_spectrum) boxes.emplace(ss.width * 1e3, boxText(ss.width, ss.height));
  std::string tics;
  for (const auto& [w, text] : boxes) {  // appended piece by piece (GCC 12's -Wrestrict misfires on a + chain)
    if (!tics.empty()) tics += ", ";
    tics += '"';
    tics += text.substr(0, text.size() - 3);  // without " mm"
    tics += "\" ";
    tics += num(w, 6);
  }
  const double declared = r_.settings.filter.width * 1e3;
  std::ostringstream g;
  g << "size 900,560\n";
  if (!group.empty()) g << "set title \"" << group << "\"\n";
  g << "set grid\nset logscale x 2\nset xtics (" << tics << ")\nset key outside right top\n"
    << "set xrange [" << num(std::min(boxes.begin()->first, declared) / 1.4, 6) << ":"
    << num(std::max(boxes.rbegin()->first, declared) * 1.4, 6) << "]\n"
    << "set xlabel 'filter box, width x height [mm] (k x k solver cells)'\n"
    << "set ylabel 'relative excess RMS of c'\nset yrange [0:*]\n"
    << "set arrow from " << declared << ", graph 0 to " << declared << ", graph 1 nohead dt 2 lc rgb 'gray40'\n"
    << "set label 'declared filter' at " << declared << ", graph 0.97 offset 0.5,0 font ',9' tc rgb 'gray40'\n";
  for (std::size_t k = 0; k < idx.size(); ++k)
    g << (k ? ", \\\n     " : "plot ") << "'" << dat.string() << "' index " << k
      << " using 1:2:3:4 with yerrorlines lw 1.2 pt 7 ps 0.6 title \"" << valuesLabel(r_.points[idx[k]].values) << "\"";
  run("filter_spectrum" + tag,
      "Filter spectrum" + (group.empty() ? std::string() : " (" + group + ")") + ": the relative excess RMS of the solid fraction against the width of the box it is taken on "
      "(k x k solver cells, k = 1, 2, 4, 8 where the grid allows), one curve per point, mean over the developed "
      "seeds, bars the t-interval; the dashed line marks the declared filter's width.",
      g.str());
}

}  // namespace riser::analysis
