#include "analysis/ReportPlots.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "analysis/ReportFormat.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr double kHuge = 1e300;
}  // namespace

Plotter::Plotter(const StudyResult& r, const fs::path& dir)
    : r_(r), dir_(dir), data_(dir / "plot-data"), gp_(Gnuplot::locate()) {
  fs::create_directories(data_);
}

void Plotter::run(const std::string& name, const std::string& caption, const std::string& body) {
  Figure p{name + ".png", caption, false, ""};
  fs::path script = data_ / (name + ".gp");
  fs::path out = dir_ / p.file;
  std::error_code ec;
  fs::remove(out, ec);
  if (!gp_.available()) {
    p.error = gp_.why();
    figures_.push_back(p);
    return;
  }
  std::ostringstream s;
  s << "set terminal " << gp_.terminal() << " " << body.substr(0, body.find('\n')) << " noenhanced\n";
  s << "set output '" << out.string() << "'\n" << body.substr(body.find('\n') + 1) << "\nunset output\n";
  writeText(script, s.str());
  std::string err;
  fs::path logp = data_ / (name + ".log");
  fs::remove(logp, ec);
  if (!gp_.run(script.string(), logp.string(), &err)) p.error = err;
  else if (!fs::exists(out) || fs::file_size(out) == 0) p.error = "gnuplot wrote no image (see " + logp.string() + ")";
  else p.made = true;
  figures_.push_back(p);
}

std::string Plotter::ucBands(const GroupResult& g) const {
  std::ostringstream b;
  const char* fill[] = {"#cce0ff", "#ffe0cc"};
  const char* line[] = {"#1f4e9e", "#c0504d"};
  int obj = 1;
  for (std::size_t m = 0; m < g.uc.size() && m < 2; ++m) {
    const auto& c = g.uc[m];
    auto rg = c.range();
    // U_L located nowhere (too few runs a velocity for the sign tests): its interpolated median
    // crossing alone, thin and dashed, so the reader sees the point without a set.
    if (!rg && c.method == Estimator::Level && c.crossing && c.crossing->interpolated)
      b << "set arrow " << obj++ << " from " << num(*c.crossing->interpolated, 8) << ", graph 0 to "
        << num(*c.crossing->interpolated, 8) << ", graph 1 nohead lc rgb '" << line[m] << "' lw 1 dt 4\n";
    if (!rg) continue;
    // U_L's set filled, U_50's interval or bracket hatched over it, each with a border of its
    // colour: where they overlap both stay visible (an opaque second band hid the first).
    b << "set object " << obj++ << " rect from " << (std::isfinite(rg->lo) ? num(rg->lo, 8) : "graph 0") << (std::isfinite(rg->lo) ? ", graph 0" : "")
      << " to " << (std::isfinite(rg->hi) ? num(rg->hi, 8) : "graph 1") << ", graph 1 fc rgb '" << (m ? line[m] : fill[m])
      << "' fs " << (m ? "transparent pattern 4" : "solid 0.6") << " border lc rgb '" << line[m] << "' behind\n";
    if (c.estimate)
      b << "set arrow " << obj++ << " from " << num(*c.estimate, 8) << ", graph 0 to " << num(*c.estimate, 8)
        << ", graph 1 nohead lc rgb '" << line[m] << "' lw 2" << (m ? " dt 2" : "") << "\n";
  }
  return b.str();
}

std::string Plotter::ucLegend(const GroupResult& g) const {
  std::ostringstream b;
  const std::string conf = num(100 * r_.settings.confidence, 3) + "%";
  for (std::size_t m = 0; m < g.uc.size() && m < 2; ++m) {
    const auto& c = g.uc[m];
    if (!c.supported && c.method == Estimator::Level && c.crossing && c.crossing->interpolated) {
      b << ", NaN with lines lc rgb '#1f4e9e' lw 1 dt 4 title 'U_L interpolated (no set located: too few runs a velocity)'";
      continue;
    }
    if (!c.supported) continue;
    // The band's own swatch (filled for U_L, hatched for U_50), then its line.
    if (c.range())
      b << ", NaN with filledcurves y1=0 fc rgb '" << (m ? "#c0504d" : "#cce0ff") << "' fs "
        << (m ? "transparent pattern 4" : "solid 0.6") << " border lc rgb '" << (m ? "#c0504d" : "#1f4e9e")
        << "' title '" << (c.method == Estimator::Level ? "U_L" : "U_50")
        << (c.bracket_lo ? " bracket" : c.method == Estimator::Level ? " " + conf + " set" : " " + conf + " interval") << "'";
    if (c.estimate)
      b << ", NaN with lines lc rgb '" << (m ? "#c0504d" : "#1f4e9e") << "' lw 2" << (m ? " dt 2" : "") << " title '"
        << (c.method == Estimator::Level ? "U_L interpolated" : "U_50 estimate") << "'";
  }
  return b.str();
}

