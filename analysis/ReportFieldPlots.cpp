#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "analysis/ReportFormat.hpp"
#include "analysis/ReportPlots.hpp"

// The plots of the solid-fraction fields: snapshots, the time sequence and the close-up, from the
// frames analysis/ReportFigures.cpp read.
namespace riser::analysis {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

std::string Plotter::panels(const FramePanels& p, const std::string& prefix, const std::string& title) const {
  const auto& fr = p.frames;
  const auto& titles = p.titles;
  const RealizationMetrics& m = r_.included[p.geometry].metrics;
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


void Plotter::snapshots(const SnapshotData& s) {
  run("snapshots",
      "Solid fraction of one realization per grid point (lowest seed index) at its last snapshot, channel side by side "
      "with the vertical scale compressed, as in the paper's Fig. 2.",
      panels(s.panels, "snap_", "Solid fraction, one realization per grid point (dashed: developed region)"));
}

void Plotter::sequence(const SequenceData& s) {
  const auto& inc = r_.included[s.included];
  const std::string point = valuesLabel(r_.points[s.point].values);
  run("sequence",
      "Time sequence of the solid fraction (the last " + std::to_string(s.times.size()) + " snapshots at least " +
          num(r_.settings.sequence_interval) + " s apart) of realization " + inc.entry.id +
          " at the most unstable grid point (" + point + "), as in the paper's Fig. 3.",
      panels(s.panels, "seq_", "Time sequence, " + point));
}

void Plotter::closeUp(const CloseUpData& d) {
  const auto& inc = r_.included[d.included];
  const auto& m = inc.metrics;
  const double dy = m.width / m.ny, dz = m.height / m.nz;
  // The channel's whole width and twice that in height around the cluster's centroid, unscaled.
  double y0 = 0, y1 = m.width;
  double z0 = std::max(0.0, d.cluster.z_centroid - m.width), z1 = std::min(m.height, z0 + 2 * m.width);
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
        o << y * 1000 << " " << z * 1000 << " " << d.c[k] << "\n";
        umax = std::max(umax, std::hypot(d.gas_uy[k], d.gas_uz[k]));
      }
    // Arrows: one per cell, length scaled so the fastest gas arrow spans one cell height.
    const double scale = umax > 0 ? dz * 1000 / umax : 0;
    for (int iz = 0; iz < m.nz; ++iz)
      for (int iy = 0; iy < m.ny; ++iy) {
        double y = (iy + 0.5) * dy, z = (iz + 0.5) * dz;
        if (y < y0 || y > y1 || z < z0 || z > z1) continue;
        std::size_t k = static_cast<std::size_t>(iz) * m.ny + iy;
        q << y * 1000 << " " << z * 1000 << " " << d.gas_uy[k] * scale << " " << d.gas_uz[k] * scale << "\n";
        w << y * 1000 + 0.3 * dy * 1000 << " " << z * 1000 << " " << (d.particle_vy.empty() ? 0.0 : d.particle_vy[k] * scale) << " "
          << d.particle_vz[k] * scale << "\n";
      }
  }
  std::ostringstream b;
  b << "size 700,980\nset size ratio -1\nset xtics " << num(m.width * 1000 / 4, 3) << "\nset xrange [" << y0 * 1000 << ":" << y1 * 1000 << "]\nset yrange ["
    << z0 * 1000 << ":" << z1 * 1000 << "]\n";
  b << "set xlabel 'y [mm]'\nset ylabel 'z [mm]'\nset cblabel 'solid fraction c'\n"
    << "set palette defined (0 'white', 0.25 '#a0c4ff', 0.6 '#1f4e9e', 1 'black')\n"
    << "set key outside bottom center horizontal\n";
  // The V-shaped cluster itself ringed (its bounding box about its centroid): the window also
  // shows the wall strands beside it, which are not what the title names.
  const double ey = d.cluster.extent_y * 1000, ez = d.cluster.extent_z * 1000;
  b << "set object 1 rect center " << num(d.cluster.y_centroid * 1000, 6) << "," << num(d.cluster.z_centroid * 1000, 6)
    << " size " << num(std::max(ey, dy * 1000) * 1.15, 6) << "," << num(std::max(ez, dz * 1000) * 1.15, 6)
    << " fs empty border lc rgb '#ffb000' lw 2.5 dt 2 front\n";
  b << "set title \"Around the largest V-shaped cluster (dashed box), " << valuesLabel(inc.entry.values) << ", t="
    << num(d.time, 4) << " s\\nunscaled; longest gas arrow " << num(umax, 3) << " m/s\" font ',10'\n";
  b << "plot '" << img.string() << "' using 1:2:3 with image notitle, \\\n     '" << gas.string()
    << "' using 1:2:3:4 with vectors head filled size graph 0.012,20 lc rgb '#e76f51' lw 1.3 title 'gas velocity', \\\n     '"
    << part.string() << "' using 1:2:3:4 with vectors " << (d.particle_vy.empty() ? "nohead" : "head size graph 0.008,20")
    << " lc rgb '#2a9d8f' lw 1 title '" << (d.particle_vy.empty() ? "particles: mean axial velocity" : "particle velocity (cell mean)")
    << "'";
  run("closeup",
      "Close-up of the largest V-shaped cluster (realization " + inc.entry.id + ", " + valuesLabel(inc.entry.values) +
          "), as in the paper's Fig. 5 close-up, the cluster in a dashed box (the wall strands beside it are other "
          "clusters): solid fraction, gas velocity arrows and the particles' mean " +
          (d.particle_vy.empty() ? std::string("axial velocity (this file has no cross-stream particle velocity)")
                      : std::string("velocity per cell")) +
          " (thin, offset right; same scale), vertical scale not compressed.",
      b.str());
}


}  // namespace riser::analysis
