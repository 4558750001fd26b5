#include "analysis/Report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/Gnuplot.hpp"
#include "analysis/Tables.hpp"
#include "core/io/H5.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string num(double v, int sig = 4) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", sig, v);
  return b;
}
std::string ci(const std::optional<Interval>& i) {
  return i ? "[" + num(i->lo) + ", " + num(i->hi) + "]" : "n/a";
}
std::string ciUc(const CriticalVelocity& c) {
  if (!c.supported) return "n/a";
  if (c.bracket_lo && c.bracket_hi) return "bracket [" + num(*c.bracket_lo) + ", " + num(*c.bracket_hi) + "]";
  return "[" + (c.ci_lo ? num(*c.ci_lo) : std::string("below range")) + ", " +
         (c.ci_hi ? num(*c.ci_hi) : std::string("above range")) + "]";
}
constexpr double kHuge = 1e300;

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}
std::string valuesLabel(const json& v) {
  std::string s;
  for (auto it = v.begin(); it != v.end(); ++it) {
    std::string k = it.key();
    auto p = k.rfind('.');
    std::string shortKey = p == std::string::npos ? k : k.substr(p + 1);
    if (shortKey == "superficial_velocity") shortKey = "U";
    s += (s.empty() ? "" : ", ") + shortKey + "=" + (it->is_number() ? num(it->get<double>()) : it->dump());
  }
  return s.empty() ? "(single point)" : s;
}

std::string groupLabel(const json& v) { return v.empty() ? "all points" : valuesLabel(v); }

