#pragma once
//! The order parameter's filter box on a solver grid (docs/ANALYSIS.md, "Filter"): how many solver
//! cells make one box, whether a grid refines the box at all, and the fields summed onto boxes.
#include <string>
#include <vector>

#include "analysis/Settings.hpp"

namespace riser::analysis {

//! Solver cells per filter box, laterally (y) and axially (z).
struct BoxCells {
  int y = 1, z = 1;
  bool operator==(const BoxCells&) const = default;
};

//! Whether a grid of ny x nz cells over width x height [m] refines `filter`: a whole number of
//! cells per box and of boxes across and along the channel. `problem` says why not, with the
//! nearest boxes that the grid does refine.
struct FilterFit {
  BoxCells cells;
  bool fits = false;
  std::string problem;
};
FilterFit fitFilter(const FilterBox& filter, int ny, int nz, double width, double height);

//! The box the analysis uses on that grid: the filter's when the grid refines it; else, for the
//! default filter, the solver cell (1 x 1); for a given one, SceneError "origin: /analysis/filter: ...".
BoxCells analysisBox(const FilterBox& filter, int ny, int nz, double width, double height, const std::string& origin);

//! A [z][y] frame of ny x nz cells summed onto boxes of b cells, [z / b.z][y / b.y]; mean: divided by
//! the cells per box (solid fraction: the cells are equal), else the sum (simulated-particle counts).
std::vector<double> sumOntoBoxes(const std::vector<double>& frame, int ny, int nz, BoxCells b, bool mean);

//! The relative excess RMS and the dispersion index of developed frames of ny x nz cells over
//! width x height summed onto boxes of b cells, over the boxes whose centres lie in the developed
//! height range (the formulas of docs/ANALYSIS.md, "Order parameter", without their errors).
struct BoxStatistics {
  double excess_relative = 0, dispersion_index = 0;
};
BoxStatistics boxStatistics(const std::vector<std::vector<double>>& frames, const std::vector<std::vector<double>>& counts,
                            int ny, int nz, double height, const DevelopedRegion& developed, BoxCells b);

//! "4 x 20 mm" (four significant digits).
std::string boxText(double width, double height);

}  // namespace riser::analysis
