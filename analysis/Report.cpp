#include "analysis/Report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/Gnuplot.hpp"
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
  return "[" + (c.ci_lo ? num(*c.ci_lo) : std::string("below range")) + ", " +
         (c.ci_hi ? num(*c.ci_hi) : std::string("above range")) + "]";
}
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

  void rmsVsU(std::size_t gi) {
    const auto& g = r_.groups[gi];
    const std::string tag = r_.groups.size() > 1 ? "_g" + std::to_string(gi) : "";
    const bool rel = r_.settings.unstable.metric == "rms_relative";
    const std::string metric = rel ? "rms_rel" : "rms_abs";
    fs::path pts = data_ / ("rms_points" + tag + ".dat"), real = data_ / ("rms_realizations" + tag + ".dat");
    {
      std::ofstream o(pts), q(real);
      o << "# U mean t_lo t_hi n\n";
      for (std::size_t pi : g.points) {
        const auto& p = r_.points[pi];
        for (const auto& m : p.metrics)
          if (m.name == metric && m.s.n > 0)
            o << p.velocity << " " << m.s.mean << " " << (m.s.t_ci ? m.s.t_ci->lo : m.s.mean) << " "
              << (m.s.t_ci ? m.s.t_ci->hi : m.s.mean) << " " << m.s.n << "\n";
        for (std::size_t i : p.members) q << r_.included[i].velocity << " " << metricValue(r_.included[i].metrics, metric) << "\n";
      }
    }
    std::ostringstream b;
    b << "size 900,600\n";
    b << "set xlabel 'superficial gas velocity U [m/s]'\nset ylabel '" << (rel ? "relative RMS of c (RMS / mean)" : "RMS of c")
      << "'\nset grid\nset key top right\n";
    b << "set title \"RMS of the solid-concentration fluctuation, developed region (" << groupLabel(g.fixed) << ")\"\n";
    const auto& h = g.uc[0];
    const auto& l = g.uc[1];
    std::string extra;
    if (h.supported && h.ci_lo && h.ci_hi)
      b << "set object 1 rect from " << *h.ci_lo << ", graph 0 to " << *h.ci_hi
        << ", graph 1 fc rgb '#cce0ff' fs solid 0.6 noborder behind\n";
    if (l.supported && l.ci_lo && l.ci_hi)
      b << "set object 2 rect from " << *l.ci_lo << ", graph 0 to " << *l.ci_hi
        << ", graph 1 fc rgb '#ffe0cc' fs solid 0.4 noborder behind\n";
    if (h.supported) b << "set arrow 1 from " << *h.estimate << ", graph 0 to " << *h.estimate << ", graph 1 nohead lc rgb '#1f4e9e' lw 2\n";
    if (l.supported) b << "set arrow 2 from " << *l.estimate << ", graph 0 to " << *l.estimate << ", graph 1 nohead lc rgb '#c0504d' lw 2 dt 2\n";
    b << "plot '" << real.string() << "' using 1:2 with points pt 7 ps 0.5 lc rgb '#999999' title 'realizations', \\\n"
      << "     '" << pts.string() << "' using 1:2:3:4 with yerrorbars pt 5 ps 1.2 lc rgb 'black' title 'mean, 95% t-interval'";
    if (h.fit.value("ok", false)) {
      double a = h.fit["a"], bl = h.fit["b_left"], br = h.fit["b_right"], uc = h.fit["uc"];
      b << ", \\\n     " << a << " + " << bl << "*((x-" << uc << ")<0 ? (x-" << uc << ") : 0) + " << br << "*((x-" << uc
        << ")>0 ? (x-" << uc << ") : 0) with lines lc rgb '#1f4e9e' lw 2 title '"
        << (h.supported ? "hinge fit, U_c (band: 95% CI)" : "hinge fit (not significant)") << "'";
    }
    if (l.supported) b << ", NaN with lines lc rgb '#c0504d' dt 2 lw 2 title 'logistic U_{1/2} (band: 95% CI)'";
    run("rms_vs_u" + tag, "RMS of the solid-concentration fluctuation vs U (" + groupLabel(g.fixed) +
                               "): realizations (grey), means with 95 % Student-t intervals, the hinge fit, and U_c with its "
                               "bootstrap interval where the data support a transition.",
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
    b << "size 800,500\nset xlabel 'U [m/s]'\nset ylabel 'fraction of unstable realizations'\nset yrange [-0.05:1.05]\nset grid\n";
    b << "set title \"P(unstable | U), unstable: " << r_.settings.unstable.metric << " > " << num(r_.settings.unstable.threshold)
      << "\"\n";
    b << "plot '" << pts.string() << "' using 1:2 with points pt 7 ps 1.3 lc rgb 'black' title 'observed fraction'";
    if (l.fit.value("ok", false)) {
      double b0 = l.fit["b0"], b1 = l.fit["b1"], um = l.fit["u_mean"];
      b << ", 1/(1+exp(-(" << b0 << " + " << b1 << "*(x-" << um << ")))) with lines lw 2 lc rgb '#c0504d' title 'Firth logistic fit'";
    }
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
    std::ostringstream b;
    b << "size " << std::max(420, 120 * n + 160) << ",900\n";
    b << "set multiplot layout 1," << n << " title \"" << title << " (colour: solid fraction)\" margins 0.06,0.86,0.08,0.9 spacing 0.02,0\n";
    b << "set palette defined (0 'white', 0.25 '#a0c4ff', 0.6 '#1f4e9e', 1 'black')\nset cbrange [0:" << cmax << "]\n";
    b << "set xrange [0:" << m.width * 1000 << "]\nset yrange [0:" << m.height << "]\nset xtics " << num(m.width * 1000 / 2, 3)
      << " font ',8'\nset ytics font ',8'\nunset colorbox\nset xlabel 'y [mm]' font ',8'\n";
    const double dy = m.width * 1000 / m.ny, dz = m.height / m.nz;
    for (int k = 0; k < n; ++k) {
      fs::path f = data_ / (prefix + std::to_string(k) + ".dat");
      writeMatrix(f, fr[k], m.nz, m.ny);
      if (k == n - 1) b << "set colorbox user origin screen 0.9, screen 0.3 size screen 0.025, screen 0.4\n";
      b << "set title \"" << titles[k] << "\" font ',9'\n";
      if (k == 0) b << "set ylabel 'z [m]' font ',8'\n";
      else b << "unset ylabel\nset format y ''\n";
      b << "plot '" << f.string() << "' matrix using (($1+0.5)*" << dy << "):(($2+0.5)*" << dz << "):3 with image notitle\n";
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
      titles.push_back(valuesLabel(r_.points[pi].values) + "\\nt=" + num(t[0], 3) + " s");
    }
    if (fr.empty()) return;
    run("snapshots",
        "Solid fraction of one realization per grid point (lowest seed index) at its last snapshot, channel side by side "
        "with the vertical scale compressed, as in the paper's Fig. 2.",
        panels(fr, titles, *geom, "snap_", "Solid fraction, one realization per grid point"));
  }

  void sequence() {
    // The most unstable point (largest mean RMS): its representative's last consecutive snapshots.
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
    std::size_t n = std::min<std::size_t>(idx.size(), static_cast<std::size_t>(r_.settings.sequence_frames));
    std::vector<std::size_t> which(idx.end() - static_cast<long>(n), idx.end());
    std::vector<double> t;
    auto fr = frames(inc, which, &t, &err);
    if (fr.empty()) {
      notes.push_back("sequence: cannot read " + inc.entry.path + ": " + err);
      return;
    }
    std::vector<std::string> titles;
    for (double v : t) titles.push_back("t=" + num(v, 4) + " s");
    run("sequence",
        "Time sequence of the solid fraction (last " + std::to_string(n) + " consecutive snapshots) of realization " +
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
  m << "- RMS: sqrt(mean((c - mean c)^2)) over all developed cells and snapshots of one realization, c = solid "
       "fraction; relative RMS = RMS / mean c. Its standard error uses the effective sample size of the per-snapshot "
       "mean square deviation (integrated autocorrelation time, Geyer initial positive sequence), delta method.\n";
  m << "- Clusters: " << s.cluster.connectivity << "-connected regions of cells with c > "
    << (s.cluster.threshold >= 0 ? num(s.cluster.threshold) + " (absolute)"
                                 : num(s.cluster.threshold_factor) + " x the realization's developed mean c")
    << ", at least " << s.cluster.min_cells << " cell(s). Near-wall: cell centre within " << num(s.cluster.wall_band)
    << " W of a wall. Wall strand: near-wall share >= " << num(s.cluster.wall_share_min)
    << " and taller than wide. V-shaped: centroid within " << num(s.cluster.central_band)
    << " W of the centre line, near-wall share below that, >= 3 columns and V-index >= " << num(s.cluster.v_index_min)
    << " (V-index: -c (extent_y/2)^2 / extent_z of the solids-weighted fit z = a + b u + c u^2, u = y - y_centroid; 1 "
       "for a downward-facing parabola filling its box).\n";
  m << "- Per grid point: mean, sample sd, Student-t " << num(100 * s.confidence) << " % interval and percentile "
       "bootstrap interval (" << s.bootstrap_resamples << " resamples of the realizations) over seeds.\n";
  m << "- U_c (a) hinge: continuous two-segment least-squares fit of " << s.unstable.metric
    << " vs U over all realizations (profile grid over the breakpoint, refined with gsl_multifit_nlinear); a transition "
       "is supported when the hinge beats a straight line (F test, p < " << num(s.significance)
    << ") and RMS rises faster below the breakpoint. (b) logistic: a realization is unstable when " << s.unstable.metric
    << " > " << num(s.unstable.threshold) << "; Firth-penalised logistic regression of P(unstable) on U, U_c where it "
       "crosses 1/2; supported when the slope is negative, the penalised likelihood-ratio test gives p < "
    << num(s.significance) << " and the crossing lies inside the sampled range. Both intervals: percentile bootstrap "
       "over seeds, stratified by grid point, " << s.uc_resamples << " resamples (hinge: deviations from the point mean "
       "inflated by sqrt(n/(n-1))).\n";
  m << "- Excluded realizations (unreadable, wrong scene_hash or seed, status not complete, missing datasets, mass "
       "balance violated) are listed below and never enter any statistic. Details: docs/ANALYSIS.md.\n";
  return m.str();
}

}  // namespace

ReportOutcome writeReport(const StudyResult& r, const std::string& studyDir, std::ostream& log) {
  fs::path dir = fs::path(studyDir) / "report";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
  Plotter pl(r, studyDir, dir);
  if (r.counts.included > 0) {
    for (std::size_t gi = 0; gi < r.groups.size(); ++gi) {
      pl.rmsVsU(gi);
      pl.unstableFraction(gi);
    }
    pl.histograms();
    pl.snapshots();
    pl.sequence();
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
  j["plot_notes"] = pl.notes;
  j["gnuplot"] = {{"available", pl.gnuplot().available()},
                  {"executable", pl.gnuplot().executable()},
                  {"terminal", pl.gnuplot().terminal()},
                  {"why_not", pl.gnuplot().why()}};
  writeText(dir / "report.json", j.dump(1) + "\n");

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

  // Critical velocity.
  md << "## Critical superficial velocity\n\n";
  html << "<h2>Critical superficial velocity</h2>\n";
  if (!r.velocity_in_grid) {
    std::string s = "Not applicable: the grid does not vary " + r.settings.velocity_key + ".";
    md << s << "\n\n";
    html << "<p>" << htmlEscape(s) << "</p>\n";
  } else {
    md << "| group | method | U_c [m/s] | " << num(100 * r.settings.confidence) << " % CI | decision |\n|---|---|---|---|---|\n";
    html << "<table><tr><th>group</th><th>method</th><th>U_c [m/s]</th><th>" << num(100 * r.settings.confidence)
         << " % CI</th><th>decision</th></tr>\n";
    for (const auto& g : r.groups)
      for (const auto& u : g.uc) {
        std::string est = u.supported && u.estimate ? num(*u.estimate) : "none";
        md << "| " << groupLabel(g.fixed) << " | " << u.method << " | " << est << " | " << ciUc(u) << " | " << u.decision
           << " |\n";
        html << "<tr><td>" << htmlEscape(groupLabel(g.fixed)) << "</td><td>" << u.method << "</td><td>" << est
             << "</td><td>" << ciUc(u) << "</td><td" << (u.supported ? "" : " class=\"no\"") << ">"
             << htmlEscape(u.decision) << "</td></tr>\n";
      }
    md << "\n";
    html << "</table>\n";
  }

  // Per point table.
  md << "## Per grid point (mean over seeds)\n\n";
  html << "<h2>Per grid point (mean over seeds)</h2>\n";
  auto find = [](const PointResult& p, const std::string& n) -> const Summary& {
    for (const auto& m : p.metrics)
      if (m.name == n) return m.s;
    throw std::logic_error(n);
  };
  md << "| point | n / planned | RMS mean | RMS sd | RMS t-CI | RMS bootstrap CI | rel. RMS mean | rel. RMS t-CI | hold-up "
        "mean c | clusters / snapshot | wall share | V-shaped / snapshot | P(unstable) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  html << "<table><tr><th>point</th><th>n / planned</th><th>RMS mean</th><th>RMS sd</th><th>RMS t-CI</th><th>RMS "
          "bootstrap CI</th><th>rel. RMS mean</th><th>rel. RMS t-CI</th><th>hold-up mean c</th><th>clusters / "
          "snapshot</th><th>wall share</th><th>V-shaped / snapshot</th><th>P(unstable)</th></tr>\n";
  for (const auto& p : r.points) {
    const auto &ra = find(p, "rms_abs"), &rr = find(p, "rms_rel"), &h = find(p, "mean_c"),
               &cl = find(p, "clusters_per_snapshot"), &ws = find(p, "cluster_wall_share"),
               &vs = find(p, "v_shaped_per_snapshot");
    bool any = !p.members.empty();
    std::vector<std::string> cells = {valuesLabel(p.values),
                                      std::to_string(p.members.size()) + " / " + std::to_string(p.planned),
                                      any ? num(ra.mean) : "n/a",
                                      any ? num(ra.sd) : "n/a",
                                      ci(ra.t_ci),
                                      ci(ra.boot_ci),
                                      any ? num(rr.mean) : "n/a",
                                      ci(rr.t_ci),
                                      any ? num(h.mean) : "n/a",
                                      any ? num(cl.mean) : "n/a",
                                      any ? num(ws.mean) : "n/a",
                                      any ? num(vs.mean) : "n/a",
                                      any ? num(p.unstable_fraction) : "n/a"};
    md << "|";
    html << "<tr>";
    for (const auto& s : cells) {
      md << " " << s << " |";
      html << "<td>" << htmlEscape(s) << "</td>";
    }
    md << "\n";
    html << "</tr>\n";
  }
  md << "\nAll other per-point metrics (cluster areas, solids in clusters, wall strands, V-index, both intervals of "
        "each) are in report.json.\n\n";
  html << "</table>\n<p>All other per-point metrics are in <a href=\"report.json\">report.json</a>.</p>\n";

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
