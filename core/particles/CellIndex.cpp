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
  const double invDy = 1.0 / grid_.dy, invDz = 1.0 / grid_.dz;
  reserveGrowth(cell_, n);
  cell_.resize(n);
  const int cells = grid_.cells();
  newCount_.assign(cells + 1, 0);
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
    const int c = classifyPosition(p_.y[i], z, L, invDy, invDz, grid_.ny, grid_.nz, cells, top, bottom);
    cell_[i] = c == cells ? -1 : c;
    ++newCount_[c];  // slot `cells` collects the departed, as in the move
  }
  classified_ = {true, top, bottom};
}

void Simulation::sortIntoCells(bool classified) {
  // Counting sort by collision cell that also drops particles that left through the top or the
  // bottom (counted exactly). Stable, so the order is a function of the previous order only.
  // The cell of each particle and the counts come from the move (classified) or classifyForSort.
  if (!classified || !classified_.finite) classifyForSort();  // throws naming a non-finite position
  const std::size_t n = p_.size();
  const int cells = grid_.cells();
  const std::int64_t top = classified_.top, bottom = classified_.bottom;
  std::copy(newCount_.begin(), newCount_.begin() + cells, cellCount_.begin());
  c_.left_top += top;
  c_.left_bottom += bottom;
  cellStart_[0] = 0;
  for (int c = 0; c < cells; ++c) cellStart_[c + 1] = cellStart_[c] + cellCount_[c];
  const std::size_t kept = static_cast<std::size_t>(cellStart_[cells]);
  scratch_.grow(kept);
  scratch_.resize(kept);
  sortNext_.assign(cellStart_.begin(), cellStart_.end() - 1);
  // The destination of each particle replaces its cell index in place (one int array, not two).
  std::int32_t* next = sortNext_.data();
  std::int32_t* dest = cell_.data();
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