void writeText(const fs::path& p, const std::string& text) {
  fs::path tmp = p;
  tmp += ".tmp";
  {
    std::ofstream o(tmp);
    if (!o) throw IoError(p.string() + ": cannot write");
    o << text;
    if (!o) throw IoError(p.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) throw IoError(p.string() + ": cannot rename: " + ec.message());
}

struct Plot {
  std::string file, caption;
  bool made = false;
  std::string error;
};

//! A [z, y] frame as a gnuplot matrix file (one row per z, one column per y).
void writeMatrix(const fs::path& p, const std::vector<double>& frame, int nz, int ny) {
  std::ofstream o(p);
  for (int iz = 0; iz < nz; ++iz) {
    for (int iy = 0; iy < ny; ++iy) o << (iy ? " " : "") << frame[iz * ny + iy];
    o << "\n";
  }
}

double upperColour(const std::vector<std::vector<double>>& frames) {
  std::vector<double> all;
  for (const auto& f : frames) all.insert(all.end(), f.begin(), f.end());
  if (all.empty()) return 1.0;
  double q = quantile(all, 0.995);
  return q > 0 ? q : 1e-6;
}

class Plotter {
 public:
  Plotter(const StudyResult& r, const std::string& studyDir, const fs::path& dir)
      : r_(r), studyDir_(studyDir), dir_(dir), data_(dir / "plot-data"), gp_(Gnuplot::locate()) {
    fs::create_directories(data_);
  }
  const Gnuplot& gnuplot() const { return gp_; }
  std::vector<Plot> plots;

  void run(const std::string& name, const std::string& caption, const std::string& body) {
    Plot p{name + ".png", caption, false, ""};
    fs::path script = data_ / (name + ".gp");
    fs::path out = dir_ / p.file;
    std::error_code ec;
    fs::remove(out, ec);
    if (!gp_.available()) {
      p.error = gp_.why();
      plots.push_back(p);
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
    plots.push_back(p);
  }

  //! The U_L set and the U_50 range as bands, their points as lines, for a plot over U.
  std::string ucBands(const GroupResult& g) {
    std::ostringstream b;
    const char* fill[] = {"#cce0ff", "#ffe0cc"};
    const char* line[] = {"#1f4e9e", "#c0504d"};
    int obj = 1;
    for (std::size_t m = 0; m < g.uc.size() && m < 2; ++m) {
      const auto& c = g.uc[m];
      auto rg = c.range();
      if (!rg) continue;
      b << "set object " << obj++ << " rect from " << (std::isfinite(rg->lo) ? num(rg->lo, 8) : "graph 0") << (std::isfinite(rg->lo) ? ", graph 0" : "")
        << " to " << (std::isfinite(rg->hi) ? num(rg->hi, 8) : "graph 1") << ", graph 1 fc rgb '" << fill[m]
        << "' fs solid " << (m ? 0.4 : 0.6) << " noborder behind\n";
      if (c.estimate)
        b << "set arrow " << obj++ << " from " << num(*c.estimate, 8) << ", graph 0 to " << num(*c.estimate, 8)
          << ", graph 1 nohead lc rgb '" << line[m] << "' lw 2" << (m ? " dt 2" : "") << "\n";
    }
    return b.str();
  }

  std::string ucLegend(const GroupResult& g) {
    std::ostringstream b;
    const std::string conf = num(100 * r_.settings.confidence, 3) + "%";
    for (std::size_t m = 0; m < g.uc.size() && m < 2; ++m) {
      const auto& c = g.uc[m];
      if (!c.supported) continue;
      b << ", NaN with lines lc rgb '" << (m ? "#c0504d" : "#1f4e9e") << "' lw 2" << (m ? " dt 2" : "") << " title '"
        << (c.method == UcMethod::Level ? "U_L" : "U_50") << (c.bracket_lo ? " (band: bracket)"
                                                     : c.method == UcMethod::Level ? " (band: " + conf + " set, line: interpolated)"
                                                                           : " (band: " + conf + " " + c.ci_method + " interval)")
        << "'";
    }
    return b.str();
  }

  //! The order parameter (and the raw relative RMS with its sampling floor) against U.
  void orderVsU(std::size_t gi, bool raw) {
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
    b << "size 960,640\n";
    const double pad = 0.04 * std::max(umax - umin, 1.0);
    b << "set xrange [" << umin - pad << ":" << umax + pad << "]\n";
    b << "set logscale y\nset yrange [" << std::max(ymin, 1e-3) / 1.6 << ":" << ymax * 1.6 << "]\n";
    b << "set xlabel 'superficial gas velocity U [m/s]'\nset ylabel '" << metricLabel(metric)
      << " (log scale)'\nset grid\nset key outside bottom center horizontal maxrows 3\n";
    b << "set title \"" << (raw ? "Raw relative RMS of c and its sampling floor" : "Order parameter") << ", developed region ("
      << groupLabel(g.fixed) << ")\"\n";
    if (!raw) b << ucBands(g);
    b << "plot '" << dev.string() << "' using 1:2 with points pt 7 ps 0.6 lc rgb '#777777' title 'developed realizations'";
    if (anyUndeveloped)
      b << ", \\\n     '" << und.string() << "' using 1:2 with points pt 6 ps 0.8 lc rgb '#bbbbbb' title 'not developed (not used)'";
    b << ", \\\n     '" << pts.string() << "' using 1:2:3:4 with yerrorbars pt 5 ps 1.1 lc rgb 'black' title 'mean, " << conf
      << " t-interval'";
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
        b << ", \\\n     " << num(thr, 8) << " with lines dt 3 lc rgb '#c0504d' title 'level L = " << num(thr, 3) << " (unstable above)'";
      b << ucLegend(g);
    }
    run(tag,
        raw ? "Raw relative RMS of the solid fraction (the paper's Fig. 4 quantity) against U (" + groupLabel(g.fixed) +
                  "), with each realization's Poisson floor 1/sqrt(N) of its mean simulated particles per cell: where the "
                  "two meet, the RMS is sampling noise of the simulated particles."
            : metricLabel(metric) + " against U (" + groupLabel(g.fixed) + "): developed realizations (grey), not developed "
                  "ones (open, not used), means with " + conf + " Student-t intervals, the level L, U_L with its set (a "
                  "union of grid gaps) and U_50 with its interval or bracket where located, and the broken-stick fit "
                  "of this design (descriptive).",
        b.str());
  }

  //! U_L and U_50 of each group against the one numeric key that tells the groups apart (a flow-regime map,
  //! e.g. against inlet.solids_mass_flux), with the intervals or brackets; nothing otherwise.
  void ucVsGroupKey() {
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
    b << "size 900,560\nset xlabel '" << key << "'\nset ylabel 'critical velocity [m/s]'\nset grid\n"
      << (logx ? "set logscale x\nset xrange [" + num(xmin / 1.4, 4) + ":" + num(xmax * 1.4, 4) + "]\n"
               : std::string("set offsets graph 0.06, graph 0.06, 0, 0\n"))
      << "set key outside bottom center horizontal\nset offsets " << (logx ? "0, 0" : "graph 0.06, graph 0.06")
      << ", graph 0.06, graph 0.06\n"
         "set title 'critical velocity against " << key << " (unstable below the curve)'\n";
    b << "plot '" << pts.string() << "' using ($1==0?$2:1/0):3:4:5 with yerrorlines pt 7 lw 2 lc rgb '#1f4e9c' "
         "title 'U_L, " << num(100 * r_.settings.confidence, 3) << " % set (point interpolated)', '' using ($1==1?$2*1.04:1/0):3:4:5 "
         "with yerrorbars pt 6 lc rgb '#c0504d' title 'logistic (interval, or bracket of the grid)'";
    run("uc_vs_group", "The critical velocity of each group against " + key + ": U_L with its set (line; the point "
                       "interpolated, or the set's middle where it is open) and the U_50 range (open circles, offset "
                       "right); methods that locate nothing are not drawn.",
        b.str());
  }

  //! An adaptive design's range (U_L set or U_50 range) after each batch against the core-hours spent (design.json).
  void designHistory(const json& design) {
    if (!design.is_object() || !design.contains("batches")) return;
    const double lo0 = design["settings"].value("u_lo", 0.0), hi0 = design["settings"].value("u_hi", 0.0);
    fs::path pts = data_ / "design_history.dat";
    int rows = 0;
    {
      std::ofstream o(pts);
      for (const auto& b : design["batches"]) {
        if (!b.contains("after") || !b["after"]["uc"].is_object() || b["after"]["uc"]["range"].is_null()) continue;
        const auto& rg = b["after"]["uc"]["range"];
        double lo = rg[0].is_null() ? lo0 : rg[0].get<double>(), hi = rg[1].is_null() ? hi0 : rg[1].get<double>();
        double mid = b["after"]["uc"]["estimate"].is_null() ? 0.5 * (lo + hi) : b["after"]["uc"]["estimate"].get<double>();
        o << b["after"].value("core_hours", 0.0) << " " << mid << " " << lo << " " << hi << " " << b["index"] << "\n";
        ++rows;
      }
    }
    if (rows == 0) return;
    std::ostringstream b;
    b << "size 900,560\nset xlabel 'core-hours spent'\nset ylabel 'critical velocity range [m/s]'\nset grid\n"
         "set key outside bottom center horizontal\nset offsets graph 0.04, graph 0.04, graph 0.04, graph 0.04\n";
    b << "set title 'adaptive design: the " << design["settings"].value("estimator", std::string("level"))
      << " range after each batch (open sides drawn at the edge of u_range)'\n";
    b << "plot '" << pts.string() << "' using 1:2:3:4 with yerrorbars pt 7 lc rgb '#1f4e9c' title 'range after the batch', "
      << "'' using 1:2:(sprintf('%d', $5)) with labels offset 1.2,0.8 notitle";
    run("design_history", "The adaptive design's range (U_L set, or U_50 interval or bracket) after each batch against the core-hours "
                          "spent; labels are batch numbers.",
        b.str());
  }

  void unstableFraction(std::size_t gi) {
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
    b << "set title \"P(unstable | U), unstable: " << r_.settings.unstable.metric << " > " << num(r_.settings.unstable.threshold)
      << "\"\n";
    GroupResult only = g;
    only.uc = {CriticalVelocity{}, l};
    b << ucBands(only);
    b << "plot '" << pts.string() << "' using 1:2 with points pt 7 ps 1.3 lc rgb 'black' title 'observed fraction (developed)'";
    if (l.supported && !l.bracket_lo && l.fit.value("ok", false)) {
      double b1 = l.fit["b1"], u50 = l.fit["u50"];
      b << ", 1/(1+exp(-(" << num(b1, 10) << "*(x-" << num(u50, 10) << ")))) with lines lw 2 lc rgb '#c0504d' title 'Firth logistic fit'";
    }
    b << ucLegend(only);
    b << ", 0.5 with lines dt 3 lc rgb 'gray' notitle";
    run("unstable_fraction" + tag, "Fraction of unstable realizations per grid point and the logistic fit (" +
                                       groupLabel(g.fixed) + ").",
        b.str());
  }

  void histograms() {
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
    b << "size 900,600\nset logscale x 2\nset xlabel 'cluster size [cells] (bins [2^k, 2^{k+1}))'\n"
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

  //! Reads frames of one realization; empty on failure (the caller notes it).
  std::vector<std::vector<double>> frames(const IncludedRealization& inc, const std::vector<std::size_t>& which,
                                          std::vector<double>* times, std::string* err) {
    std::vector<std::vector<double>> out;
    try {
      h5::File f = h5::File::openRead((fs::path(studyDir_) / inc.entry.path).string());
      auto t = f.readDoubles("/fields/time");
      for (std::size_t k : which) {
        out.push_back(f.readFrame("/fields/solid_fraction", k));
        if (times) times->push_back(t.at(k));
      }
    } catch (const std::exception& e) {
      *err = e.what();
      out.clear();
    }
    return out;
  }

  std::vector<std::size_t> developedFrameIndices(const IncludedRealization& inc, std::string* err) {
    std::vector<std::size_t> idx;
    try {
      h5::File f = h5::File::openRead((fs::path(studyDir_) / inc.entry.path).string());
      auto t = f.readDoubles("/fields/time");
      for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] + 1e-12 >= r_.settings.developed.t_discard) idx.push_back(k);
    } catch (const std::exception& e) {
      *err = e.what();
    }
    return idx;
  }

  std::string panels(const std::vector<std::vector<double>>& fr, const std::vector<std::string>& titles,
                     const RealizationMetrics& m, const std::string& prefix, const std::string& title) {
    double cmax = upperColour(fr);
    const int n = static_cast<int>(fr.size());
    // Fixed pixel budget per panel plus room for the z axis on the left and the colour bar and its
    // label on the right, so neither titles nor labels are clipped at any panel count.
    const int panelPx = 120, leftPx = 90, rightPx = 150, width = leftPx + panelPx * n + rightPx;
    const double l = static_cast<double>(leftPx) / width, rgt = 1.0 - static_cast<double>(rightPx) / width;
    std::ostringstream b;
    b << "size " << width << ",940\n";
    b << "set multiplot layout 1," << n << " title \"" << title << "\" font ',11' margins " << num(l, 4) << ","
      << num(rgt, 4) << ",0.08,0.88 spacing " << num(8.0 / width, 3) << ",0\n";
    b << "set palette defined (0 'white', 0.25 '#a0c4ff', 0.6 '#1f4e9e', 1 'black')\nset cbrange [0:" << num(cmax, 6) << "]\n";
    // x tics at W/4 and 3W/4: tics at the edges of adjacent panels would run together.
    b << "set xrange [0:" << num(m.width * 1000, 6) << "]\nset yrange [0:" << num(m.height, 6) << "]\nset xtics "
      << num(m.width * 1000 / 4, 3) << "," << num(m.width * 1000 / 2, 3)
      << " font ',8'\nset ytics font ',8'\nunset colorbox\nset xlabel 'y [mm]' font ',8'\n";
    // The developed region, dashed.
    const auto& d = r_.settings.developed;
    if (d.given) {
      b << "set arrow 101 from 0," << num(d.z_min, 6) << " to " << num(m.width * 1000, 6) << "," << num(d.z_min, 6)
        << " nohead front dt 2 lw 1.5 lc rgb '#e76f51'\n";
      if (std::isfinite(d.z_max) && d.z_max < m.height)
        b << "set arrow 102 from 0," << num(d.z_max, 6) << " to " << num(m.width * 1000, 6) << "," << num(d.z_max, 6)
          << " nohead front dt 2 lw 1.5 lc rgb '#e76f51'\n";
    }
    const double dy = m.width * 1000 / m.ny, dz = m.height / m.nz;
    for (int k = 0; k < n; ++k) {
      fs::path f = data_ / (prefix + std::to_string(k) + ".dat");
      writeMatrix(f, fr[k], m.nz, m.ny);
      if (k == n - 1)
        b << "set colorbox user origin screen " << num(rgt + 30.0 / width, 4) << ", screen 0.3 size screen "
          << num(22.0 / width, 4) << ", screen 0.4\nset cblabel 'solid fraction c' font ',9'\nset cbtics font ',8'\n";
      b << "set title \"" << titles[k] << "\" font ',8'\n";
      if (k == 0) b << "set ylabel 'z [m]' font ',9' offset 1,0\n";
      else b << "unset ylabel\nset format y ''\n";
      b << "plot '" << f.string() << "' matrix using (($1+0.5)*" << num(dy, 8) << "):(($2+0.5)*" << num(dz, 8)
        << "):3 with image notitle\n";
    }
    b << "unset multiplot";
    return b.str();
  }

  std::vector<std::string> notes;

  void snapshots() {
    // One realization per grid point (lowest seed index), its last developed snapshot, by velocity.
    std::vector<std::size_t> order;
    for (std::size_t pi = 0; pi < r_.points.size(); ++pi)
      if (r_.points[pi].representative) order.push_back(pi);
    if (order.empty()) return;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return r_.points[a].velocity > r_.points[b].velocity;
    });
    std::vector<std::vector<double>> fr;
    std::vector<std::string> titles;
    const RealizationMetrics* geom = nullptr;
    for (std::size_t pi : order) {
      const auto& inc = r_.included[*r_.points[pi].representative];
      if (geom && (inc.metrics.ny != geom->ny || inc.metrics.nz != geom->nz || inc.metrics.width != geom->width ||
                   inc.metrics.height != geom->height)) {
        notes.push_back("snapshots: point " + valuesLabel(r_.points[pi].values) + " has a different grid; not shown");
        continue;
      }
      std::string err;
      std::vector<double> t;
      auto f = frames(inc, {static_cast<std::size_t>(inc.metrics.frames_total - 1)}, &t, &err);
      if (f.empty()) {
        notes.push_back("snapshots: cannot read " + inc.entry.path + ": " + err);
        continue;
      }
      geom = &inc.metrics;
      fr.push_back(f[0]);
      titles.push_back(valuesLabel(r_.points[pi].values) + "\\nt=" + num(t[0], 3) + " s" +
                       (inc.developed ? "" : "\\n(not developed)"));
    }
    if (fr.empty()) return;
    run("snapshots",
        "Solid fraction of one realization per grid point (lowest seed index) at its last snapshot, channel side by side "
        "with the vertical scale compressed, as in the paper's Fig. 2.",
        panels(fr, titles, *geom, "snap_", "Solid fraction, one realization per grid point (dashed: developed region)"));
  }

  //! Fig. 5 style close-up, vertical scale not compressed: the largest V-shaped cluster among the
  //! points' representatives, its solid fraction with the gas velocity as arrows (and the particles'
  //! mean axial velocity as thin vertical arrows: the fields hold only its z component).
  void closeUp() {
    struct Best {
      double solids = 0;
      std::size_t inc = 0, frame = 0;
      Cluster c;
    } best;
    bool found = false;
    for (const auto& p : r_.points) {
      if (!p.representative) continue;
      const auto& inc = r_.included[*p.representative];
      if (inc.metrics.clusters.v_shaped == 0) continue;
      std::string err;
      auto idx = developedFrameIndices(inc, &err);
      auto fr = frames(inc, idx, nullptr, &err);
      FieldGrid g{inc.metrics.ny, inc.metrics.nz, inc.metrics.width, inc.metrics.height};
      for (std::size_t k = 0; k < fr.size(); ++k)
        for (const auto& c : findClusters(fr[k], g, inc.metrics.row_begin, inc.metrics.row_end,
                                          inc.metrics.clusters.threshold, r_.settings.cluster))
          if (c.kind == ClusterKind::VShaped && c.solids > best.solids) {
            best = {c.solids, *p.representative, idx[k], c};
            found = true;
          }
    }
    if (!found) {
      notes.push_back("close-up: no V-shaped cluster in the points' representative realizations");
      return;
    }
    const auto& inc = r_.included[best.inc];
    const auto& m = inc.metrics;
    std::vector<double> c, uy, uz, vy, vz, t;
    try {
      h5::File f = h5::File::openRead((fs::path(studyDir_) / inc.entry.path).string());
      c = f.readFrame("/fields/solid_fraction", best.frame);
      uy = f.readFrame("/fields/gas_velocity_y", best.frame);
      uz = f.readFrame("/fields/gas_velocity_z", best.frame);
      vz = f.readFrame("/fields/particle_velocity_z", best.frame);
      // Files written before the cross-stream particle velocity was recorded lack it (docs/OUTPUT.md); then only
      // the axial component is drawn.
      if (f.exists("/fields/particle_velocity_y")) vy = f.readFrame("/fields/particle_velocity_y", best.frame);
      t = f.readDoubles("/fields/time");
    } catch (const std::exception& e) {
      notes.push_back(std::string("close-up: cannot read the velocity fields: ") + e.what());
      return;
    }
    const double dy = m.width / m.ny, dz = m.height / m.nz;
    // The channel's whole width and twice that in height around the cluster's centroid, unscaled.
    double y0 = 0, y1 = m.width;
    double z0 = std::max(0.0, best.c.z_centroid - m.width), z1 = std::min(m.height, z0 + 2 * m.width);
    z0 = std::max(0.0, z1 - 2 * m.width);
    fs::path img = data_ / "closeup_c.dat", gas = data_ / "closeup_gas.dat", part = data_ / "closeup_particles.dat";
    double umax = 0;
    {
      std::ofstream o(img), q(gas), w(part);
      for (int iz = 0; iz < m.nz; ++iz)
        for (int iy = 0; iy < m.ny; ++iy) {
          double y = (iy + 0.5) * dy, z = (iz + 0.5) * dz;
          if (y < y0 || y > y1 || z < z0 || z > z1) continue;
          std::size_t k = static_cast<std::size_t>(iz) * m.ny + iy;
          o << y * 1000 << " " << z * 1000 << " " << c[k] << "\n";
          umax = std::max(umax, std::hypot(uy[k], uz[k]));
        }
      // Arrows: one per cell, length scaled so the fastest gas arrow spans one cell height.
      const double scale = umax > 0 ? dz * 1000 / umax : 0;
      for (int iz = 0; iz < m.nz; ++iz)
        for (int iy = 0; iy < m.ny; ++iy) {
          double y = (iy + 0.5) * dy, z = (iz + 0.5) * dz;
          if (y < y0 || y > y1 || z < z0 || z > z1) continue;
          std::size_t k = static_cast<std::size_t>(iz) * m.ny + iy;
          q << y * 1000 << " " << z * 1000 << " " << uy[k] * scale << " " << uz[k] * scale << "\n";
          w << y * 1000 + 0.3 * dy * 1000 << " " << z * 1000 << " " << (vy.empty() ? 0.0 : vy[k] * scale) << " "
            << vz[k] * scale << "\n";
        }
    }
    std::ostringstream b;
    b << "size 700,980\nset size ratio -1\nset xtics " << num(m.width * 1000 / 4, 3) << "\nset xrange [" << y0 * 1000 << ":" << y1 * 1000 << "]\nset yrange ["
      << z0 * 1000 << ":" << z1 * 1000 << "]\n";
    b << "set xlabel 'y [mm]'\nset ylabel 'z [mm]'\nset cblabel 'solid fraction c'\n"
      << "set palette defined (0 'white', 0.25 '#a0c4ff', 0.6 '#1f4e9e', 1 'black')\n"
      << "set key outside bottom center horizontal\n";
    b << "set title \"V-shaped cluster, " << valuesLabel(inc.entry.values) << ", t=" << num(t.at(best.frame), 4)
      << " s\\nunscaled; longest gas arrow " << num(umax, 3) << " m/s\" font ',10'\n";
    b << "plot '" << img.string() << "' using 1:2:3 with image notitle, \\\n     '" << gas.string()
      << "' using 1:2:3:4 with vectors head filled size graph 0.012,20 lc rgb '#e76f51' lw 1.3 title 'gas velocity', \\\n     '"
      << part.string() << "' using 1:2:3:4 with vectors " << (vy.empty() ? "nohead" : "head size graph 0.008,20")
      << " lc rgb '#2a9d8f' lw 1 title '" << (vy.empty() ? "particles: mean axial velocity" : "particle velocity (cell mean)")
      << "'";
    run("closeup",
        "Close-up of the largest V-shaped cluster (realization " + inc.entry.id + ", " + valuesLabel(inc.entry.values) +
            "), as in the paper's Fig. 5 close-up: solid fraction, gas velocity arrows and the particles' mean " +
            (vy.empty() ? std::string("axial velocity (this file has no cross-stream particle velocity)")
                        : std::string("velocity per cell")) +
            " (thin, offset right; same scale), vertical scale not compressed.",
        b.str());
  }

  void sequence() {
    // The most unstable point (largest mean order parameter): its representative's last snapshots.
    std::optional<std::size_t> best;
    double bestRms = -1;
    for (std::size_t pi = 0; pi < r_.points.size(); ++pi) {
      if (!r_.points[pi].representative) continue;
      double v = r_.points[pi].metrics[0].s.mean;
      if (v > bestRms) {
        bestRms = v;
        best = pi;
      }
    }
    if (!best) return;
    const auto& inc = r_.included[*r_.points[*best].representative];
    std::string err;
    auto idx = developedFrameIndices(inc, &err);
    if (idx.empty()) {
      notes.push_back("sequence: cannot read " + inc.entry.path + ": " + err);
      return;
    }
    // Backward from the last developed snapshot, frames at least sequence_interval apart, so that
    // growth, coalescence and clusters sliding down a wall have time to show.
    std::vector<double> allT;
    try {
      allT = h5::File::openRead((fs::path(studyDir_) / inc.entry.path).string()).readDoubles("/fields/time");
    } catch (const std::exception& e) {
      notes.push_back(std::string("sequence: cannot read the times: ") + e.what());
      return;
    }
    std::vector<std::size_t> which;
    for (auto it = idx.rbegin(); it != idx.rend() && which.size() < static_cast<std::size_t>(r_.settings.sequence_frames);
         ++it)
      if (which.empty() || allT.at(which.back()) - allT.at(*it) >= r_.settings.sequence_interval - 1e-9) which.push_back(*it);
    std::reverse(which.begin(), which.end());
    const std::size_t n = which.size();
    std::vector<double> t;
    auto fr = frames(inc, which, &t, &err);
    if (fr.empty()) {
      notes.push_back("sequence: cannot read " + inc.entry.path + ": " + err);
      return;
    }
    std::vector<std::string> titles;
    for (double v : t) titles.push_back("t=" + num(v, 4) + " s");
    run("sequence",
        "Time sequence of the solid fraction (the last " + std::to_string(n) + " snapshots at least " +
            num(r_.settings.sequence_interval) + " s apart) of realization " +
            inc.entry.id + " at the most unstable grid point (" + valuesLabel(r_.points[*best].values) +
            "), as in the paper's Fig. 3.",
        panels(fr, titles, inc.metrics, "seq_", "Time sequence, " + valuesLabel(r_.points[*best].values)));
  }

 private:
  const StudyResult& r_;
  std::string studyDir_;
  fs::path dir_, data_;
  Gnuplot gp_;
};

