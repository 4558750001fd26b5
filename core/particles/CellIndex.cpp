#include "core/run/Simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <utility>

#include "core/util/Errors.hpp"
#include "core/particles/CellIndex.hpp"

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

void Simulation::classifyForSort() {
  // The collision cell of each particle, -1 for those that left through the top or the bottom
  // (the move does the same for the new positions, fused; this pass serves the initial state,
  // a restored checkpoint, and the error message for a non-finite position).
  const std::size_t n = p_.size();
  const double L = scene_.geometry.height;
  const double invDy = 1.0 / coupling_.grid.dy, invDz = 1.0 / coupling_.grid.dz;
  reserveGrowth(cells_.cell, n);
  cells_.cell.resize(n);
  const int cells = coupling_.grid.cells();
  cells_.newCount.assign(cells + 1, 0);
  std::int64_t top = 0, bottom = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double z = p_.z[i];
    if (!std::isfinite(z) || !std::isfinite(p_.y[i])) {
      // Never let a non-finite position pass for a particle leaving through the outlet.
      std::ostringstream os;
      os << "step " << step_ << " (t = " << time() << " s): particle " << i << " has non-finite "
         << (std::isfinite(z) ? "y = " : "z = ") << (std::isfinite(z) ? p_.y[i] : z);
      throw SolverError(os.str());
    }
    const int c = classifyPosition(p_.y[i], z, L, invDy, invDz, coupling_.grid.ny, coupling_.grid.nz, cells, top, bottom);
    cells_.cell[i] = c == cells ? -1 : c;
    ++cells_.newCount[c];  // slot `cells` collects the departed, as in the move
  }
  cells_.classified = {true, top, bottom};
  cells_.rangesFromMove = false;
}

void Simulation::sortIntoCells(bool classified) {
  // Counting sort by collision cell that also drops particles that left through the top or the
  // bottom (counted exactly). Stable, so the order is a function of the previous order only.
  // The cell of each particle and the counts come from the move (classified) or classifyForSort.
  // The sort makes the source index of every sorted slot, then gathers the particle arrays slot
  // by slot: sequential writes and nearly sequential reads (most particles keep their cell), a
  // little faster than scattering them (measured: 5.8 against 7.2 ns per particle-step).
  if (!classified || !cells_.classified.finite) classifyForSort();  // throws naming a non-finite position
  const std::size_t n = p_.size();
  const int cells = coupling_.grid.cells();
  const std::int64_t top = cells_.classified.top, bottom = cells_.classified.bottom;
  std::copy(cells_.newCount.begin(), cells_.newCount.begin() + cells, cells_.count.begin());
  c_.left_top += top;
  c_.left_bottom += bottom;
  cells_.start[0] = 0;
  for (int c = 0; c < cells; ++c) cells_.start[c + 1] = cells_.start[c] + cells_.count[c];
  const std::size_t kept = static_cast<std::size_t>(cells_.start[cells]);
  reserveGrowth(cells_.source, kept);
  cells_.source.resize(kept);
  const std::int32_t* cell = cells_.cell.data();
  std::int32_t* source = cells_.source.data();
  // The threaded move's particle ranges and their per-cell counts when it left them (only the
  // threaded move sets the flag; classifyForSort clears it), else equal ranges counted below.
  const bool fromMove = cells_.rangesFromMove && !cells_.rangeBounds.empty() && cells_.rangeBounds.back() == n &&
                        taskCounts_.size() + 1 == cells_.rangeBounds.size();
  const int tasks = fromMove ? static_cast<int>(taskCounts_.size()) : pool_ && n >= 4096 ? pool_->size() : 1;
  if (tasks == 1) {
    cells_.next.assign(cells_.start.begin(), cells_.start.end() - 1);
    std::int32_t* next = cells_.next.data();
    for (std::size_t i = 0; i < n; ++i)
      if (cell[i] >= 0) source[next[cell[i]]++] = static_cast<std::int32_t>(i);
  } else {
    // Threaded, the same stable order: each particle range has its per-cell counts (the move's, or
    // counted here); a range's first slot in cell c is the cell's start plus the counts of the
    // ranges before it in c; then each range hands out its slots in its own order.
    auto bound = [&](int t) {
      return fromMove ? cells_.rangeBounds[t] : n * static_cast<std::size_t>(t) / static_cast<std::size_t>(tasks);
    };
    if (!fromMove) {
      taskCounts_.resize(tasks);
      pool_->run(tasks, [&](int t, int) {
        auto& count = taskCounts_[t];
        count.assign(cells, 0);
        for (std::size_t i = bound(t); i < bound(t + 1); ++i)
          if (cell[i] >= 0) ++count[cell[i]];
      });
    }
    for (int c = 0; c < cells; ++c) {
      std::int32_t slot = cells_.start[c];
      for (int t = 0; t < tasks; ++t) {
        const std::int32_t k = taskCounts_[t][c];
        taskCounts_[t][c] = slot;
        slot += k;
      }
    }
    pool_->run(tasks, [&](int t, int) {
      std::int32_t* next = taskCounts_[t].data();
      for (std::size_t i = bound(t); i < bound(t + 1); ++i)
        if (cell[i] >= 0) source[next[cell[i]]++] = static_cast<std::int32_t>(i);
    });
  }
  cells_.rangesFromMove = false;  // used once: the counts become slots above
  // p_ becomes the sorted store (kept particles, filled by the gather), scratch_ the order before.
  scratch_.grow(kept);
  scratch_.resize(kept);
  std::swap(p_, scratch_);
  if (tasks == 1) {
    gatherSlots(0, kept);
  } else {
    pool_->run(tasks, [&](int t, int) {
      gatherSlots(kept * static_cast<std::size_t>(t) / tasks, kept * static_cast<std::size_t>(t + 1) / tasks);
    });
  }
}

void Simulation::gatherSlots(std::size_t q0, std::size_t q1) {
  const std::int32_t* source = cells_.source.data();
  const auto src = scratch_.data();
  const auto dst = p_.data();
  for (std::size_t a = 0; a < src.size(); ++a) {
    const double* __restrict s = src[a];
    double* __restrict d = dst[a];
    for (std::size_t q = q0; q < q1; ++q) d[q] = s[source[q]];
  }
}

}  // namespace riser
