#pragma once
//! The collision cell of a position: the one function the move kernel (fused into its pass) and
//! the sort (Simulation::classifyForSort) both use, so the two cannot diverge.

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

}  // namespace riser