std::string methodsText(const StudyResult& r) {
  const auto& s = r.settings;
  std::ostringstream m;
  m << "- Developed region: snapshots with t >= " << num(s.developed.t_discard) << " s and cells with centre "
    << num(s.developed.z_min) << " m <= z <= " << (std::isfinite(s.developed.z_max) ? num(s.developed.z_max) + " m" : "top")
    << (s.developed.given ? "" : " (not given: defaults)") << ".\n";
  m << "- Order parameter: c = kappa N per cell (N simulated particles, kappa = sum c / sum N over the developed "
       "set). A homogeneous suspension has Poisson N, so var(c) = kappa mean(c) is the sampling floor of the "
       "simulated particles. Dispersion index D = var(c) / (kappa mean c) (1 when homogeneous; grows with N_IN "
       "where there is structure); relative excess RMS = sqrt(max(var(c) - kappa mean c, 0)) / mean c (does not "
       "move with N_IN). Raw RMS = sqrt(var(c)) over all developed cells and snapshots. Standard errors from the "
       "effective sample size of the per-snapshot series (Geyer initial positive sequence), delta method.\n";
  m << "- Developed-state check: at least " << num(s.check.min_particles_per_cell)
    << " simulated particles per developed cell; hold-up and relative excess RMS stationary (halves of the window "
       "differ by more than " << num(100 * s.check.max_relative_drift) << " % with |z| > " << num(s.check.stationarity_z)
    << ", each half's SE from its own effective sample size); over the window the domain keeps at most "
    << num(100 * s.check.max_accumulation) << " % of the injected solids and at most "
    << num(100 * s.check.max_bottom_outflow) << " % fall out of the bottom (choking).\n";
  m << "- Clusters: " << s.cluster.connectivity << "-connected regions of cells with c > "
    << (s.cluster.threshold >= 0 ? num(s.cluster.threshold) + " (absolute)"
                                 : num(s.cluster.threshold_factor) + " x the realization's developed mean c")
    << ", at least " << s.cluster.min_cells << " cell(s). Near-wall: cell centre within " << num(s.cluster.wall_band)
    << " W of a wall. Wall strand: near-wall share >= " << num(s.cluster.wall_share_min)
    << " and taller than wide. V-shaped: centroid within " << num(s.cluster.central_band)
    << " W of the centre line, near-wall share below that, >= 3 columns and V-index >= " << num(s.cluster.v_index_min)
    << ".\n";
  m << "- Per grid point: mean, sample sd, Student-t " << num(100 * s.confidence) << " % interval (lower end held at 0) "
       "and percentile bootstrap interval (" << s.bootstrap_resamples << " resamples) over the developed seeds.\n";
  m << "- Critical velocity, (a) U_L, the headline: the velocity at which the median over seeds of y = "
    << s.unstable.metric << " crosses the level L = " << num(s.unstable.threshold)
    << ". Per velocity the mean of log y (clamped at " << num(s.onset.floor)
    << ") with a moderated variance (its own sample variance combined with a log-variance model linear in U, "
       "pooled across velocities, whose prior degrees of freedom are estimated and capped by those it rests on); "
       "one-sided " << num(100 * s.confidence) << " % bounds with Bonferroni's correction over the tested velocities "
       "class each velocity as above, below or ambiguous; the set runs from the highest velocity significantly "
       "above L to the lowest one above it significantly below L, a union of whole grid gaps; the point inside it is "
       "interpolated on the antitonic (pool-adjacent-violators) fit of the means. (b) U_50, where P(y > L) = 1/2: "
       "Firth-penalised logistic regression; the slope test compares the full model's penalised likelihood with its "
       "maximum at slope 0; interval by profile penalised likelihood; under complete or quasi-complete separation no "
       "point estimate but the grid's bracket. (c) Onset, descriptive only: the breakpoint of the broken-stick fit "
       "log y = a + b (U - mean U) + d (U_c - U)_+ (d >= 0) to the per-velocity means, weighted by moderated "
       "variances (" << num(s.onset.prior_df)
    << " prior degrees of freedom) with a between-velocity discrepancy tau^2, given with its residual degrees of "
       "freedom; no interval and no claim: its noise-free limit moves with the sampled velocities.\n";
  m << "- Excluded realizations (unreadable, wrong scene_hash or seed, status not complete, missing datasets, mass "
       "balance violated) are listed below and never enter any statistic. Details: docs/ANALYSIS.md.\n";
  return m.str();
}

}  // namespace

