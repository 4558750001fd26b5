#pragma once
//! What clusters do between snapshots, and how fast gas and particles move in and behind them
//! (docs/ANALYSIS.md, "Cluster dynamics"): the tests of the paper's "clusters grow, coalesce,
//! vanish, and dense ones slide down the wall" and "gas and particle velocity are reduced in
//! clusters and their wakes" as numbers over every developed snapshot, not one picture.
//!
//! Tracking: clusters of consecutive snapshots are linked when they share a cell. A cluster with
//! no predecessor is born, one with two or more is a merger; one with no successor vanished, one
//! with two or more split; a one-to-one link is a continuation, whose centroid displacement over
//! the frame interval is the cluster's velocity and whose area ratio its growth. A cluster that
//! moves more than its own length between frames (dilute ones rising with the gas) is seen as a
//! vanishing and a birth: the frame interval bounds what is tracked.
//!
//! Velocities: per developed cell and snapshot, cluster cells (of findClusters), wake cells (not
//! in a cluster, within `wake_rows` rows above a cluster cell of the same column: downstream of
//! the rising gas, and behind every cluster, which all fall relative to the gas) and the dilute
//! rest. Gas u_z is averaged over cells, the particles' v_z weighted by their count per cell.
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Clusters.hpp"

namespace riser::analysis {

struct ClusterDynamics {
  long long pairs = 0;  // consecutive snapshot pairs
  long long continued = 0, merged = 0, split = 0, born = 0, vanished = 0;
  long long wall_tracked = 0;         // continuations of clusters touching a wall
  double wall_vz = 0.0;               // [m/s] their solids-weighted mean centroid velocity (< 0: down)
  double wall_descending_share = 0.0; // [-] share of them moving down
  double growth_log_mean = 0.0;       // [-] mean ln(area ratio) per frame interval over continuations
  double frame_interval = 0.0;        // [s] mean time between the paired snapshots
  // Velocities [m/s] over the developed snapshots; *_cells: cell-snapshots of each kind.
  double gas_uz_cluster = 0.0, gas_uz_wake = 0.0, gas_uz_dilute = 0.0;
  double part_vz_cluster = 0.0, part_vz_wake = 0.0, part_vz_dilute = 0.0;
  long long cluster_cells = 0, wake_cells = 0, dilute_cells = 0;
};

//! The metrics cache's form: every field under its own name (one table in ClusterDynamics.cpp).
nlohmann::json toJson(const ClusterDynamics& d);
ClusterDynamics dynamicsFromJson(const nlohmann::json& j);

//! Accumulates over a sequence of developed snapshots; finish() turns the sums into means.
class ClusterDynamicsBuilder {
 public:
  ClusterDynamicsBuilder(const FieldGrid& grid, int row_begin, int row_end, int wake_rows = 2)
      : g_(grid), rb_(row_begin), re_(row_end), wakeRows_(wake_rows) {}
  //! One snapshot at time t: its clusters and labels (findClusters), and the gas u_z, particle
  //! v_z and particle count frames (any may be empty: then its velocities are not accumulated).
  void add(double t, const std::vector<Cluster>& clusters, const std::vector<int>& labels,
           const std::vector<double>& gasUz, const std::vector<double>& partVz, const std::vector<double>& count);
  ClusterDynamics finish() const;

 private:
  FieldGrid g_;
  int rb_, re_, wakeRows_;
  bool havePrev_ = false;
  double tPrev_ = 0.0;
  std::vector<Cluster> prev_;
  std::vector<int> prevLabels_;
  ClusterDynamics d_;
  double sumInterval_ = 0.0, sumGrowth_ = 0.0, sumWallVzW_ = 0.0, sumWallW_ = 0.0;
  long long wallDown_ = 0;
  double gas_[3] = {0, 0, 0}, part_[3] = {0, 0, 0}, partW_[3] = {0, 0, 0};
  long long cells_[3] = {0, 0, 0}, gasCells_[3] = {0, 0, 0};
};

}  // namespace riser::analysis