void Plotter::orderVsU(std::size_t gi, bool raw) {
  const auto& g = r_.groups[gi];
  const std::string tag = (raw ? "rms_vs_u" : "order_vs_u") + (r_.groups.size() > 1 ? "_g" + std::to_string(gi) : "");
  const std::string metric = raw ? "rms_relative" : r_.settings.unstable.metric;
  const std::string pointName(orderParameterMetric(metric).name);
  fs::path pts = data_ / (tag + "_points.dat"), dev = data_ / (tag + "_developed.dat"),
           und = data_ / (tag + "_undeveloped.dat");
  double ymin = kHuge, ymax = 0, umin = kHuge, umax = -kHuge;
  bool anyUndeveloped = false;
  {
    std::ofstream o(pts), q(dev), w(und);
    o << "# U mean t_lo t_hi n\n";
    q << "# U value floor(1/sqrt(N))\n";
    w << "# U value (not developed)\n";
    for (std::size_t pi : g.points) {
      const auto& p = r_.points[pi];
      for (const auto& m : p.metrics)
        if (m.name == pointName && m.s.n > 0) {
          double lo = m.s.t_ci ? m.s.t_ci->lo : m.s.mean, hi = m.s.t_ci ? m.s.t_ci->hi : m.s.mean;
          // A t-interval reaching 0 has no end on the log axis: its bar stops at a tenth of the mean
          // (the table gives the interval).
          lo = std::max(lo, 0.1 * m.s.mean);
          o << p.velocity << " " << m.s.mean << " " << lo << " " << hi << " " << m.s.n << "\n";
        }
      auto emit = [&](std::ostream& f, std::size_t i) {
        const auto& inc = r_.included[i];
        double v = orderParameter(inc.metrics, metric);
        double fl = inc.metrics.developed.particles_per_cell > 0 ? 1 / std::sqrt(inc.metrics.developed.particles_per_cell) : 0;
        f << inc.velocity << " " << v << " " << fl << "\n";
        if (v > 0) {
          ymin = std::min(ymin, v);
          ymax = std::max(ymax, v);
        }
        if (raw && fl > 0) ymin = std::min(ymin, fl);  // the floors the caption refers to stay in range
        umin = std::min(umin, inc.velocity);
        umax = std::max(umax, inc.velocity);
      };
      for (std::size_t i : p.members) emit(q, i);
      for (std::size_t i : p.undeveloped) {
        emit(w, i);
        anyUndeveloped = true;
      }
    }
  }
  if (!(ymax > 0)) return;
  const double thr = r_.settings.unstable.threshold;
  const std::string conf = num(100 * r_.settings.confidence, 3) + "%";
  std::ostringstream b;
  b << "size 1000,700\n";
  const double pad = 0.04 * std::max(umax - umin, 1.0);
  b << "set xrange [" << umin - pad << ":" << umax + pad << "]\n";
  const double ylo = std::max(ymin, 1e-3) / 1.6, yhi = ymax * 1.6;
  b << "set logscale y\nset yrange [" << ylo << ":" << yhi << "]\n" << logTics('y', ylo, yhi);
  // The level, labelled with its value where it is drawn (not only in the legend).
  if (!raw && metric == r_.settings.unstable.metric && thr > ylo && thr < yhi)
    b << "set label 'L = " << num(thr, 3) << "' at graph 0.01, first " << num(thr * 1.08, 8)
      << " left tc rgb '#c0504d' front\n";
  b << "set xlabel 'superficial gas velocity U [m/s]'\nset ylabel '" << metricLabel(metric)
    << " (log scale)' offset 0,0\nset xlabel offset 0,-0.3\nset grid\nset key outside bottom center horizontal maxrows 4 spacing 1.1\n";
  b << "set title \"" << (raw ? "Raw relative RMS of c and its sampling floor" : "Order parameter") << ", developed region ("
    << groupLabel(g.fixed) << ")\"\n";
  if (!raw) b << ucBands(g);
  b << "plot '" << dev.string() << "' using 1:2 with points pt 7 ps 0.6 lc rgb '#777777' title 'developed realizations'";
  if (anyUndeveloped)
    b << ", \\\n     '" << und.string() << "' using 1:2 with points pt 6 ps 0.8 lc rgb '#bbbbbb' title 'not developed (dense, unresolved)'";
  // The decision's own numbers (the t-intervals are in the report's tables): per velocity the median
  // of the counted runs, marked by the class the headline gave it, and the magnitude test's bounds
  // where that test was allowed. The raw plot keeps the mean and its t-interval.
  const auto& level = g.uc[kUcLevel];
  const bool decision = !raw && metric == r_.settings.unstable.metric && level.crossing && !level.crossing->points.empty();
  if (decision) {
    const fs::path cls[3] = {data_ / (tag + "_above.dat"), data_ / (tag + "_below.dat"), data_ / (tag + "_open.dat")};
    const fs::path mag = data_ / (tag + "_magnitude.dat");
    {
      std::ofstream o[3] = {std::ofstream(cls[0]), std::ofstream(cls[1]), std::ofstream(cls[2])};
      std::ofstream m(mag);
      for (const auto& lp : level.crossing->points) {
        if (lp.counted() == 0) continue;
        const int k = lp.cls == LevelClass::Above ? 0 : lp.cls == LevelClass::Below ? 1 : 2;
        o[k] << lp.u << " " << std::exp(lp.median_log) << "\n";
        if (lp.magnitude_allowed) m << lp.u << " " << std::exp(lp.mean) << " " << std::exp(lp.lower) << " " << std::exp(lp.upper) << "\n";
      }
    }
    const char* titles[3] = {"median of counted runs: above L", "median: below L", "median: not classed"};
    const int ptype[3] = {9, 11, 6};
    for (int k = 0; k < 3; ++k)
      if (fs::file_size(cls[k]) > 0)
        b << ", \\\n     '" << cls[k].string() << "' using 1:2 with points pt " << ptype[k] << " ps 1.4 lc rgb 'black' title '"
          << titles[k] << "'";
    if (fs::file_size(mag) > 0)
      b << ", \\\n     '" << mag.string() << "' using 1:2:3:4 with yerrorbars pt 1 ps 0.8 lc rgb '#1f4e9e' title "
           "'geometric mean, magnitude bounds'";
  } else {
    b << ", \\\n     '" << pts.string() << "' using 1:2:3:4 with yerrorbars pt 5 ps 1.1 lc rgb 'black' title 'mean, " << conf
      << " t-interval'";
  }
  if (raw) {
    b << ", \\\n     '" << dev.string() << "' using 1:3 with points pt 1 ps 0.8 lc rgb '#2a9d8f' title 'floor 1/sqrt(N) per realization'";
  } else {
    const auto& on = g.uc[kUcOnset];
    if (on.fit.value("ok", false)) {
      double a = on.fit["a"], bb = on.fit["b"], d = on.fit["d"], uc = on.fit["uc"], um = on.fit["u_mean"];
      b << ", \\\n     exp(" << num(a, 10) << " + " << num(bb, 10) << "*(x-" << num(um, 10) << ") + " << num(d, 10)
        << "*((" << num(uc, 10) << "-x)>0 ? (" << num(uc, 10) << "-x) : 0)) with lines lc rgb '#8a8a8a' lw 1 dt 4 title 'broken-stick fit (descriptive)'";
    }
    if (metric == r_.settings.unstable.metric)
      b << ", \\\n     " << num(thr, 8) << " with lines lw 1.5 dt 2 lc rgb '#c0504d' title 'level L = " << num(thr, 3) << " (unstable above)'";
    b << ucLegend(g);
  }
  run(tag,
      raw ? "Raw relative RMS of the solid fraction (the paper's Fig. 4 quantity) against U (" + groupLabel(g.fixed) +
                "), with each realization's Poisson floor 1/sqrt(N) of its mean simulated particles per cell: where the "
                "two meet, the RMS is sampling noise of the simulated particles."
          : metricLabel(metric) + " against U (" + groupLabel(g.fixed) + "): developed realizations (grey), not developed "
                "ones (open: dense ones count above L, unresolved ones are counted aside), per velocity the median of the "
                "counted runs marked by its headline class (up: above L, down: below, open: not classed) and, where the "
                "magnitude test applies, the geometric mean with its bounds (the Student-t intervals are in the tables), "
                "the level L, U_L with its sign-test set (a union of grid gaps; where no "
                "set is located, its interpolated median crossing alone, dashed) and U_50 with its interval or bracket "
                "where located, and the broken-stick fit of this design (descriptive).",
      b.str());
}

