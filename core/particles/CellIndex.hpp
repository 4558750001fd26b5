#pragma once
//! The collision cells of the particles and the sort that makes them (CellIndex.cpp). The move
//! classifies each new position in its own pass (fused) with the same classifyPosition the sort's
//! own pass uses, so the two cannot diverge, and hands the sort a SortPlan.
#include <cstdint>
#include <vector>

#include "core/particles/ParticleStore.hpp"
#include "core/scene/Scene.hpp"

namespace riser {

class ThreadPool;

// Cell index from a position; invDy = 1/dy (a multiply, not a divide, in the hot loops).
// Clamped in double before the conversion (the same cell as clamping the truncated index), so
// that a non-finite position, which the step reports afterwards, is never converted to int
// (undefined behaviour): the comparisons send NaN to cell 0.
// jMax, kMax: ny - 1 and nz - 1 in double (the vectorised move converts them once, not per particle).
[[gnu::always_inline]] inline int cellOfClamped(double y, double z, double invDy, double invDz, double jMax, double kMax,
                                                int ny) {
  double fj = y * invDy, fk = z * invDz;
  fj = fj >= 0.0 ? fj : 0.0;
  fk = fk >= 0.0 ? fk : 0.0;
  fj = fj <= jMax ? fj : jMax;
  fk = fk <= kMax ? fk : kMax;
  return static_cast<int>(fk) * ny + static_cast<int>(fj);
}
inline int cellOf(double y, double z, double invDy, double invDz, int ny, int nz) {
  return cellOfClamped(y, z, invDy, invDz, ny - 1, nz - 1, ny);
}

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

//! The collision cells: ny x nz cells of dy x dz over a channel of height L (the scene's
//! geometry; the gas has the same cells, core/gas/Coupling.hpp).
struct CellGrid {
  int ny = 0, nz = 0;
  double dy = 0, dz = 0, height = 0;  // [m]
  int cells() const { return ny * nz; }
};
inline CellGrid cellGridOf(const Geometry& g) { return {g.ny, g.nz, g.dy(), g.dz(), g.height}; }

//! The result of the last sort: particles [start[c], start[c+1]) are in collision cell c, count[c]
//! of them. Read by the move (each particle's force cell), the collisions, the deposit of eps and
//! the diagnostics; written only by sortIntoCells.
struct CellIndex {
  std::vector<std::int32_t> start;  // cells + 1 offsets
  std::vector<std::int32_t> count;  // per cell
};

//! The per-particle hand-over from the move (or classifyForSort) to the sort, and the sort's own
//! buffers, reused from step to step (none of it is part of the state).
struct SortBuffers {
  std::vector<std::int32_t> cell;      // per particle: collision cell of its new position, -1 if gone
  std::vector<std::int32_t> newCount;  // per cell (+1: the departed) of the new positions
  std::vector<std::int32_t> source;    // per sorted slot: the particle's index before the sort
  std::vector<std::int32_t> next;      // the serial counting sort's next slot per cell
  ParticleStore doubleBuffer;          // the sort's double buffer: the store in its order before the sort
};

//! What the move tells the sort about the classification it left in SortBuffers::cell / newCount.
//! Made by particles::move (or classifyForSort) and consumed by one sortIntoCells: a value, so a
//! sort can never take another step's ranges.
struct SortPlan {
  bool finite = true;               // every new position finite (else the sort's own pass names it)
  std::int64_t top = 0, bottom = 0; // the particles that left through the top and the bottom
  //! The threaded move's particle ranges [rangeBounds[t], rangeBounds[t+1]) with the per-cell counts
  //! of their new positions (rangeCounts[t], cells long): the sort takes them instead of counting
  //! again. Empty: the sort makes its own ranges.
  std::vector<std::size_t> rangeBounds;
  std::vector<std::vector<std::int32_t>> rangeCounts;
};

//! Boundaries b[0] = 0 <= b[1] <= ... <= b[tasks] = cells of `tasks` contiguous cell ranges with
//! about equal numbers of sorted particles (start: the CellIndex offsets), for the threaded
//! phases: which task does a cell never changes a result, only the load balance.
std::vector<int> balancedCellRanges(const std::vector<std::int32_t>& start, int cells, int tasks);

namespace particles {

//! The particles that left through the top and the bottom in one sort.
struct Departures {
  std::int64_t top = 0, bottom = 0;
};

//! The sort's own classification pass (for the initial state, a restored checkpoint, and a
//! non-finite position): fills buf.cell and buf.newCount. Throws SolverError naming the step,
//! the time and the particle if a position is not finite.
SortPlan classifyForSort(const CellGrid& grid, const ParticleStore& p, SortBuffers& buf, std::int64_t step, double time);

//! Stable counting sort of p by collision cell that drops the particles that left (counted exactly
//! in the plan), from the classification in buf (the move's, or classifyForSort's when the plan says
//! a position is not finite: that throws naming it). Rebuilds cells. Threaded with pool (bitwise
//! the serial order: docs/DETERMINISM.md).
Departures sortIntoCells(const CellGrid& grid, SortPlan plan, ParticleStore& p, SortBuffers& buf, CellIndex& cells,
                         ThreadPool* pool, std::int64_t step, double time);

}  // namespace particles
}  // namespace riser
