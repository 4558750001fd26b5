// The report's riser profiles (analysis/Profiles.hpp): the section "Riser profiles" (a table per
// point: hold-up, pressure gradient against the suspended weight, slip, core and annulus) and its
// plots (axial profiles against height, lateral profiles against y/W in three bands), one pair of
// plots per group of points.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "analysis/ReportFormat.hpp"
#include "analysis/ReportPlots.hpp"
#include "analysis/ReportSections.hpp"

namespace riser::analysis {

namespace fs = std::filesystem;

namespace {

// The groups of points to draw together, each by increasing velocity: the study's groups, or all
// points when the velocity is not a grid key.
std::vector<std::pair<nlohmann::json, std::vector<std::size_t>>> profileGroups(const StudyResult& r) {
  std::vector<std::pair<nlohmann::json, std::vector<std::size_t>>> out;
  if (r.groups.empty()) {
    std::vector<std::size_t> all;
    for (std::size_t i = 0; i < r.points.size(); ++i) all.push_back(i);
    out.push_back({nlohmann::json::object(), all});
  } else {
    for (const auto& g : r.groups) out.push_back({g.fixed, g.points});
  }
  for (auto& [fixed, idx] : out) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return r.points[a].velocity < r.points[b].velocity; });
    idx.erase(std::remove_if(idx.begin(), idx.end(), [&](std::size_t i) { return !r.points[i].profiles; }), idx.end());
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const auto& g) { return g.second.empty(); }), out.end());
  return out;
}

// Columns of the wall region (the outer fifth of the width on each side) and of the core (the middle
// fifth), for the core-annulus contrast of a lateral profile.
double bandMean(const ProfileSummary& s, int ny, bool wall) {
  double sum = 0;
  int n = 0;
  const int edge = std::max(1, ny / 5), lo = (ny - edge) / 2;
  for (int iy = 0; iy < ny; ++iy) {
    const bool in = wall ? (iy < edge || iy >= ny - edge) : (iy >= lo && iy < lo + edge);
    if (in && s.values[iy].n && std::isfinite(s.values[iy].mean)) sum += s.values[iy].mean, ++n;
  }
  return n ? sum / n : std::nan("");
}


}  // namespace

std::vector<Block> riserProfilesSection(const StudyResult& r) {
  Blocks b;
  const auto groups = profileGroups(r);
  if (groups.empty()) return b.out;
  b.heading("Riser profiles");
  if (!r.ul_under_inputs.empty()) {
    b.para("A nested design's groups are its input samples: their profiles are in profiles.csv and report.json "
           "(points[].profiles), not drawn or tabulated here.");
    return b.out;
  }
  const auto& any = *r.points[groups.front().second.front()].profiles;
  b.para("Time-averaged over each developed realization's window, then over the seeds (mean, Student-t interval at " +
         num(100 * r.settings.confidence, 3) + " %). Axial: the cross-section mean solid fraction and the gas pressure "
         "gradient -dp/dz against height. Lateral: solid fraction, particle axial velocity and solids mass flux G_s = "
         "rho_p c v_p,z across the channel in the bottom, middle and top thirds of the developed region (" +
         num(any.row_begin * any.height / any.nz) + "-" + num(any.row_end * any.height / any.nz) +
         " m). In the model's gas momentum (Eq. 19, no gravity on the gas) the pressure gradient of a developed, "
         "steady section carries the suspended solids' weight, rho_p c |g|: their ratio below 1 means the section is "
         "still accelerating or the wall clusters' downflow is carried by the gas elsewhere. Slip: solids-weighted "
         "mean of u_g,z - v_p,z over the developed region. Wall: the outer fifth of the width on each side; core: the "
         "middle fifth (middle band).");
  std::vector<std::vector<std::string>> rows;
  for (const auto& [fixed, idx] : groups)
    for (std::size_t pi : idx) {
      const PointResult& p = r.points[pi];
      const PointProfiles& q = *p.profiles;
      const int mid = kProfileBands / 2;
      const double ratio = q.weight_region.n && q.weight_region.mean > 0 ? q.dpdz_region.mean / q.weight_region.mean
                                                                         : std::nan("");
      rows.push_back({valuesLabel(p.values), std::to_string(q.realizations), meanCi(q.dpdz_region),
                      meanCi(q.weight_region), std::isfinite(ratio) ? num(ratio, 3) : "-", meanCi(q.slip),
                      num(bandMean(q.c_y[mid], q.ny, true), 3) + " / " + num(bandMean(q.c_y[mid], q.ny, false), 3),
                      num(bandMean(q.vz_y[mid], q.ny, true), 3) + " / " + num(bandMean(q.vz_y[mid], q.ny, false), 3),
                      num(bandMean(q.flux_y[mid], q.ny, true), 3) + " / " + num(bandMean(q.flux_y[mid], q.ny, false), 3)});
    }
  b.table({"point", "runs", "-dp/dz [Pa/m]", "rho_p c g [Pa/m]", "ratio", "slip [m/s]", "c wall / core",
           "v_p,z wall / core [m/s]", "G_s wall / core [kg/(m^2 s)]"},
          rows);
  b.para("Plots: profiles_axial*.png (against height) and profiles_lateral*.png (against y/W); the numbers per "
         "height and column are in profiles.csv and in report.json (points[].profiles).");
  return b.out;
}

