//! The sort into collision cells (docs/MODEL.md §8, step 3): a stable counting sort by cell that
//! drops the particles that left through the top or the bottom, serial or in particle ranges.
#include "core/particles/CellIndex.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <tuple>
#include <utility>

#include "core/util/Errors.hpp"
#include "core/util/ThreadPool.hpp"

namespace riser {

std::vector<int> balancedCellRanges(const std::vector<std::int32_t>& start, int cells, int tasks) {
  std::vector<int> b(tasks + 1, cells);
  b[0] = 0;
  const auto total = static_cast<long long>(start[cells]);
  for (int t = 1; t < tasks; ++t) {
    const auto share = static_cast<std::int32_t>(total * t / tasks);
    b[t] = static_cast<int>(std::lower_bound(start.begin() + b[t - 1], start.begin() + cells, share) - start.begin());
  }
  return b;
}

namespace particles {

namespace {
//! The sort's copy of sorted slots [q0, q1) from the double buffer (the order before the sort) into p:
//! four arrays per pass, so that each source index is loaded once for four copies and the eight
//! pointers and the index stay in registers (one array per pass spent about six instructions per
//! element on the loop and the index; docs/PERFORMANCE.md).
void gatherSlots(const std::vector<std::int32_t>& sourceIndex, ParticleStore& doubleBuffer, ParticleStore& p, std::size_t q0,
                 std::size_t q1) {
  const std::int32_t* __restrict source = sourceIndex.data();
  const auto src = doubleBuffer.data();
  const auto dst = p.data();
  static_assert(std::tuple_size_v<decltype(src)> % 4 == 0);
  for (std::size_t a = 0; a < src.size(); a += 4) {
    const double* __restrict s0 = src[a];
    const double* __restrict s1 = src[a + 1];
    const double* __restrict s2 = src[a + 2];
    const double* __restrict s3 = src[a + 3];
    double* __restrict d0 = dst[a];
    double* __restrict d1 = dst[a + 1];
    double* __restrict d2 = dst[a + 2];
    double* __restrict d3 = dst[a + 3];
    for (std::size_t q = q0; q < q1; ++q) {
      const std::int32_t i = source[q];
      d0[q] = s0[i], d1[q] = s1[i], d2[q] = s2[i], d3[q] = s3[i];
    }
  }
}
}  // namespace

SortPlan classifyForSort(const CellGrid& grid, const ParticleStore& p, SortBuffers& buf, std::int64_t step, double time) {
  // The collision cell of each particle, -1 for those that left through the top or the bottom
  // (the move does the same for the new positions, fused; this pass serves the initial state,
  // a restored checkpoint, and the error message for a non-finite position).
  const std::size_t n = p.size();
  const double L = grid.height;
  const double invDy = 1.0 / grid.dy, invDz = 1.0 / grid.dz;
  reserveGrowth(buf.cell, n);
  buf.cell.resize(n);
  const int cells = grid.cells();
  buf.newCount.assign(cells + 1, 0);
  std::int64_t top = 0, bottom = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double z = p.z[i];
    if (!std::isfinite(z) || !std::isfinite(p.y[i])) {
      // Never let a non-finite position pass for a particle leaving through the outlet.
      std::ostringstream os;
      os << "step " << step << " (t = " << time << " s): particle " << i << " has non-finite "
         << (std::isfinite(z) ? "y = " : "z = ") << (std::isfinite(z) ? p.y[i] : z);
      throw SolverError(os.str());
    }
    const int c = classifyPosition(p.y[i], z, L, invDy, invDz, grid.ny, grid.nz, cells, top, bottom);
    buf.cell[i] = c == cells ? -1 : c;
    ++buf.newCount[c];  // slot `cells` collects the departed, as in the move
  }
  SortPlan plan;
  plan.top = top;
  plan.bottom = bottom;
  return plan;
}

Departures sortIntoCells(const CellGrid& grid, SortPlan plan, ParticleStore& p, SortBuffers& buf, CellIndex& cellIndex,
                         ThreadPool* pool, std::int64_t step, double time) {
  // Counting sort by collision cell that also drops particles that left through the top or the
  // bottom (counted exactly). Stable, so the order is a function of the previous order only.
  // The cell of each particle and the counts come from the move or classifyForSort.
  // The sort makes the source index of every sorted slot, then gathers the particle arrays slot
  // by slot: sequential writes and nearly sequential reads (most particles keep their cell), a
  // little faster than scattering them (measured: 5.8 against 7.2 ns per particle-step).
  if (!plan.finite) plan = classifyForSort(grid, p, buf, step, time);  // throws naming a non-finite position
  const std::size_t n = p.size();
  const int cells = grid.cells();
  cellIndex.start.resize(cells + 1);
  cellIndex.count.resize(cells);
  std::copy(buf.newCount.begin(), buf.newCount.begin() + cells, cellIndex.count.begin());
  cellIndex.start[0] = 0;
  for (int c = 0; c < cells; ++c) cellIndex.start[c + 1] = cellIndex.start[c] + cellIndex.count[c];
  const std::size_t kept = static_cast<std::size_t>(cellIndex.start[cells]);
  reserveGrowth(buf.source, kept);
  buf.source.resize(kept);
  const std::int32_t* cell = buf.cell.data();
  std::int32_t* source = buf.source.data();
  // The threaded move's particle ranges and their per-cell counts when the plan has them, else
  // equal ranges counted below.
  const bool fromMove = pool && !plan.rangeBounds.empty() && plan.rangeBounds.back() == n &&
                        plan.rangeCounts.size() + 1 == plan.rangeBounds.size();
  const int tasks = fromMove ? static_cast<int>(plan.rangeCounts.size()) : pool && n >= 4096 ? pool->size() : 1;
  std::vector<std::vector<std::int32_t>>& rangeCounts = plan.rangeCounts;
  if (tasks == 1) {
    buf.next.assign(cellIndex.start.begin(), cellIndex.start.end() - 1);
    std::int32_t* next = buf.next.data();
    for (std::size_t i = 0; i < n; ++i)
      if (cell[i] >= 0) source[next[cell[i]]++] = static_cast<std::int32_t>(i);
  } else {
    // Threaded, the same stable order: each particle range has its per-cell counts (the move's, or
    // counted here); a range's first slot in cell c is the cell's start plus the counts of the
    // ranges before it in c; then each range hands out its slots in its own order.
    auto bound = [&](int t) {
      return fromMove ? plan.rangeBounds[t] : n * static_cast<std::size_t>(t) / static_cast<std::size_t>(tasks);
    };
    if (!fromMove) {
      rangeCounts.resize(tasks);
      pool->run(tasks, [&](int t, int) {
        auto& count = rangeCounts[t];
        count.assign(cells, 0);
        for (std::size_t i = bound(t); i < bound(t + 1); ++i)
          if (cell[i] >= 0) ++count[cell[i]];
      });
    }
    for (int c = 0; c < cells; ++c) {
      std::int32_t slot = cellIndex.start[c];
      for (int t = 0; t < tasks; ++t) {
        const std::int32_t k = rangeCounts[t][c];
        rangeCounts[t][c] = slot;
        slot += k;
      }
    }
    pool->run(tasks, [&](int t, int) {
      std::int32_t* next = rangeCounts[t].data();
      for (std::size_t i = bound(t); i < bound(t + 1); ++i)
        if (cell[i] >= 0) source[next[cell[i]]++] = static_cast<std::int32_t>(i);
    });
  }
  // p becomes the sorted store (kept particles, filled by the gather), buf.doubleBuffer the order before.
  buf.doubleBuffer.grow(kept);
  buf.doubleBuffer.resize(kept);
  std::swap(p, buf.doubleBuffer);
  if (tasks == 1) {
    gatherSlots(buf.source, buf.doubleBuffer, p, 0, kept);
  } else {
    pool->run(tasks, [&](int t, int) {
      gatherSlots(buf.source, buf.doubleBuffer, p, kept * static_cast<std::size_t>(t) / tasks,
                  kept * static_cast<std::size_t>(t + 1) / tasks);
    });
  }
  return {plan.top, plan.bottom};
}

}  // namespace particles
}  // namespace riser
