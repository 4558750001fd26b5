// Cluster labelling of drawn shapes with known answers: counts under 4- and 8-connectivity,
// areas, solids, centroids, near-wall share, extents, the V-index and the classification.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analysis/Clusters.hpp"

using namespace riser::analysis;

namespace {

// 20 x 40 square cells of 10 mm: W = 0.2 m, L = 0.4 m.
FieldGrid grid() {
  FieldGrid g;
  g.ny = 20;
  g.nz = 40;
  g.width = 0.2;
  g.height = 0.4;
  return g;
}

std::vector<double> drawing() {
  FieldGrid g = grid();
  std::vector<double> f(static_cast<std::size_t>(g.nz) * g.ny, 0.0);
  auto set = [&](int iz, int iy, double v) { f[iz * g.ny + iy] = v; };
  for (int iz = 5; iz < 25; ++iz)  // wall strand, left wall, 2 x 20 cells at c = 0.6
    for (int iy = 0; iy < 2; ++iy) set(iz, iy, 0.6);
  for (int dx = -5; dx <= 5; ++dx) {  // inverted V (apex up) centred on column 10, arms 2 cells thick
    set(35 - std::abs(dx), 10 + dx, 1.0);
    set(34 - std::abs(dx), 10 + dx, 1.0);
  }
  for (int iz = 12; iz < 14; ++iz)  // horizontal bar 8 x 2
    for (int iy = 6; iy < 14; ++iy) set(iz, iy, 1.0);
  for (int iz = 2; iz < 5; ++iz)  // 3 x 3 blob
    for (int iy = 14; iy < 17; ++iy) set(iz, iy, 1.0);
  set(0, 18, 1.0);  // two cells touching only at a corner
  set(1, 19, 1.0);
  return f;
}

const Cluster* near(const std::vector<Cluster>& cs, double y, double z) {
  const Cluster* best = nullptr;
  double d = 1e9;
  for (const auto& c : cs) {
    double e = std::hypot(c.y_centroid - y, c.z_centroid - z);
    if (e < d) {
      d = e;
      best = &c;
    }
  }
  return best;
}

}  // namespace

TEST(Clusters, CountsDependOnConnectivity) {
  ClusterSettings s;
  s.connectivity = 8;
  EXPECT_EQ(findClusters(drawing(), grid(), 0, 40, 0.5, s).size(), 5u);
  s.connectivity = 4;
  EXPECT_EQ(findClusters(drawing(), grid(), 0, 40, 0.5, s).size(), 6u);
}

TEST(Clusters, ThresholdIsStrict) {
  ClusterSettings s;
  // c = 0.6 in the strand: at threshold 0.6 the strand is not a cluster.
  EXPECT_EQ(findClusters(drawing(), grid(), 0, 40, 0.6, s).size(), 4u);
}

TEST(Clusters, RowWindowCutsShapes) {
  ClusterSettings s;
  // Rows [10, 30): strand rows 10..24 and the bar; the V (29..35) keeps only row 29 (its arm ends).
  auto cs = findClusters(drawing(), grid(), 10, 30, 0.5, s);
  ASSERT_EQ(cs.size(), 4u);  // strand, bar, the two arm ends of the V (row 29: columns 5 and 15)
  const Cluster* strand = near(cs, 0.01, 0.17);
  ASSERT_NE(strand, nullptr);
  EXPECT_EQ(strand->cells, 30);
}

TEST(Clusters, WallStrandDescriptors) {
  ClusterSettings s;
  auto cs = findClusters(drawing(), grid(), 0, 40, 0.5, s);
  const Cluster* c = near(cs, 0.01, 0.15);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->cells, 40);
  EXPECT_NEAR(c->area, 40 * 1e-4, 1e-12);
  EXPECT_NEAR(c->solids, 40 * 0.6 * 1e-4, 1e-12);
  EXPECT_NEAR(c->y_centroid, 0.010, 1e-12);
  EXPECT_NEAR(c->y_over_w, 0.05, 1e-12);
  EXPECT_NEAR(c->z_centroid, 0.150, 1e-12);  // rows 5..24, centres 0.055..0.245
  EXPECT_NEAR(c->wall_share, 1.0, 1e-12);
  EXPECT_TRUE(c->touches_wall);
  EXPECT_EQ(c->columns, 2);
  EXPECT_EQ(c->rows, 20);
  EXPECT_NEAR(c->aspect, 10.0, 1e-12);
  EXPECT_EQ(c->v_index, 0.0);  // fewer than 3 columns
  EXPECT_EQ(c->kind, ClusterKind::WallStrand);
}

