#pragma once
//! Clusters: connected regions of cells whose solid fraction exceeds a threshold in one
//! [z, y] snapshot, with the descriptors of docs/ANALYSIS.md (area, solids, centroid, near-wall
//! share, extents, the V-index shape measure and a wall-strand / V-shaped / other class).
#include <string>
#include <vector>

#include "analysis/Settings.hpp"

namespace riser::analysis {

//! The field grid: frame[iz * ny + iy], cell centres y = (iy + 1/2) dy, z = (iz + 1/2) dz.
struct FieldGrid {
  int ny = 0, nz = 0;
  double width = 0.0;   // [m] W
  double height = 0.0;  // [m] L
  double dy() const { return width / ny; }
  double dz() const { return height / nz; }
};

enum class ClusterKind { WallStrand, VShaped, Other };
const char* kindName(ClusterKind k);

struct Cluster {
  int cells = 0;
  double area = 0.0;        // [m^2] cells * dy * dz
  double solids = 0.0;      // [m^2] sum of c * dy * dz: solids volume per metre of depth
  double y_centroid = 0.0;  // [m] solids-weighted
  double z_centroid = 0.0;  // [m] solids-weighted
  double y_over_w = 0.0;    // [-] y_centroid / W
  double wall_share = 0.0;  // [-] share of the solids in near-wall cells
  bool touches_wall = false;
  int columns = 0, rows = 0;    // bounding box in cells
  double extent_y = 0.0;        // [m] columns * dy
  double extent_z = 0.0;        // [m] rows * dz
  double aspect = 0.0;          // [-] extent_z / extent_y
  double v_index = 0.0;         // [-] see docs/ANALYSIS.md; 0 when columns < 3
  ClusterKind kind = ClusterKind::Other;
};

//! Labels clusters in rows [row_begin, row_end) of one frame. Cells with c > threshold belong to a
//! cluster; neighbours are the 4 edge neighbours, plus the 4 corner neighbours for connectivity 8.
//! labels (optional): per cell of the frame, the index of its cluster in the result, else -1.
std::vector<Cluster> findClusters(const std::vector<double>& frame, const FieldGrid& grid, int row_begin,
                                  int row_end, double threshold, const ClusterSettings& settings,
                                  std::vector<int>* labels = nullptr);

//! The V-index alone, from cell lists (used by findClusters; exposed for tests).
double vIndex(const std::vector<double>& y, const std::vector<double>& z, const std::vector<double>& w,
              double extent_y, double extent_z);

}  // namespace riser::analysis