void Plotter::ucVsGroupKey() {
  if (r_.groups.size() < 2) return;
  std::string key;
  for (const auto& g : r_.groups) {
    if (g.fixed.size() != 1 || !g.fixed.begin()->is_number()) return;
    if (key.empty()) key = g.fixed.begin().key();
    else if (key != g.fixed.begin().key()) return;
  }
  fs::path pts = data_ / "uc_vs_group.dat";
  int rows = 0;
  double xmin = HUGE_VAL, xmax = -HUGE_VAL;
  {
    std::ofstream o(pts);
    for (std::size_t m = 0; m < 2; ++m)
      for (const auto& g : r_.groups) {
        if (m >= g.uc.size()) continue;
        auto rg = g.uc[m].range();
        if (!rg) continue;
        const double x = g.fixed.begin()->get<double>();
        xmin = std::min(xmin, x), xmax = std::max(xmax, x);
        const double lo = std::isfinite(rg->lo) ? rg->lo : NAN, hi = std::isfinite(rg->hi) ? rg->hi : NAN;
        const double mid = g.uc[m].estimate ? *g.uc[m].estimate : 0.5 * (lo + hi);
        o << m << " " << x << " " << mid << " " << lo << " " << hi << "\n";
        ++rows;
      }
  }
  if (rows == 0) return;
  std::ostringstream b;
  const bool logx = xmin > 0 && xmax > 4 * xmin;  // fluxes over a decade: equal ratios, equal steps
  b << "size 900,600\nset xlabel '" << keyLabel(key) << "' offset 0,-0.4\nset ylabel 'critical velocity [m/s]'\nset grid\n"
    << (logx ? "set logscale x\nset xrange [" + num(xmin / 1.4, 4) + ":" + num(xmax * 1.4, 4) + "]\n" +
                   logTics('x', xmin / 1.4, xmax * 1.4)
             : std::string("set offsets graph 0.06, graph 0.06, 0, 0\n"))
    << "set key outside bottom center horizontal spacing 1.3\nset offsets " << (logx ? "0, 0" : "graph 0.06, graph 0.06")
    << ", graph 0.06, graph 0.06\n"
       "set title 'critical velocity against " << keyLabel(key) << " (unstable below the curve)'\n";
  b << "plot '" << pts.string() << "' using ($1==0?$2:1/0):3:4:5 with yerrorlines pt 7 lw 2 lc rgb '#1f4e9c' "
       "title 'U_L, " << num(100 * r_.settings.confidence, 3) << " % set (point interpolated)', '' using ($1==1?$2*1.04:1/0):3:4:5 "
       "with yerrorbars pt 6 lc rgb '#c0504d' title 'logistic (interval, or bracket of the grid)'";
  run("uc_vs_group", "The critical velocity of each group against " + key + ": U_L with its set (line; the point "
                     "interpolated, or the set's middle where it is open) and the U_50 range (open circles, offset "
                     "right); methods that locate nothing are not drawn.",
      b.str());
}

