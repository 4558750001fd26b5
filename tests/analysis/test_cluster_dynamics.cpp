// Cluster tracking between snapshots and the velocities in and behind clusters
// (analysis/ClusterDynamics.hpp), on hand-made frames whose answers are known exactly: a block
// sliding down the wall one cell per frame, two blocks that merge, one that vanishes, one born,
// one that splits, and gas and particle fields slower in and above the clusters.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/ClusterDynamics.hpp"

using namespace riser::analysis;

namespace {

const FieldGrid kGrid{10, 40, 0.08, 0.8};  // dy = 8 mm, dz = 20 mm
const double kDt = 0.05;

struct Frame {
  std::vector<double> c = std::vector<double>(kGrid.ny * kGrid.nz, 0.01);
  void block(int y0, int y1, int z0, int z1, double v = 0.2) {
    for (int iz = z0; iz < z1; ++iz)
      for (int iy = y0; iy < y1; ++iy) c[iz * kGrid.ny + iy] = v;
  }
};

void add(ClusterDynamicsBuilder& b, int k, const Frame& f, const std::vector<double>& gas = {},
         const std::vector<double>& part = {}, const std::vector<double>& count = {}) {
  ClusterSettings s;
  s.min_cells = 1;
  std::vector<int> labels;
  auto cl = findClusters(f.c, kGrid, 0, kGrid.nz, 0.1, s, &labels);
  b.add(k * kDt, cl, labels, gas, part, count);
}

}  // namespace

TEST(ClusterDynamics, ABlockSlidingDownTheWallIsOneContinuingClusterAtMinusDzPerFrame) {
  ClusterDynamicsBuilder b(kGrid, 0, kGrid.nz);
  for (int k = 0; k < 6; ++k) {
    Frame f;
    f.block(0, 2, 30 - k, 34 - k);  // at the wall y = 0, four rows, one row lower each frame
    add(b, k, f);
  }
  const ClusterDynamics d = b.finish();
  EXPECT_EQ(d.pairs, 5);
  EXPECT_EQ(d.continued, 5);
  EXPECT_EQ(d.born + d.vanished + d.merged + d.split, 0);
  EXPECT_EQ(d.wall_tracked, 5);
  EXPECT_NEAR(d.wall_vz, -kGrid.dz() / kDt, 1e-12);  // -0.4 m/s
  EXPECT_DOUBLE_EQ(d.wall_descending_share, 1.0);
  EXPECT_NEAR(d.growth_log_mean, 0.0, 1e-15);
  EXPECT_NEAR(d.frame_interval, kDt, 1e-15);
}

TEST(ClusterDynamics, MergersSplitsBirthsAndVanishingsAreCountedByOverlap) {
  ClusterDynamicsBuilder b(kGrid, 0, kGrid.nz);
  Frame f0;  // two blocks side by side with a gap, and a lone one
  f0.block(2, 4, 10, 14);
  f0.block(5, 7, 10, 14);
  f0.block(2, 4, 30, 32);
  add(b, 0, f0);
  Frame f1;  // the pair merged (the gap filled), the lone one gone, a new one far away
  f1.block(2, 7, 10, 14);
  f1.block(7, 9, 20, 22);
  add(b, 1, f1);
  Frame f2;  // the merged block split in two again; the new one continues and doubles
  f2.block(2, 4, 10, 14);
  f2.block(5, 7, 10, 14);
  f2.block(7, 9, 20, 24);
  add(b, 2, f2);
  const ClusterDynamics d = b.finish();
  EXPECT_EQ(d.pairs, 2);
  EXPECT_EQ(d.merged, 1);
  EXPECT_EQ(d.vanished, 1);
  EXPECT_EQ(d.born, 1);
  EXPECT_EQ(d.split, 1);
  EXPECT_EQ(d.continued, 1);
  EXPECT_NEAR(d.growth_log_mean, std::log(2.0), 1e-12);
  EXPECT_EQ(d.wall_tracked, 0);
}

TEST(ClusterDynamics, GasAndParticleVelocitiesInClustersWakesAndTheDiluteRest) {
  ClusterDynamicsBuilder b(kGrid, 0, kGrid.nz, 2);
  Frame f;
  f.block(3, 5, 10, 12);  // rows 10-11; wake rows 12-13 in columns 3-4
  const int n = kGrid.ny * kGrid.nz;
  std::vector<double> gas(n, 6.0), part(n, 2.0), count(n, 1.0);
  for (int iz = 0; iz < kGrid.nz; ++iz)
    for (int iy = 0; iy < kGrid.ny; ++iy) {
      const int c = iz * kGrid.ny + iy;
      if (iz >= 10 && iz < 12 && iy >= 3 && iy < 5) gas[c] = 1.0, part[c] = -0.5, count[c] = 10.0;
      if (iz >= 12 && iz < 14 && iy >= 3 && iy < 5) gas[c] = 3.0, part[c] = 0.5, count[c] = 2.0;
    }
  add(b, 0, f, gas, part, count);
  const ClusterDynamics d = b.finish();
  EXPECT_EQ(d.cluster_cells, 4);
  EXPECT_EQ(d.wake_cells, 4);
  EXPECT_EQ(d.dilute_cells, n - 8);
  EXPECT_DOUBLE_EQ(d.gas_uz_cluster, 1.0);
  EXPECT_DOUBLE_EQ(d.gas_uz_wake, 3.0);
  EXPECT_DOUBLE_EQ(d.gas_uz_dilute, 6.0);
  EXPECT_DOUBLE_EQ(d.part_vz_cluster, -0.5);
  EXPECT_DOUBLE_EQ(d.part_vz_wake, 0.5);
  EXPECT_DOUBLE_EQ(d.part_vz_dilute, 2.0);
  // The cache form keeps every field.
  const ClusterDynamics back = dynamicsFromJson(toJson(d));
  EXPECT_EQ(toJson(back), toJson(d));
}
