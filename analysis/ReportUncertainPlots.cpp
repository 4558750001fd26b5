// The report's plots of a study over uncertain inputs (docs/ANALYSIS.md, "Uncertain inputs"): the
// Sobol' indices as bars with intervals, the output against each input with the seed spread, the
// output's CDF, and U_L per input sample.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "analysis/MetricRegistry.hpp"
#include "analysis/ReportFormat.hpp"
#include "analysis/ReportPlots.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A file-name tag from the group's values, e.g. "_5.5" for {U: 5.5}: the value as JSON writes it
// (the shortest form that reads back the same double, so distinct values give distinct names).
std::string groupTag(const json& fixed, std::size_t index) {
  if (fixed.is_object() && fixed.size() == 1 && fixed.begin()->is_number()) {
    std::string tag = "_";  // appended: GCC 12's -Wrestrict misfires on "_" + std::string&&
    tag += fixed.begin()->dump();
    return tag;
  }
  return "_g" + std::to_string(index);
}

// The value of output `name` ("unstable": the indicator) of one included realization.
double outputValue(const IncludedRealization& inc, const std::string& name) {
  return name == "unstable" ? (inc.unstable ? 1.0 : 0.0) : metricValue(inc.metrics, name);
}

// Whether point p belongs to the group `fixed` (its values other than the inputs equal fixed's).
bool inGroup(const PointResult& p, const json& fixed, const std::vector<std::string>& inputs) {
  if (!p.values.is_object()) return false;
  for (const auto& k : inputs)
    if (!p.values.contains(k)) return false;
  std::size_t others = 0;
  for (auto v = p.values.begin(); v != p.values.end(); ++v) {
    if (std::find(inputs.begin(), inputs.end(), v.key()) != inputs.end()) continue;
    ++others;
    if (!fixed.contains(v.key()) || fixed[v.key()] != v.value()) return false;
  }
  return others == fixed.size();
}

std::string estimateRow(double x, const Estimate& e) {
  std::ostringstream o;
  o << x << " " << e.value << " " << (e.ci ? e.ci->lo : e.value) << " " << (e.ci ? e.ci->hi : e.value) << "\n";
  return o.str();
}

}  // namespace

void Plotter::sobolBars(std::size_t si) {
  const auto& s = r_.input_sensitivity[si];
  if (!s.indices) return;
  const std::string tag = groupTag(s.fixed, si);
  fs::path first = data_ / ("sobol_first_" + s.output + tag + ".dat"),
           total = data_ / ("sobol_total_" + s.output + tag + ".dat"),
           seed = data_ / ("sobol_seed_" + s.output + tag + ".dat");
  {
    std::ofstream f(first), t(total), z(seed);
    for (std::size_t i = 0; i < s.inputs.size(); ++i) {
      f << estimateRow(i - 0.15, s.indices->first[i]);
      t << estimateRow(i + 0.15, s.indices->total[i]);
    }
    z << estimateRow(static_cast<double>(s.inputs.size()), s.indices->seed_share);
  }
  std::ostringstream b;
  // y autoscaled over the data and the lines at 0 and 1, so an estimate outside [0, 1] stays visible.
  b << "size 900,560\nset ylabel 'share of Var(Y) of one realization'\nset offsets 0, 0, 0.05, 0.05\nset grid ytics\n"
       "set key top left\nset xrange [-0.6:"
    << s.inputs.size() + 0.6 << "]\nset xtics (";
  for (std::size_t i = 0; i < s.inputs.size(); ++i) b << "'" << s.inputs[i] << "' " << i << ", ";
  b << "'seed' " << s.inputs.size() << ") rotate by -20\n";
  b << "set title \"Sobol' indices of " << s.output << " (" << groupLabel(s.fixed) << "), " << s.rows_used
    << " rows\"\n";
  b << "plot 0 with lines lc rgb 'gray' notitle, 1 with lines dt 3 lc rgb 'gray' notitle, '" << first.string()
    << "' using 1:2:3:4 with yerrorbars pt 7 ps 1.4 lc rgb '#1f77b4' title 'first-order S_i', '" << total.string()
    << "' using 1:2:3:4 with yerrorbars pt 5 ps 1.4 lc rgb '#c0504d' title 'total S_Ti', '" << seed.string()
    << "' using 1:2:3:4 with yerrorbars pt 9 ps 1.6 lc rgb 'black' title 'seed share'";
  run("sobol_" + s.output + tag,
      "Sobol' indices of " + s.output + " (" + groupLabel(s.fixed) + ") with their " +
          num(100 * r_.settings.confidence, 3) + " % bootstrap-t intervals, relative to the variance of one realization.",
      b.str());
}