TEST(Clusters, InvertedVIsVShaped) {
  ClusterSettings s;
  auto cs = findClusters(drawing(), grid(), 0, 40, 0.5, s);
  const Cluster* c = near(cs, 0.105, 0.32);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->cells, 22);
  EXPECT_NEAR(c->y_over_w, 0.525, 1e-12);  // symmetric about column 10 (centre 0.105 m)
  EXPECT_NEAR(c->wall_share, 0.0, 1e-12);
  EXPECT_FALSE(c->touches_wall);
  EXPECT_EQ(c->columns, 11);
  EXPECT_EQ(c->rows, 7);
  // Straight arms (a Lambda): the least-squares parabola gives about 0.8 (docs/ANALYSIS.md).
  EXPECT_GT(c->v_index, 0.6);
  EXPECT_LT(c->v_index, 1.0);
  EXPECT_EQ(c->kind, ClusterKind::VShaped);
}

TEST(Clusters, BarAndBlobAreOther) {
  ClusterSettings s;
  auto cs = findClusters(drawing(), grid(), 0, 40, 0.5, s);
  const Cluster* bar = near(cs, 0.10, 0.13);
  ASSERT_NE(bar, nullptr);
  EXPECT_EQ(bar->cells, 16);
  EXPECT_NEAR(bar->v_index, 0.0, 1e-9);  // filled rectangle: no curvature
  EXPECT_EQ(bar->kind, ClusterKind::Other);
  const Cluster* blob = near(cs, 0.155, 0.035);
  ASSERT_NE(blob, nullptr);
  EXPECT_EQ(blob->cells, 9);
  EXPECT_NEAR(blob->y_centroid, 0.155, 1e-12);
  EXPECT_NEAR(blob->z_centroid, 0.035, 1e-12);
  EXPECT_NEAR(blob->v_index, 0.0, 1e-9);
  EXPECT_EQ(blob->kind, ClusterKind::Other);
}

TEST(Clusters, VIndexOfExactParabolaAndCup) {
  // z = 1 - (u / 0.5)^2 on u in [-0.5, 0.5]: extent_y = 1, extent_z = 1, V-index = 1.
  std::vector<double> y, z, w;
  for (int i = 0; i <= 200; ++i) {
    double u = -0.5 + i / 200.0;
    y.push_back(u + 3.0);
    z.push_back(1.0 - 4 * u * u);
    w.push_back(1.0);
  }
  EXPECT_NEAR(vIndex(y, z, w, 1.0, 1.0), 1.0, 1e-9);
  for (auto& v : z) v = 1.0 - v;  // a cup
  EXPECT_NEAR(vIndex(y, z, w, 1.0, 1.0), -1.0, 1e-9);
}

TEST(Clusters, PartialWallShare) {
  // A 4-column bar touching the left wall: columns 0..3, wall band 0.1 W = 20 mm -> columns 0, 1.
  FieldGrid g = grid();
  std::vector<double> f(static_cast<std::size_t>(g.nz) * g.ny, 0.0);
  for (int iy = 0; iy < 4; ++iy) f[20 * g.ny + iy] = iy < 2 ? 1.0 : 3.0;
  ClusterSettings s;
  auto cs = findClusters(f, g, 0, 40, 0.5, s);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_NEAR(cs[0].wall_share, 2.0 / 8.0, 1e-12);
  EXPECT_EQ(cs[0].kind, ClusterKind::Other);  // wider than tall and mostly away from the wall
}
