#pragma once
//! Particle-to-grid weighting for Eq. 20-21 (docs/MODEL.md §7): the paper's nearest cell, or
//! cloud-in-cell (bilinear about the cell centres, Birdsall & Langdon, "Plasma Physics via
//! Computer Simulation", §8.8; Hockney & Eastwood §5.2). The same stencil interpolates the gas
//! field to the particle and deposits the particle's force back, so the exchange of momentum
//! between the phases stays equal and opposite.
//!
//! Boundaries: within half a cell of a wall, the inlet or the outlet there is no cell centre
//! beyond, and the weight of that side goes to the boundary cell (the stencil is clamped), so the
//! four weights are always in [0, 1] and sum to exactly 1 (the deposited solid volume is the
//! particles' volume, to round-off).
#include <algorithm>
#include <cmath>

namespace riser::particles {

struct CicStencil {
  int c00 = 0;          //!< cell (j, k) at the lower-left of the stencil, index k ny + j
  int ny = 1;           //!< row stride: c00 + 1 is (j+1, k), c00 + ny is (j, k+1)
  double wy = 0, wz = 0;  //!< fractional position from the centre of c00 toward j+1, k+1
  double w00() const { return (1 - wy) * (1 - wz); }
  double w10() const { return wy * (1 - wz); }
  double w01() const { return (1 - wy) * wz; }
  double w11() const { return wy * wz; }
  //! Bilinear interpolation of a cell-centred field.
  double interpolate(const double* f) const {
    return (1 - wz) * ((1 - wy) * f[c00] + wy * f[c00 + 1]) + wz * ((1 - wy) * f[c00 + ny] + wy * f[c00 + ny + 1]);
  }
  //! Deposit q with the four weights (the transpose of interpolate).
  void deposit(double* f, double q) const {
    f[c00] += w00() * q;
    f[c00 + 1] += w10() * q;
    f[c00 + ny] += w01() * q;
    f[c00 + ny + 1] += w11() * q;
  }
};

//! The stencil of a point (y, z) on an ny x nz grid of cells dy x dz (ny, nz >= 2); invDy = 1/dy.
inline CicStencil cicStencil(double y, double z, double invDy, double invDz, int ny, int nz) {
  const double fy = y * invDy - 0.5, fz = z * invDz - 0.5;  // in units of cells from centre (0, 0)
  const double jf = std::floor(fy), kf = std::floor(fz);
  CicStencil s;
  s.ny = ny;
  s.wy = std::clamp(fy - jf, 0.0, 1.0);
  s.wz = std::clamp(fz - kf, 0.0, 1.0);
  int j = static_cast<int>(jf), k = static_cast<int>(kf);
  if (j < 0) j = 0, s.wy = 0.0;                // between the wall and the first centre
  if (j > ny - 2) j = ny - 2, s.wy = 1.0;      // between the last centre and the wall
  if (k < 0) k = 0, s.wz = 0.0;                // below the first centre (inlet side)
  if (k > nz - 2) k = nz - 2, s.wz = 1.0;      // above the last centre (outlet side)
  s.c00 = k * ny + j;
  return s;
}

}  // namespace riser::particles