void Plotter::profiles() {
  const auto groups = profileGroups(r_);
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const auto& [fixed, idx] = groups[gi];
    const std::string tag = groups.size() > 1 ? "_g" + std::to_string(gi) : "";
    const std::string label = fixed.empty() ? std::string() : " (" + groupLabel(fixed) + ")";
    // Axial: one block per point, rows: z, c, c lo, c hi, -dp/dz, lo, hi.
    const fs::path ax = data_ / ("profiles_axial" + tag + ".dat"), lat = data_ / ("profiles_lateral" + tag + ".dat");
    auto val = [](const Summary& s, int k) {
      if (!s.n) return std::string("NaN");
      const double v = k == 0 ? s.mean : !s.t_ci ? s.mean : k == 1 ? s.t_ci->lo : s.t_ci->hi;
      return std::isfinite(v) ? num(v, 6) : std::string("NaN");
    };
    {
      std::ofstream o(ax), q(lat);
      for (std::size_t pi : idx) {
        const PointProfiles& p = *r_.points[pi].profiles;
        o << "# " << valuesLabel(r_.points[pi].values) << "\n";
        for (int iz = 0; iz < p.nz; ++iz)
          o << p.z(iz) << " " << val(p.c_z.values[iz], 0) << " " << val(p.c_z.values[iz], 1) << " "
            << val(p.c_z.values[iz], 2) << " " << val(p.dpdz_z.values[iz], 0) << " " << val(p.dpdz_z.values[iz], 1) << " "
            << val(p.dpdz_z.values[iz], 2) << "\n";
        o << "\n\n";
        // Lateral: per point, per band a block: y/W, then (mean, lo, hi) of c, v_p,z and G_s.
        for (int band = 0; band < kProfileBands; ++band) {
          q << "# " << valuesLabel(r_.points[pi].values) << " band " << band << "\n";
          for (int iy = 0; iy < p.ny; ++iy) {
            q << p.yOverW(iy);
            for (const ProfileSummary* s : {&p.c_y[band], &p.vz_y[band], &p.flux_y[band]})
              for (int k = 0; k < 3; ++k) q << " " << val(s->values[iy], k);
            q << "\n";
          }
          q << "\n\n";
        }
      }
    }
    const PointProfiles& p0 = *r_.points[idx.front()].profiles;
    auto title = [&](std::size_t k) { return valuesLabel(r_.points[idx[k]].values); };
    std::ostringstream a;
    a << "size 1100,640\nset multiplot layout 1,2 title \"Axial profiles" << label
      << ", mean over seeds (bars: t-interval)\"\n"
      << "set ylabel 'height z [m]'\nset yrange [0:" << p0.height << "]\nset grid\nset key outside bottom center horizontal\n"
      << "set xlabel 'solid fraction c (cross-section mean)'\nset xrange [0:*]\n";
    for (std::size_t k = 0; k < idx.size(); ++k)
      a << (k ? ", \\\n     " : "plot ") << "'" << ax.string() << "' index " << k << " using 2:1:3:4 with xerrorlines lw 1.2 pt 7 ps 0.4 title \""
        << title(k) << "\"";
    a << "\nset xlabel 'gas pressure gradient -dp/dz [Pa/m]'\nset xrange [*:*]\n";
    for (std::size_t k = 0; k < idx.size(); ++k)
      a << (k ? ", \\\n     " : "plot ") << "'" << ax.string() << "' index " << k << " using 5:1:6:7 with xerrorlines lw 1.2 pt 7 ps 0.4 title \""
        << title(k) << "\"";
    a << "\nunset multiplot";
    run("profiles_axial" + tag,
        "Axial profiles" + label + ": the cross-section mean solid fraction and the gas pressure gradient -dp/dz against "
            "height, time-averaged over the developed window, mean over the developed seeds, bars the t-interval of the "
            "seed mean.",
        a.str());

    std::ostringstream l;
    l << "size 1200,940\nset multiplot layout " << kProfileBands << ",3 margins 0.08,0.98,0.12,0.92 spacing 0.08,0.1 title \"Lateral profiles" << label
      << ", mean over seeds; rows: top, middle, bottom third of the developed region\"\n"
      << "set grid\nset xrange [0:1]\nset key off\n";
    static const char* const ylabels[] = {"solid fraction c", "particle v_z [m/s]", "G_s [kg/(m^2 s)]"};
    for (int row = 0; row < kProfileBands; ++row) {
      const int band = kProfileBands - 1 - row;  // the top band first, as the channel stands
      const auto& br = p0.band_rows[band];
      for (int col = 0; col < 3; ++col) {
        // The x label on the bottom row only: the rows above carry their band's height as title.
        l << "set xlabel '" << (row == kProfileBands - 1 ? "y/W (walls at 0 and 1)" : "") << "'\n";
        l << "set ylabel '" << ylabels[col] << "'\nset title 'z = " << num(br.first * p0.height / p0.nz, 3) << "-"
          << num(br.second * p0.height / p0.nz, 3) << " m'\n";
        // One legend for the nine panels, below them at the foot of the image (screen coordinates:
        // the panel keeps its size).
        if (row == kProfileBands - 1 && col == 2) l << "set key at screen 0.5, 0.005 center bottom horizontal maxrows 1\n";
        for (std::size_t k = 0; k < idx.size(); ++k)
          l << (k ? ", \\\n     " : "plot ") << "'" << lat.string() << "' index " << (k * kProfileBands + band)
            << " using 1:" << (2 + 3 * col) << ":" << (3 + 3 * col) << ":" << (4 + 3 * col)
            << " with yerrorlines lw 1.2 pt 7 ps 0.4 title \"" << title(k) << "\"";
        l << "\n";
      }
    }
    l << "unset multiplot";
    run("profiles_lateral" + tag,
        "Lateral profiles" + label + " across the channel (walls at y/W = 0 and 1) in the top, middle and bottom thirds "
            "of the developed region: solid fraction, the simulated particles' mean axial velocity and the solids mass "
            "flux rho_p c v_p,z; mean over the developed seeds, bars the t-interval.",
        l.str());
  }
}

}  // namespace riser::analysis
