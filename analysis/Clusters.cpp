#include "analysis/Clusters.hpp"

#include <algorithm>
#include <cmath>

namespace riser::analysis {

const char* kindName(ClusterKind k) {
  switch (k) {
    case ClusterKind::WallStrand: return "wall_strand";
    case ClusterKind::VShaped: return "v_shaped";
    default: return "other";
  }
}

double vIndex(const std::vector<double>& y, const std::vector<double>& z, const std::vector<double>& w,
              double extent_y, double extent_z) {
  // Weighted least squares z = a + b (y - ybar) + c (y - ybar)^2; V-index = -c (extent_y/2)^2 / extent_z.
  // A downward-facing parabola (apex up, arms trailing down: Horio & Kuroki's cluster, the
  // paper's Fig. 5) spanning its bounding box gives 1; a filled box or a vertical strand gives 0;
  // a cup (U) is negative.
  double sw = 0, sy = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    sw += w[i];
    sy += w[i] * y[i];
  }
  if (sw <= 0) return 0.0;
  double ybar = sy / sw;
  // Normal equations in (1, u, u^2), u = y - ybar.
  double m[3][3] = {}, r[3] = {};
  for (std::size_t i = 0; i < y.size(); ++i) {
    double u = y[i] - ybar, f[3] = {1.0, u, u * u};
    for (int a = 0; a < 3; ++a) {
      r[a] += w[i] * f[a] * z[i];
      for (int b = 0; b < 3; ++b) m[a][b] += w[i] * f[a] * f[b];
    }
  }
  // Solve by Cramer's rule for c (3x3, well scaled enough at cluster sizes).
  auto det3 = [](double q[3][3]) {
    return q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0]) +
           q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
  };
  double d = det3(m);
  double scale = m[0][0] * m[1][1] * m[2][2];
  if (!(std::fabs(d) > 1e-12 * std::fabs(scale)) || extent_z <= 0) return 0.0;
  double mc[3][3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) mc[a][b] = (b == 2) ? r[a] : m[a][b];
  double c = det3(mc) / d;
  return -c * (extent_y / 2) * (extent_y / 2) / extent_z;
}

std::vector<Cluster> findClusters(const std::vector<double>& frame, const FieldGrid& g, int row_begin, int row_end,
                                  double threshold, const ClusterSettings& s, std::vector<int>* labels) {
  const int ny = g.ny;
  if (labels) labels->assign(frame.size(), -1);
  row_begin = std::max(0, row_begin);
  row_end = std::min(g.nz, row_end);
  std::vector<int> label(frame.size(), -1);
  std::vector<Cluster> out;
  std::vector<int> stack, members;
  const double dy = g.dy(), dz = g.dz(), cellArea = dy * dz;
  for (int iz0 = row_begin; iz0 < row_end; ++iz0) {
    for (int iy0 = 0; iy0 < ny; ++iy0) {
      int start = iz0 * ny + iy0;
      if (label[start] >= 0 || !(frame[start] > threshold)) continue;
      // Flood fill (iterative DFS) of one component.
      members.clear();
      stack.assign(1, start);
      label[start] = 0;
      while (!stack.empty()) {
        int cell = stack.back();
        stack.pop_back();
        members.push_back(cell);
        int iz = cell / ny, iy = cell % ny;
        for (int dzi = -1; dzi <= 1; ++dzi) {
          for (int dyi = -1; dyi <= 1; ++dyi) {
            if (dzi == 0 && dyi == 0) continue;
            if (s.connectivity == 4 && dzi != 0 && dyi != 0) continue;
            int jz = iz + dzi, jy = iy + dyi;
            if (jz < row_begin || jz >= row_end || jy < 0 || jy >= ny) continue;
            int n = jz * ny + jy;
            if (label[n] >= 0 || !(frame[n] > threshold)) continue;
            label[n] = 0;
            stack.push_back(n);
          }
        }
      }
      if (static_cast<int>(members.size()) < s.min_cells) continue;
      if (labels)
        for (int cell : members) (*labels)[cell] = static_cast<int>(out.size());
      Cluster c;
      c.cells = static_cast<int>(members.size());
      c.area = c.cells * cellArea;
      int ymin = ny, ymax = -1, zmin = g.nz, zmax = -1;
      double sw = 0, swy = 0, swz = 0, swall = 0;
      std::vector<double> ys, zs, ws;
      ys.reserve(members.size());
      zs.reserve(members.size());
      ws.reserve(members.size());
      const double band = s.wall_band * g.width;
      for (int cell : members) {
        int iz = cell / ny, iy = cell % ny;
        double y = (iy + 0.5) * dy, z = (iz + 0.5) * dz, w = frame[cell];
        ymin = std::min(ymin, iy);
        ymax = std::max(ymax, iy);
        zmin = std::min(zmin, iz);
        zmax = std::max(zmax, iz);
        sw += w;
        swy += w * y;
        swz += w * z;
        if (y < band || y > g.width - band) swall += w;
        if (iy == 0 || iy == ny - 1) c.touches_wall = true;
        ys.push_back(y);
        zs.push_back(z);
        ws.push_back(w);
      }
      c.solids = sw * cellArea;
      c.y_centroid = swy / sw;
      c.z_centroid = swz / sw;
      c.y_over_w = c.y_centroid / g.width;
      c.wall_share = swall / sw;
      c.columns = ymax - ymin + 1;
      c.rows = zmax - zmin + 1;
      c.extent_y = c.columns * dy;
      c.extent_z = c.rows * dz;
      c.aspect = c.extent_z / c.extent_y;
      c.v_index = c.columns >= 3 ? vIndex(ys, zs, ws, c.extent_y, c.extent_z) : 0.0;
      if (c.wall_share >= s.wall_share_min && c.extent_z >= c.extent_y)
        c.kind = ClusterKind::WallStrand;
      else if (c.wall_share < s.wall_share_min && std::fabs(c.y_over_w - 0.5) <= s.central_band && c.columns >= 3 &&
               c.v_index >= s.v_index_min)
        c.kind = ClusterKind::VShaped;
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace riser::analysis