void Plotter::unstableFraction(std::size_t gi) {
  const auto& g = r_.groups[gi];
  const std::string tag = r_.groups.size() > 1 ? "_g" + std::to_string(gi) : "";
  fs::path pts = data_ / ("unstable" + tag + ".dat");
  {
    std::ofstream o(pts);
    for (std::size_t pi : g.points)
      if (!r_.points[pi].members.empty()) o << r_.points[pi].velocity << " " << r_.points[pi].unstable_fraction << "\n";
  }
  const auto& l = g.uc[1];
  std::ostringstream b;
  b << "size 900,560\nset xlabel 'superficial gas velocity U [m/s]'\nset ylabel 'fraction of unstable realizations'\n"
       "set yrange [-0.05:1.05]\nset offsets graph 0.04, graph 0.04, 0, 0\nset grid\nset key outside bottom center horizontal\n";
  b << "set title \"P(unstable | U), unstable: " << metricLabel(r_.settings.unstable.metric) << " > "
    << num(r_.settings.unstable.threshold) << "\"\n";
  GroupResult only = g;
  only.uc = {CriticalVelocity{}, l};
  b << ucBands(only);
  b << "plot '" << pts.string() << "' using 1:2 with points pt 7 ps 1.3 lc rgb 'black' title 'observed fraction (developed)'";
  const bool fitted = l.supported && !l.bracket_lo && l.fit.value("ok", false);
  if (fitted) {
    double b1 = l.fit["b1"], u50 = l.fit["u50"];
    b << ", 1/(1+exp(-(" << num(b1, 10) << "*(x-" << num(u50, 10) << ")))) with lines lw 2 lc rgb '#c0504d' title 'Firth logistic fit'";
  }
  b << ucLegend(only);
  b << ", 0.5 with lines dt 3 lc rgb 'gray' notitle";
  // The caption says what is drawn: the fit only where it is one (not under separation, not when
  // no transition is supported).
  run("unstable_fraction" + tag,
      "Fraction of unstable realizations per grid point (" + groupLabel(g.fixed) + ")" +
          (fitted ? std::string(", the Firth logistic fit and its U_50 interval.")
                  : l.supported && l.bracket_lo ? std::string(", and U_50's bracket of the grid (the classes separate: no fit).")
                                                : std::string("; no logistic curve: " + (l.decision.empty() ? std::string("U_50 not located") : l.decision) + ".")),
      b.str());
}

