#include "core/run/Simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <utility>

#include "core/util/Errors.hpp"
#include "core/particles/CellIndex.hpp"

namespace riser {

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
}

void Simulation::sortIntoCells(bool classified) {
  // Counting sort by collision cell that also drops particles that left through the top or the
  // bottom (counted exactly). Stable, so the order is a function of the previous order only.
  // The cell of each particle and the counts come from the move (classified) or classifyForSort.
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
  scratch_.grow(kept);
  scratch_.resize(kept);
  cells_.next.assign(cells_.start.begin(), cells_.start.end() - 1);
  // The destination of each particle replaces its cell index in place (one int array, not two).
  std::int32_t* next = cells_.next.data();
  std::int32_t* dest = cells_.cell.data();
  for (std::size_t i = 0; i < n; ++i) dest[i] = dest[i] < 0 ? -1 : next[dest[i]]++;
  auto src = p_.arrays();
  auto dst = scratch_.arrays();
  for (std::size_t a = 0; a < src.size(); ++a) {
    const double* s = src[a]->data();
    double* d = dst[a]->data();
    for (std::size_t i = 0; i < n; ++i)
      if (dest[i] >= 0) d[dest[i]] = s[i];
  }
  std::swap(p_, scratch_);
}

}  // namespace riser
