#include "analysis/Filter.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "analysis/Metrics.hpp"
#include "core/util/Errors.hpp"

namespace riser::analysis {

namespace {

// Cells per box along one direction of n cells of size d, or 0 when the box is not a whole number
// of cells or the direction not a whole number of boxes.
int cellsPerBox(double box, int n, double d) {
  const double k = std::round(box / d);
  if (!(k >= 1 && k <= n) || std::fabs(k * d - box) > 1e-6 * box) return 0;
  const int ki = static_cast<int>(k);
  return n % ki == 0 ? ki : 0;
}

// The box sizes nearest `box` that a direction of n cells of size d refines: the largest below
// and the smallest above (one of them when the other does not exist).
std::vector<double> nearestSizes(double box, int n, double d) {
  double below = 0, above = 0;
  for (int k = 1; k <= n; ++k) {
    if (n % k) continue;
    const double size = k * d;
    if (size <= box * (1 + 1e-6)) below = size;
    if (size >= box * (1 - 1e-6) && above == 0) above = size;
  }
  std::vector<double> out;
  if (below > 0) out.push_back(below);
  if (above > 0 && std::fabs(above - below) > 1e-9 * box) out.push_back(above);
  return out;
}

std::string mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", metres * 1e3);
  return buf;
}

}  // namespace

std::string boxText(double width, double height) { return mm(width) + " x " + mm(height) + " mm"; }

FilterFit fitFilter(const FilterBox& filter, int ny, int nz, double width, double height) {
  FilterFit f;
  const double dy = width / ny, dz = height / nz;
  f.cells.y = cellsPerBox(filter.width, ny, dy);
  f.cells.z = cellsPerBox(filter.height, nz, dz);
  f.fits = f.cells.y > 0 && f.cells.z > 0;
  if (f.fits) return f;
  std::string nearest;
  for (double wy : nearestSizes(filter.width, ny, dy))
    for (double wz : nearestSizes(filter.height, nz, dz))
      nearest += (nearest.empty() ? "" : ", ") + boxText(wy, wz);
  char channel[64];
  std::snprintf(channel, sizeof channel, "%g x %g m", width, height);
  f.problem = "the box " + boxText(filter.width, filter.height) + " is not a whole number of solver cells (" +
              boxText(dy, dz) + ": " + std::to_string(ny) + " x " + std::to_string(nz) + " cells over the " + channel +
              " channel) in each direction with a whole number of boxes across and along the channel; nearest boxes "
              "this grid refines: " + nearest;
  f.cells = {};
  return f;
}

BoxCells analysisBox(const FilterBox& filter, int ny, int nz, double width, double height, const std::string& origin) {
  const FilterFit f = fitFilter(filter, ny, nz, width, height);
  if (f.fits) return f.cells;
  if (filter.given) throw SceneError(origin, "/analysis/filter", f.problem);
  return {};
}

std::vector<double> sumOntoBoxes(const std::vector<double>& frame, int ny, int nz, BoxCells b, bool mean) {
  const int my = ny / b.y, mz = nz / b.z;
  std::vector<double> out(static_cast<std::size_t>(my) * mz, 0.0);
  for (int iz = 0; iz < mz * b.z; ++iz)
    for (int iy = 0; iy < my * b.y; ++iy) out[(iz / b.z) * my + iy / b.y] += frame[iz * ny + iy];
  if (mean)
    for (double& v : out) v /= b.y * b.z;
  return out;
}

BoxStatistics boxStatistics(const std::vector<std::vector<double>>& frames, const std::vector<std::vector<double>>& counts,
                            int ny, int nz, double height, const DevelopedRegion& developed, BoxCells b) {
  const int my = ny / b.y;
  const auto [rb, re] = developedRows(nz / b.z, height, developed);
  BoxStatistics out;
  if (re <= rb || frames.empty()) return out;
  std::vector<std::vector<double>> c, n;
  for (std::size_t t = 0; t < frames.size(); ++t) {
    c.push_back(sumOntoBoxes(frames[t], ny, nz, b, true));
    n.push_back(sumOntoBoxes(counts[t], ny, nz, b, false));
  }
  const std::size_t boxes = static_cast<std::size_t>(re - rb) * my;
  long double sum = 0, sumN = 0;
  for (std::size_t t = 0; t < c.size(); ++t)
    for (int iz = rb; iz < re; ++iz)
      for (int iy = 0; iy < my; ++iy) sum += c[t][iz * my + iy], sumN += n[t][iz * my + iy];
  const double meanC = static_cast<double>(sum / (boxes * c.size()));
  const double kappa = sumN > 0 ? static_cast<double>(sum / sumN) : 0.0;
  long double var = 0, excess = 0;
  for (std::size_t t = 0; t < c.size(); ++t) {
    long double st = 0, mt = 0;
    for (int iz = rb; iz < re; ++iz)
      for (int iy = 0; iy < my; ++iy) {
        const double v = c[t][iz * my + iy];
        st += (v - meanC) * (v - meanC);
        mt += v;
      }
    var += st / boxes;
    excess += st / boxes - kappa * (mt / boxes);
  }
  var /= c.size();
  excess /= c.size();
  if (meanC > 0 && kappa > 0) {
    out.excess_relative = std::sqrt(std::max(static_cast<double>(excess), 0.0)) / meanC;
    out.dispersion_index = static_cast<double>(var) / (kappa * meanC);
  }
  return out;
}

}  // namespace riser::analysis