void Plotter::histograms() {
  fs::path sz = data_ / "cluster_sizes.dat", ps = data_ / "cluster_positions.dat";
  std::vector<std::size_t> shown;
  for (std::size_t pi = 0; pi < r_.points.size(); ++pi)
    if (!r_.points[pi].members.empty()) shown.push_back(pi);
  if (shown.empty()) return;
  {
    std::ofstream o(sz), q(ps);
    for (std::size_t pi : shown) {
      const auto& p = r_.points[pi];
      o << "# " << valuesLabel(p.values) << "\n";
      for (int b = 0; b < kSizeBins; ++b)
        o << (1LL << b) * std::sqrt(2.0) << " " << p.size_mean[b] << " " << p.size_se[b] << "\n";
      o << "\n\n";
      q << "# " << valuesLabel(p.values) << "\n";
      for (int b = 0; b < kPositionBins; ++b)
        q << (b + 0.5) / kPositionBins << " " << p.position_mean[b] << " " << p.position_se[b] << "\n";
      q << "\n\n";
    }
  }
  auto plotList = [&](const fs::path& f) {
    std::ostringstream b;
    for (std::size_t k = 0; k < shown.size(); ++k)
      b << (k ? ", \\\n     " : "plot ") << "'" << f.string() << "' index " << k
        << " using 1:2:3 with yerrorlines lw 1.5 title \"" << valuesLabel(r_.points[shown[k]].values) << "\"";
    return b.str();
  };
  std::ostringstream b;
  b << "size 900,600\nset logscale x 2\nset xrange [1:" << std::exp2(kSizeBins) << "]\n"
    << logTics('x', 1, std::exp2(kSizeBins), true) << "set xlabel 'cluster size [cells] (bins [2^k, 2^{k+1}))'\n"
    << "set ylabel 'clusters per snapshot'\nset grid\nset key top right\n"
    << "set title 'Cluster size distribution, pooled over seeds (error bars: standard error over realizations)'\n"
    << plotList(sz);
  run("cluster_sizes", "Cluster size histograms per grid point, pooled over seeds: mean clusters per snapshot per size bin, "
                       "error bars one standard error over realizations.",
      b.str());
  std::ostringstream c;
  c << "size 900,600\nset xlabel 'cluster centroid y/W'\nset xrange [0:1]\nset ylabel 'clusters per snapshot'\nset grid\n"
    << "set title 'Cluster position across the channel, pooled over seeds'\n" << plotList(ps);
  run("cluster_positions", "Where clusters sit across the channel (centroid y/W) per grid point; walls at 0 and 1.", c.str());
}

void Plotter::rangeChart(const RangeChart& c) {
  if (c.rows.empty()) return;
  fs::path pts = data_ / (c.name + ".dat");
  {
    std::ofstream o(pts);
    for (const auto& row : c.rows) o << row.x << " " << row.mid << " " << row.lo << " " << row.hi << " " << row.label << "\n";
  }
  std::ostringstream b;
  b << "size 900,560\nset xlabel '" << c.xlabel << "'\nset ylabel '" << c.ylabel << "'\nset grid\n"
       "set key outside bottom center horizontal\nset offsets graph 0.04, graph 0.04, graph 0.04, graph 0.04\n";
  b << "set title '" << c.title << "'\n";
  b << "plot '" << pts.string() << "' using 1:2:3:4 with yerrorbars pt 7 lc rgb '#1f4e9c' title '" << c.series << "', "
    << "'' using 1:2:(sprintf('%d', $5)) with labels offset 1.2,0.8 notitle";
  run(c.name, c.caption, b.str());
}

}  // namespace riser::analysis
