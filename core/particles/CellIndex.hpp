#pragma once
//! The collision cell of a position, and the sort's classification of a new position: the one
//! pair of functions the move kernel (fused into its pass) and the sort's own pass
//! (Simulation::classifyForSort) both use, so the two cannot diverge.
#include <cstdint>
#include <vector>

namespace riser {

// Cell index from a position; invDy = 1/dy (a multiply, not a divide, in the hot loops).
// Clamped in double before the conversion (the same cell as clamping the truncated index), so
// that a non-finite position, which the step reports afterwards, is never converted to int
// (undefined behaviour): the comparisons send NaN to cell 0.
inline int cellOf(double y, double z, double invDy, double invDz, int ny, int nz) {
  double fj = y * invDy, fk = z * invDz;
  fj = fj >= 0.0 ? fj : 0.0;
  fk = fk >= 0.0 ? fk : 0.0;
  fj = fj <= ny - 1 ? fj : ny - 1;
  fk = fk <= nz - 1 ? fk : nz - 1;
  return static_cast<int>(fk) * ny + static_cast<int>(fj);
}

//! The collision-cell index of the particle store, the sort's state (Simulation::sortIntoCells,
//! CellIndex.cpp): after a sort, particles [start[c], start[c+1]) are in cell c. Kept across steps
//! (the scratch is reused, and the move reads `start` for each particle's force cell).
struct CellIndex {
  std::vector<std::int32_t> cell;      // per particle: collision cell after the move, -1 if gone
  std::vector<std::int32_t> source;    // per sorted slot: the particle's index before the sort
  std::vector<std::int32_t> start;     // cells + 1 offsets
  std::vector<std::int32_t> count;     // per cell
  std::vector<std::int32_t> next;      // counting-sort scratch
  std::vector<std::int32_t> newCount;  // per cell (+1: the departed), filled by the move or classifyForSort
  // The threaded move's particle ranges (rangeBounds, tasks + 1) whose per-cell counts it left
  // in Simulation::taskCounts_: the sort uses them instead of counting again.
  std::vector<std::size_t> rangeBounds;
  bool rangesFromMove = false;
  struct Classified {
    bool finite = true;  // every position finite (else the sort's own pass names the particle)
    std::int64_t top = 0, bottom = 0;
  } classified;
};

//! Boundaries b[0] = 0 <= b[1] <= ... <= b[tasks] = cells of `tasks` contiguous cell ranges with
//! about equal numbers of sorted particles (start: the CellIndex offsets), for the threaded
//! phases: which task does a cell never changes a result, only the load balance.
std::vector<int> balancedCellRanges(const std::vector<std::int32_t>& start, int cells, int tasks);

//! The sort's classification of a position: `departed` (the slot after the last cell) for a
//! particle out through the top (z > L) or the bottom (z < 0), counted in top / bottom; else its
//! collision cell. No branch: departures are a few per step.
[[gnu::always_inline]] inline int classifyPosition(double y, double z, double L, double invDy, double invDz, int ny,
                                                   int nz, int departed, std::int64_t& top, std::int64_t& bottom) {
  const bool above = z > L, below = z < 0.0;
  top += above;
  bottom += below;
  return (above || below) ? departed : cellOf(y, z, invDy, invDz, ny, nz);
}

}  // namespace riser