void Plotter::inputScatter(std::size_t si) {
  const auto& s = r_.input_sensitivity[si];
  const std::size_t d = s.inputs.size();
  if (d == 0) return;
  const std::string tag = groupTag(s.fixed, si);
  fs::path dat = data_ / ("scatter_" + s.output + tag + ".dat");
  std::size_t rows = 0;
  {
    std::ofstream o(dat);
    for (const auto& p : r_.points) {
      if (p.members.empty() || !inGroup(p, s.fixed, s.inputs)) continue;
      std::vector<double> y;
      for (std::size_t i : p.members) y.push_back(outputValue(r_.included[i], s.output));
      double mean = 0;
      for (double v : y) mean += v / y.size();
      for (const auto& k : s.inputs) o << (p.values[k].is_number() ? p.values[k].get<double>() : std::nan("")) << " ";
      o << mean << " " << *std::min_element(y.begin(), y.end()) << " " << *std::max_element(y.begin(), y.end()) << "\n";
      ++rows;
    }
  }
  if (rows == 0) return;
  const std::size_t cols = d <= 3 ? d : 3, lines = (d + cols - 1) / cols;
  std::ostringstream b;
  b << "size " << 380 * cols << "," << 340 * lines << "\nset multiplot layout " << lines << "," << cols
    << " title \"" << s.output << " against each input (" << groupLabel(s.fixed)
    << "); bars: the seeds' range\"\nset grid\nunset key\nset xtics rotate by -30\n";
  for (std::size_t k = 0; k < d; ++k)
    b << "set xlabel '" << s.inputs[k] << "'\nset ylabel '" << s.output << "'\nplot '" << dat.string() << "' using "
      << k + 1 << ":" << d + 1 << ":" << d + 2 << ":" << d + 3 << " with yerrorbars pt 7 ps 0.8 lc rgb '#1f77b4'\n";
  b << "unset multiplot";
  run("scatter_" + s.output + tag,
      s.output + " against each uncertain input (" + groupLabel(s.fixed) +
          "): one point per input sample (the mean over its seeds), the bar spanning its seeds.",
      b.str());
}

void Plotter::outputCdf(const std::string& output) {
  std::vector<std::pair<fs::path, std::string>> curves;
  for (std::size_t si = 0; si < r_.input_sensitivity.size(); ++si) {
    const auto& s = r_.input_sensitivity[si];
    if (s.output != output || !s.distribution || s.distribution->sorted.empty()) continue;
    fs::path dat = data_ / ("cdf_" + output + groupTag(s.fixed, si) + ".dat");
    std::ofstream o(dat);
    const auto& v = s.distribution->sorted;
    for (std::size_t i = 0; i < v.size(); ++i) o << v[i] << " " << (i + 1.0) / v.size() << "\n";
    curves.push_back({dat, groupLabel(s.fixed)});
  }
  if (curves.empty()) return;
  std::ostringstream b;
  b << "size 900,560\nset xlabel '" << output << "'\nset ylabel 'cumulative share of realizations'\nset yrange [0:1.02]\n"
       "set grid\nset key bottom right\nset title \"" << output
    << " under the input distribution and the seeds (A and B runs of the design)\"\nplot ";
  for (std::size_t c = 0; c < curves.size(); ++c)
    b << (c ? ", " : "") << "'" << curves[c].first.string() << "' using 1:2 with steps lw 2 title '" << curves[c].second
      << "'";
  if (output == orderParameterMetric(r_.settings.unstable.metric).name)
    b << ", '+' using (" << num(r_.settings.unstable.threshold, 10) << "):($0/100.0) every ::0::100 with lines dt 2 "
      << "lc rgb 'gray' title 'level L'";
  run("cdf_" + output, "Empirical CDF of " + output + " over the input distribution and the seeds, one curve per group.",
      b.str());
}

void Plotter::ulSamples(std::size_t qi) {
  const auto& q = r_.ul_under_inputs[qi];
  std::vector<const UlSample*> closed;
  for (const auto& s : q.samples)
    if (s.interpolated) closed.push_back(&s);
  if (closed.empty()) return;
  std::sort(closed.begin(), closed.end(), [](auto* a, auto* b) { return *a->interpolated < *b->interpolated; });
  const std::string tag = r_.ul_under_inputs.size() > 1 ? "_g" + std::to_string(qi) : "";
  fs::path dat = data_ / ("ul_samples" + tag + ".dat");
  {
    std::ofstream o(dat);
    for (std::size_t i = 0; i < closed.size(); ++i)
      o << *closed[i]->interpolated << " " << (i + 1.0) / closed.size() << " " << closed[i]->lo << " " << closed[i]->hi
        << "\n";
  }
  std::ostringstream b;
  b << "size 900,560\nset xlabel 'U_L [m/s]'\nset ylabel 'cumulative share of input samples'\nset yrange [0:1.05]\n"
       "set grid\nset key bottom right\nset title \"U_L per input sample (" << groupLabel(q.fixed) << "): "
    << closed.size() << " of " << q.samples.size() << " samples with a closed set\"\n";
  if (std::isfinite(q.lo) && std::isfinite(q.hi))
    b << "set object 1 rect from " << q.lo << ", graph 0 to " << q.hi
      << ", graph 1 fc rgb '#dde8f5' fs solid 0.5 noborder behind\n";
  b << "plot '" << dat.string() << "' using 1:2:3:4 with xerrorbars pt 7 ps 0.9 lc rgb '#1f77b4' title "
       "'interpolated U_L, bar: the sample set at level "
    << num(100 * q.each_confidence, 4) << " %', '" << dat.string()
    << "' using 1:2 with steps lc rgb 'black' title 'empirical CDF of the interpolated U_L'";
  run("ul_samples" + tag,
      "U_L per input sample (" + groupLabel(q.fixed) + "): the interpolated crossing as an empirical CDF, each sample's "
          "set as a bar" +
          std::string(std::isfinite(q.lo) && std::isfinite(q.hi)
                          ? ", the shaded band the interval that holds every sample's U_L (inputs and estimation)."
                          : "; the interval that holds every sample's U_L is open on one side (" + rangeText(q.lo, q.hi) +
                                " m/s), so no band is drawn."),
      b.str());
}

}  // namespace riser::analysis