//! The points in table order: group by group (as the groups first appear), each by increasing U;
//! the study's own order when the velocity is not a grid key.
static std::vector<const PointResult*> pointsByU(const StudyResult& r) {
  std::vector<const PointResult*> out;
  if (!r.velocity_in_grid || r.groups.empty()) {
    for (const auto& p : r.points) out.push_back(&p);
    return out;
  }
  for (const auto& g : r.groups) {
    std::vector<std::size_t> idx = g.points;
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return r.points[a].velocity < r.points[b].velocity;
    });
    for (std::size_t i : idx) out.push_back(&r.points[i]);
  }
  return out;
}

ReportOutcome writeReport(const StudyResult& r, const std::string& studyDir, std::ostream& log) {
  fs::path dir = fs::path(studyDir) / "report";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
  Plotter pl(r, studyDir, dir);
  if (r.counts.included > 0) {
    for (std::size_t gi = 0; gi < r.groups.size(); ++gi) {
      pl.orderVsU(gi, false);
      pl.orderVsU(gi, true);
      pl.unstableFraction(gi);
    }
    pl.ucVsGroupKey();
    pl.histograms();
    pl.snapshots();
    pl.sequence();
    pl.closeUp();
  }
  // An adaptive design's history, from its state file (docs/ADAPTIVE.md).
  json design;
  if (fs::exists(fs::path(studyDir) / "design.json")) {
    std::ifstream in(fs::path(studyDir) / "design.json");
    try {
      json d = json::parse(in);
      design = {{"settings", d.value("settings", json::object())},
                {"history", json::array()},
                {"stopped", d.value("stopped", json(nullptr))}};
      for (const auto& b : d.value("batches", json::array()))
        design["history"].push_back({{"batch", b.value("index", 0)},
                                     {"phase", b.value("phase", "")},
                                     {"why", b.value("why", "")},
                                     {"velocities", b.value("add", json::array())},
                                     {"realizations", b.value("realizations", json::array()).size()},
                                     {"state", b.value("state", "")},
                                     {"core_hours", b.contains("after") ? json(b["after"].value("core_hours", 0.0)) : json(nullptr)},
                                     {"uc", b.contains("after") ? b["after"].value("uc", json(nullptr)) : json(nullptr)}});
      pl.designHistory(d.contains("settings") ? d : json(nullptr));
    } catch (const json::exception& e) {
      log << "warning: " << (fs::path(studyDir) / "design.json").string() << ": unreadable (" << e.what() << ")\n";
    }
  }
  ReportOutcome out;
  out.dir = dir.string();
  out.gnuplot = pl.gnuplot().available();
  json j = r.toJson();
  json plots = json::array();
  for (const auto& p : pl.plots) {
    plots.push_back({{"file", p.file}, {"caption", p.caption}, {"made", p.made}, {"error", p.error}});
    p.made ? ++out.plots_made : ++out.plots_failed;
  }
  j["plots"] = plots;
  if (!design.is_null()) j["design"] = design;
  j["plot_notes"] = pl.notes;
  j["gnuplot"] = {{"available", pl.gnuplot().available()},
                  {"executable", pl.gnuplot().executable()},
                  {"terminal", pl.gnuplot().terminal()},
                  {"why_not", pl.gnuplot().why()}};
  writeText(dir / "report.json", j.dump(1) + "\n");
  writeTables(j, dir);  // realizations.csv and points.csv from the same document

  // Markdown and HTML from the same tables.
  const auto& c = r.counts;
  std::ostringstream md, html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>riser report: " << htmlEscape(r.name)
       << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;}table{border-collapse:collapse;"
          "margin:1em 0;}td,th{border:1px solid #bbb;padding:3px 7px;font-size:90%;}th{background:#eee;}img{max-width:100%;}"
          ".no{color:#a00;}</style></head><body>\n";
  md << "# Study report: " << r.name << "\n\n";
  html << "<h1>Study report: " << htmlEscape(r.name) << "</h1>\n";
  std::string countLine = std::to_string(c.planned) + " realizations planned: " + std::to_string(c.included) +
                          " analysed, " + std::to_string(c.excluded) + " excluded (done but unusable), " +
                          std::to_string(c.failed) + " failed, " + std::to_string(c.missing) + " missing, " +
                          std::to_string(c.running) + " still running. Metrics from cache: " +
                          std::to_string(c.from_cache) + ".";
  md << countLine << "\n\n";
  html << "<p>" << htmlEscape(countLine) << "</p>\n";
  if (!r.program_version.empty()) {
    md << "Program version: " << r.program_version << ". Settings hash: " << r.settings.hash() << ".\n\n";
    html << "<p>Program version: " << htmlEscape(r.program_version) << ". Settings hash: " << r.settings.hash() << ".</p>\n";
  }
  for (const auto& w : r.warnings) {
    md << "> Warning: " << w << "\n\n";
    html << "<p class=\"no\">Warning: " << htmlEscape(w) << "</p>\n";
  }

  // Tables are written once for both formats.
  auto table = [&](const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                   const std::vector<bool>& bad = {}) {
    md << "|";
    html << "<table><tr>";
    for (const auto& h : head) {
      md << " " << h << " |";
      html << "<th>" << htmlEscape(h) << "</th>";
    }
    md << "\n|";
    for (std::size_t i = 0; i < head.size(); ++i) md << "---|";
    md << "\n";
    html << "</tr>\n";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      md << "|";
      html << "<tr" << (k < bad.size() && bad[k] ? " class=\"no\"" : "") << ">";
      for (const auto& c : rows[k]) {
        md << " " << c << " |";
        html << "<td>" << htmlEscape(c) << "</td>";
      }
      md << "\n";
      html << "</tr>\n";
    }
    md << "\n";
    html << "</table>\n";
  };
  auto para = [&](const std::string& t, bool warn = false) {
    md << t << "\n\n";
    html << "<p" << (warn ? " class=\"no\"" : "") << ">" << htmlEscape(t) << "</p>\n";
  };
  auto heading = [&](const std::string& t) {
    md << "## " << t << "\n\n";
    html << "<h2>" << htmlEscape(t) << "</h2>\n";
  };

  // Critical velocity.
  heading("Critical superficial velocity");
  const std::string confPct = num(100 * r.settings.confidence, 3) + " %";
  if (!r.velocity_in_grid) {
    para("Not applicable: the grid does not vary " + r.settings.velocity_key + ".");
  } else {
    para("Order parameter: " + metricLabel(r.settings.unstable.metric) + " (`" + r.settings.unstable.metric +
         "`); a realization is unstable when it exceeds " + num(r.settings.unstable.threshold) +
         ". Only developed realizations enter (" + std::to_string(c.included - c.undeveloped) + " of " +
         std::to_string(c.included) + ").");
    std::vector<std::vector<std::string>> rows;
    std::vector<bool> bad;
    for (const auto& g : r.groups)
      for (const auto& u : g.uc) {
        const std::string name = u.method == UcMethod::Level ? "U_L (level " + num(r.settings.unstable.threshold) + ")"
                                 : u.method == UcMethod::Logistic ? "U_50 (logistic)" : "onset breakpoint (descriptive)";
        std::string est = u.method == UcMethod::Onset ? (u.breakpoint ? num(*u.breakpoint) + " (this design)" : "none")
                          : u.supported && u.estimate ? num(*u.estimate) + (u.method == UcMethod::Level ? " (interpolated)" : "")
                          : (u.supported && u.bracket_lo ? "none (separated)" : "none");
        rows.push_back({groupLabel(g.fixed), name, est, u.method == UcMethod::Onset ? "none" : ciUc(u), u.decision, u.validity});
        bad.push_back(u.method != UcMethod::Onset && !u.supported);
      }
    table({"group", "estimand", "estimate [m/s]", confPct + " set, interval or bracket", "decision", "validity"}, rows,
          bad);
    // Each velocity's class against the level: what the U_L set is made of.
    for (const auto& g : r.groups) {
      const auto& lc = g.uc[kUcLevel].crossing;
      if (!lc) continue;
      std::vector<std::vector<std::string>> cr;
      for (const auto& p : lc->points) {
        auto bound = [&](double z) { return std::isfinite(z) ? num(std::exp(z)) : std::string("open"); };
        cr.push_back({num(p.u), std::to_string(p.n), num(std::exp(p.mean)), num(p.sd), num(p.df),
                      "[" + bound(p.lower) + ", " + bound(p.upper) + "]",
                      p.tested ? levelClassName(p.cls) : "untested"});
      }
      para("Classes against the level " + num(r.settings.unstable.threshold) + " (" + groupLabel(g.fixed) +
           "): per velocity the median order parameter (exp of the mean log), the sd of log y, the moderated "
           "variance's degrees of freedom and the one-sided bounds at " + num(lc->alpha_each, 3) + " each.");
      table({"U [m/s]", "n", "median", "sd log y", "df", "bounds", "class"}, cr);
    }
    for (const auto& g : r.groups)
      for (const auto& n : g.notes) para("Note (" + groupLabel(g.fixed) + "): " + n, true);
    if (!r.differences.empty()) {
      heading("Critical velocity: differences between groups");
      std::vector<std::vector<std::string>> dr;
      for (const auto& d : r.differences) {
        auto side = [&](double v) { return std::isfinite(v) ? num(v) : std::string("open"); };
        std::string rs = d.range ? "[" + side(d.range->lo) + ", " + side(d.range->hi) + "]" : "n/a";
        dr.push_back({groupLabel(d.group) + " minus " + groupLabel(d.reference), toString(d.method),
                      d.difference ? num(*d.difference) : "n/a", rs, d.note});
      }
      table({"groups", "method", "difference [m/s]", "range", "how"}, dr);
    }
    if (!r.sensitivity.empty()) {
      heading("Critical velocity: sensitivity to the analysis choices");
      std::vector<std::vector<std::string>> sr;
      auto brief = [&](const json& m) {
        if (!m.value("supported", false)) return std::string("not supported");
        std::string e = m["estimate"].is_number() ? num(m["estimate"].get<double>()) : "-";
        const json& rg = m["range"];
        std::string rs = "[" + (rg[0].is_number() ? num(rg[0].get<double>()) : std::string("below")) + ", " +
                         (rg[1].is_number() ? num(rg[1].get<double>()) : std::string("above")) + "]";
        return e + " " + (m["range_kind"] == "bracket" ? "bracket " : "") + rs;
      };
      auto briefOf = [&](const json& m) {
        if (m.value("method", "") != "onset") return brief(m);
        return m["breakpoint"].is_number() ? num(m["breakpoint"].get<double>()) + " (descriptive)" : std::string("none");
      };
      for (std::size_t gi = 0; gi < r.groups.size(); ++gi) {
        std::vector<std::string> base = {groupLabel(r.groups[gi].fixed), "as reported"};
        for (const auto& u : r.groups[gi].uc) base.push_back(briefOf(u.brief()));
        sr.push_back(base);
        for (const auto& v : r.sensitivity) {
          if (v.error) {
            sr.push_back({groupLabel(r.groups[gi].fixed), v.description, "error: " + *v.error, ""});
            continue;
          }
          if (gi >= v.groups.size()) continue;
          const auto& g = v.groups[gi];
          std::vector<std::string> row = {groupLabel(r.groups[gi].fixed), v.description};
          for (const auto& m : g.uc) row.push_back(briefOf(m.brief()));
          sr.push_back(row);
        }
      }
      table({"group", "analysis", "U_L and set", "U_50 and range", "onset breakpoint"}, sr);
    }
  }

  // Developed state.
  heading("Developed-state check");
  {
    std::vector<std::vector<std::string>> rows;
    for (const auto& inc : r.included)
      if (!inc.developed)
        rows.push_back({inc.entry.id, valuesLabel(inc.entry.values), std::to_string(inc.entry.seed_index),
                        "not developed: " + inc.developed.text()});
    if (rows.empty()) para("Every analysed realization passed the developed-state check.");
    else {
      para(std::to_string(rows.size()) + " realization(s) are not developed and enter no mean and no critical velocity:", true);
      table({"id", "point", "seed index", "reason"}, rows);
    }
  }

  // Per point table.
  heading("Per grid point (developed realizations, mean over seeds)");
  auto find = [](const PointResult& p, const std::string& n) -> const Summary& {
    for (const auto& m : p.metrics)
      if (m.name == n) return m.s;
    throw std::logic_error(n);
  };
  {
    std::vector<std::vector<std::string>> rows;
    for (const PointResult* pp : pointsByU(r)) {
      const PointResult& p = *pp;
      const auto &ex = find(p, "rms_excess_relative"), &di = find(p, "dispersion_index"), &rr = find(p, "rms_rel"),
                 &ppc = find(p, "particles_per_cell"), &h = find(p, "mean_c"), &cl = find(p, "clusters_per_snapshot"),
                 &ws = find(p, "cluster_wall_share"), &vs = find(p, "v_shaped_per_snapshot"),
                 &cs = find(p, "cluster_central_share"),
                 &pr = find(p, "rms_profile_relative");
      bool any = !p.members.empty();
      auto m = [&](const Summary& x) { return any ? num(x.mean) : std::string("n/a"); };
      rows.push_back({valuesLabel(p.values),
                      std::to_string(p.members.size()) + " / " + std::to_string(p.planned) +
                          (p.undeveloped.empty() ? "" : " (" + std::to_string(p.undeveloped.size()) + " not developed)"),
                      m(ex), ci(ex.t_ci), m(di), ci(di.t_ci), m(rr), m(pr), m(ppc), m(h), m(cl), m(ws),
                      m(cs) + " " + ci(cs.t_ci), m(vs),
                      any ? num(p.unstable_fraction) : "n/a"});
    }
    table({"point", "developed / planned", "rel. excess RMS", "t-CI", "dispersion index D", "D t-CI", "raw rel. RMS",
           "steady-profile rel. RMS", "particles / cell", "hold-up mean c", "clusters / snapshot", "wall share",
           "central-band share (t-CI)", "V-shaped / snapshot", "P(unstable)"},
          rows);
  }
  para("Intervals: Student-t over seeds (" + confPct + "), lower ends held at 0 for these non-negative quantities. "
       "All other per-point metrics (absolute RMS, cluster areas, solids in clusters, wall strands, V-index, bootstrap "
       "intervals) are in report.json.");

  // Cluster dynamics and the velocities in and behind clusters (ClusterDynamics.hpp).
  heading("Cluster dynamics and velocities (developed realizations, mean over seeds)");
  {
    std::vector<std::vector<std::string>> rows;
    for (const PointResult* pp : pointsByU(r)) {
      const PointResult& p = *pp;
      if (p.members.empty()) continue;
      auto m = [&](const char* n) { return num(find(p, n).mean); };
      auto mc = [&](const char* n) { return num(find(p, n).mean) + " " + ci(find(p, n).t_ci); };
      rows.push_back({valuesLabel(p.values), m("cluster_births_per_pair"), m("cluster_vanishings_per_pair"),
                      m("cluster_mergers_per_pair"), m("cluster_splits_per_pair"), m("cluster_continuations_per_pair"),
                      m("cluster_growth_per_frame"), mc("wall_cluster_vz"), m("wall_cluster_descending_share"),
                      m("gas_uz_cluster") + " / " + m("gas_uz_wake") + " / " + m("gas_uz_dilute"),
                      m("particle_vz_cluster") + " / " + m("particle_vz_wake") + " / " + m("particle_vz_dilute")});
    }
    table({"point", "births / pair", "vanishings / pair", "mergers / pair", "splits / pair", "continued / pair",
           "area ratio / frame", "wall-cluster v_z [m/s] (t-CI)", "share descending",
           "gas u_z: cluster / wake / dilute [m/s]", "particle v_z: cluster / wake / dilute [m/s]"},
          rows);
  }
  para("Clusters of consecutive snapshots are linked when they share a cell: no predecessor is a birth, two or more a "
       "merger; no successor a vanishing, two or more a split. A one-to-one link is a continuation; the wall-cluster "
       "velocity is the solids-weighted centroid velocity of continuing clusters that touch a wall (negative: sliding "
       "down). Wake: cells within two rows above a cluster cell of the same column that are not in a cluster. Gas u_z "
       "is a cell mean, particle v_z weighted by the simulated particles per cell. Per pair counts depend on the "
       "snapshot interval (output.field_interval): a cluster that moves more than its length between snapshots "
       "counts as a vanishing and a birth.");

  if (!design.is_null()) {
    md << "## Adaptive design\n\n";
    html << "<h2>Adaptive design</h2>\n";
    const json& st = design["stopped"];
    para(st.is_null() ? std::string("The design has not stopped yet (`riser study run` continues it).")
                      : "Stopped after " + std::to_string(design["history"].size()) + " batches, " +
                            num(st.value("core_hours", 0.0), 3) + " core-hours: " + st.value("reason", std::string()) +
                            " (" + st.value("why", std::string()) + ").");
    std::vector<std::vector<std::string>> rows;
    for (const auto& b : design["history"]) {
      std::string us;
      for (const auto& a : b["velocities"]) us += (us.empty() ? "" : ", ") + num(a.value("u", 0.0)) + " x" + a["seeds"].dump();
      std::string range = "-";
      if (b["uc"].is_object() && !b["uc"]["range"].is_null()) {
        const auto& rg = b["uc"]["range"];
        range = "[" + (rg[0].is_null() ? std::string("below") : num(rg[0].get<double>())) + ", " +
                (rg[1].is_null() ? std::string("above") : num(rg[1].get<double>())) + "]" +
                (b["uc"].value("range_kind", std::string()) == "bracket" ? " bracket" : "");
      }
      rows.push_back({b["batch"].dump(), b.value("phase", std::string()), us,
                      b["core_hours"].is_null() ? "-" : num(b["core_hours"].get<double>(), 3), range,
                      b.value("why", std::string())});
    }
    table({"batch", "phase", "velocities x new seeds", "core-hours after", "range after", "why"}, rows);
  }

  // Plots.
  md << "## Plots\n\n";
  html << "<h2>Plots</h2>\n";
  if (!pl.gnuplot().available()) {
    std::string s = "No plots: " + pl.gnuplot().why() + ".";
    md << s << "\n\n";
    html << "<p class=\"no\">" << htmlEscape(s) << "</p>\n";
  }
  for (const auto& p : pl.plots) {
    if (p.made) {
      md << "![" << p.file << "](" << p.file << ")\n\n" << p.caption << "\n\n";
      html << "<figure><img src=\"" << p.file << "\" alt=\"" << p.file << "\"><figcaption>" << htmlEscape(p.caption)
           << "</figcaption></figure>\n";
    } else if (pl.gnuplot().available()) {
      md << "Plot " << p.file << " not produced: " << p.error << "\n\n";
      html << "<p class=\"no\">Plot " << p.file << " not produced: " << htmlEscape(p.error) << "</p>\n";
    }
  }
  for (const auto& n : pl.notes) {
    md << "Note: " << n << "\n\n";
    html << "<p class=\"no\">Note: " << htmlEscape(n) << "</p>\n";
  }

  // Exclusions and failures.
  md << "## Excluded, failed and missing realizations\n\n";
  html << "<h2>Excluded, failed and missing realizations</h2>\n";
  if (r.excluded.empty() && r.failed.empty() && r.not_done.empty()) {
    md << "None.\n\n";
    html << "<p>None.</p>\n";
  } else {
    md << "| id | point | seed index | status | reason |\n|---|---|---|---|---|\n";
    html << "<table><tr><th>id</th><th>point</th><th>seed index</th><th>status</th><th>reason</th></tr>\n";
    auto row = [&](const IndexEntry& e, const std::string& status, const std::string& reason) {
      md << "| " << e.id << " | " << valuesLabel(e.values) << " | " << e.seed_index << " | " << status << " | " << reason << " |\n";
      html << "<tr><td>" << htmlEscape(e.id) << "</td><td>" << htmlEscape(valuesLabel(e.values)) << "</td><td>"
           << e.seed_index << "</td><td>" << status << "</td><td>" << htmlEscape(reason) << "</td></tr>\n";
    };
    for (const auto& e : r.excluded) row(e.entry, "excluded", e.reason);
    for (const auto& e : r.failed) row(e, "failed", e.error);
    for (const auto& e : r.not_done) row(e, e.status, "");
    md << "\n";
    html << "</table>\n";
  }

  std::string methods = methodsText(r);
  md << "## How the numbers were obtained\n\n" << methods << "\n";
  html << "<h2>How the numbers were obtained</h2>\n<ul>\n";
  std::istringstream ms(methods);
  std::string line;
  while (std::getline(ms, line))
    if (line.size() > 2) html << "<li>" << htmlEscape(line.substr(2)) << "</li>\n";
  html << "</ul>\n</body></html>\n";
  writeText(dir / "report.md", md.str());
  writeText(dir / "report.html", html.str());
  log << "analyze: report written to " << dir.string() << " (" << out.plots_made << " plots"
      << (out.plots_failed ? ", " + std::to_string(out.plots_failed) + " not produced" : std::string()) << ")\n";
  return out;
}

}  // namespace riser::analysis
