#include "analysis/ClusterDynamics.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

namespace riser::analysis {

namespace {
struct Field {
  const char* name;
  long long ClusterDynamics::*i = nullptr;
  double ClusterDynamics::*d = nullptr;
};
const Field kFields[] = {
    {"pairs", &ClusterDynamics::pairs},
    {"continued", &ClusterDynamics::continued},
    {"merged", &ClusterDynamics::merged},
    {"split", &ClusterDynamics::split},
    {"born", &ClusterDynamics::born},
    {"vanished", &ClusterDynamics::vanished},
    {"wall_tracked", &ClusterDynamics::wall_tracked},
    {"wall_vz", nullptr, &ClusterDynamics::wall_vz},
    {"wall_descending_share", nullptr, &ClusterDynamics::wall_descending_share},
    {"growth_log_mean", nullptr, &ClusterDynamics::growth_log_mean},
    {"frame_interval", nullptr, &ClusterDynamics::frame_interval},
    {"gas_uz_cluster", nullptr, &ClusterDynamics::gas_uz_cluster},
    {"gas_uz_wake", nullptr, &ClusterDynamics::gas_uz_wake},
    {"gas_uz_dilute", nullptr, &ClusterDynamics::gas_uz_dilute},
    {"part_vz_cluster", nullptr, &ClusterDynamics::part_vz_cluster},
    {"part_vz_wake", nullptr, &ClusterDynamics::part_vz_wake},
    {"part_vz_dilute", nullptr, &ClusterDynamics::part_vz_dilute},
    {"cluster_cells", &ClusterDynamics::cluster_cells},
    {"wake_cells", &ClusterDynamics::wake_cells},
    {"dilute_cells", &ClusterDynamics::dilute_cells},
};
}  // namespace

nlohmann::json toJson(const ClusterDynamics& d) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : kFields) {
    if (f.i) j[f.name] = d.*f.i;
    else j[f.name] = d.*f.d;
  }
  return j;
}

ClusterDynamics dynamicsFromJson(const nlohmann::json& j) {
  ClusterDynamics d;
  for (const auto& f : kFields) {
    if (f.i) d.*f.i = j.at(f.name).get<long long>();
    else d.*f.d = j.at(f.name).get<double>();
  }
  return d;
}

void ClusterDynamicsBuilder::add(double t, const std::vector<Cluster>& clusters, const std::vector<int>& labels,
                                 const std::vector<double>& gasUz, const std::vector<double>& partVz,
                                 const std::vector<double>& count) {
  const int ny = g_.ny;
  // Links to the previous snapshot: the (previous, current) label pairs that share a cell.
  if (havePrev_ && t > tPrev_) {
    std::set<std::pair<int, int>> links;
    for (int iz = rb_; iz < re_; ++iz)
      for (int iy = 0; iy < ny; ++iy) {
        const int c = iz * ny + iy, a = prevLabels_[c], b = labels[c];
        if (a >= 0 && b >= 0) links.insert({a, b});
      }
    std::vector<int> succ(prev_.size(), 0), pred(clusters.size(), 0), only(prev_.size(), -1);
    for (const auto& [a, b] : links) {
      ++succ[a];
      ++pred[b];
      only[a] = b;
    }
    const double dt = t - tPrev_;
    ++d_.pairs;
    sumInterval_ += dt;
    for (std::size_t a = 0; a < prev_.size(); ++a) {
      if (succ[a] == 0) ++d_.vanished;
      if (succ[a] >= 2) ++d_.split;
      if (succ[a] == 1 && pred[only[a]] == 1) {
        const Cluster &p = prev_[a], &q = clusters[only[a]];
        ++d_.continued;
        sumGrowth_ += std::log(q.area / p.area);
        if (p.touches_wall) {
          const double vz = (q.z_centroid - p.z_centroid) / dt;
          ++d_.wall_tracked;
          sumWallVzW_ += p.solids * vz;
          sumWallW_ += p.solids;
          wallDown_ += vz < 0;
        }
      }
    }
    for (std::size_t b = 0; b < clusters.size(); ++b) {
      if (pred[b] == 0) ++d_.born;
      if (pred[b] >= 2) ++d_.merged;
    }
  }
  // Cell kinds: 0 cluster, 1 wake (within wakeRows_ rows above a cluster cell, same column), 2 dilute.
  const bool haveGas = !gasUz.empty(), havePart = !partVz.empty() && !count.empty();
  for (int iy = 0; iy < ny; ++iy) {
    int sinceCluster = wakeRows_ + 1;  // rows since the last cluster cell below, in this column
    for (int iz = rb_; iz < re_; ++iz) {
      const int c = iz * ny + iy;
      int kind;
      if (labels[c] >= 0) {
        kind = 0;
        sinceCluster = 0;
      } else {
        ++sinceCluster;
        kind = sinceCluster <= wakeRows_ ? 1 : 2;
      }
      ++cells_[kind];
      if (haveGas && std::isfinite(gasUz[c])) gas_[kind] += gasUz[c], ++gasCells_[kind];
      if (havePart && count[c] > 0 && std::isfinite(partVz[c])) part_[kind] += count[c] * partVz[c], partW_[kind] += count[c];
    }
  }
  prev_ = clusters;
  prevLabels_ = labels;
  tPrev_ = t;
  havePrev_ = true;
}

ClusterDynamics ClusterDynamicsBuilder::finish() const {
  ClusterDynamics d = d_;
  d.frame_interval = d.pairs > 0 ? sumInterval_ / static_cast<double>(d.pairs) : 0.0;
  d.growth_log_mean = d.continued > 0 ? sumGrowth_ / static_cast<double>(d.continued) : 0.0;
  d.wall_vz = sumWallW_ > 0 ? sumWallVzW_ / sumWallW_ : 0.0;
  d.wall_descending_share = d.wall_tracked > 0 ? static_cast<double>(wallDown_) / static_cast<double>(d.wall_tracked) : 0.0;
  auto mean = [](double s, double n) { return n > 0 ? s / n : 0.0; };
  d.gas_uz_cluster = mean(gas_[0], static_cast<double>(gasCells_[0]));
  d.gas_uz_wake = mean(gas_[1], static_cast<double>(gasCells_[1]));
  d.gas_uz_dilute = mean(gas_[2], static_cast<double>(gasCells_[2]));
  d.part_vz_cluster = mean(part_[0], partW_[0]);
  d.part_vz_wake = mean(part_[1], partW_[1]);
  d.part_vz_dilute = mean(part_[2], partW_[2]);
  d.cluster_cells = cells_[0];
  d.wake_cells = cells_[1];
  d.dilute_cells = cells_[2];
  return d;
}

}  // namespace riser::analysis
