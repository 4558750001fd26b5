//! The passes of one SIMPLE outer iteration (the discretisation: Simple.cpp): momentum
//! coefficients and the factor's staleness, the continuity residual, the momentum residual with
//! the right-hand sides of the under-relaxed systems, and the Jacobi / Gauss-Seidel momentum
//! updates.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "core/gas/SimpleImpl.hpp"
#include "core/util/Isa.hpp"

namespace riser::gas {

namespace {
inline double pos(double x) { return x > 0 ? x : 0; }
}  // namespace

// The per-iteration passes below are written row by row with the boundary rows and columns as
// compile-time cases (std::true_type / std::false_type arguments), so that each inner loop is
// branch-free and the compiler vectorises it; a term that is zero on a boundary is left out,
// which gives the same sums bit for bit (every sum it would join is positive or carries a
// nonzero term). The largest residual and its cell are found afterwards by a scalar scan in the
// original face order.
namespace {
//! Largest of non-negative doubles (or NaN) by their bit patterns, which order like the values
//! for +0 .. +inf and put a (positive) NaN above +inf: a max that the compiler vectorises (a
//! floating-point max is not, without fast-math) and that cannot lose a NaN.
inline std::int64_t bitsOf(double x) { return std::bit_cast<std::int64_t>(x); }
inline std::int64_t maxBits(std::int64_t m, double x) {
  const std::int64_t b = bitsOf(x);
  return b > m ? b : m;
}
//! First index in r[0..n) holding exactly the value whose bits are `bits`, or -1.
inline int findBits(const double* r, int n, std::int64_t bits) {
  for (int i = 0; i < n; ++i)
    if (bitsOf(r[i]) == bits) return i;
  return -1;
}
}  // namespace

namespace {
using Yes = std::true_type;
using No = std::false_type;
}  // namespace

[[gnu::always_inline]] inline void SimpleSolver::Impl::buildCoefficientsBody(const GasState& s, double dt,
                                                                                     double alpha_u) {
  const double idt = 1.0 / dt, idy = 1.0 / dy, idz = 1.0 / dz;
  const double dScaleY = alpha_u / (rho * dy);
  const double* uy = s.uy.data();
  const double* uz = s.uz.data();
  std::int64_t st = 0;  // staleness of the factor, as bits (maxBits)
  // uy on interior y-faces j = 1..ny-1 of row k; the advecting u_z is the mean of the four
  // nearest z-faces
  auto rowY = [&, idt, idy, idz, dScaleY, alpha_u](int k, auto first, auto last) __attribute__((always_inline)) {
    const int o = k * (ny + 1);
    const double* __restrict zb = uz + k * ny;
    const double* __restrict zt = uz + (k + 1) * ny;
    const double* __restrict ey = epsY.data() + o;
    const double* __restrict dr = dragY.data() + o;
    const double* __restrict v0 = uy + o;
    double* __restrict pW = yW.data() + o;
    double* __restrict pE = yE.data() + o;
    double* __restrict pS = yS.data() + o;
    double* __restrict pN = yN.data() + o;
    double* __restrict pP = yP.data() + o;
    double* __restrict pR = yR.data() + o;
    double* __restrict pA = yA.data() + o;
    double* __restrict pD = dY.data() + o;
    double* __restrict pC = cY.data() + o;
    const double* __restrict cf = cYf.data() + o;
    const double* __restrict ci = cYfInv.data() + o;
    const double extraScale = closed ? 0.0 : 2.0;  // inlet: uy = 0 on the boundary, dz/2 below
#pragma GCC ivdep
    for (int j = 1; j < ny; ++j) {
      const double v = v0[j];
      const double w = 0.25 * (zb[j - 1] + zb[j] + zt[j - 1] + zt[j]);
      const double aW = pos(v) * idy, aE = pos(-v) * idy;
      double aP = idt + aW + aE;
      if constexpr (!decltype(first)::value) {
        const double aS = pos(w) * idz;
        pS[j] = aS;
        aP += aS;
      } else {
        pS[j] = 0;
      }
      if constexpr (!decltype(last)::value) {  // last row: outlet / top wall zero-gradient ghost
        const double aN = pos(-w) * idz;
        pN[j] = aN;
        aP += aN;
      } else {
        pN[j] = 0;
      }
      if constexpr (decltype(first)::value) aP += extraScale * pos(w) * idz;
      aP += dr[j];
      pW[j] = aW;
      pE[j] = aE;
      pP[j] = aP;
      const double r = 1.0 / aP;
      pR[j] = r;
      pA[j] = alpha_u * r;
      const double d = dScaleY * r;
      pD[j] = d;
      pC[j] = ey[j] * d * dz;
    }
    // (faces with C_f = 0 at the factorization have a zero inverse: they do not count)
    for (int j = 1; j < ny; ++j) st = maxBits(st, std::abs(pC[j] - cf[j]) * ci[j]);
  };
  rowY(0, Yes{}, No{});
  for (int k = 1; k < nz - 1; ++k) rowY(k, No{}, No{});
  rowY(nz - 1, No{}, Yes{});

  // uz on z-faces of row k = 1..nz (outlet included) or 1..nz-1 (closed box); the advecting u_y
  // is the mean of the four nearest y-faces (two at the outlet)
  const int kmax = closed ? nz - 1 : nz;
  const double dScaleZin = alpha_u / (rho * dz), dScaleZout = alpha_u / (rho * 0.5 * dz);
  auto rowZ = [&, idt, idy, idz, alpha_u](int k, auto outlet) __attribute__((always_inline)) {
    const int o = k * ny;
    const double* __restrict yb = uy + (k - 1) * (ny + 1);
    const double* __restrict yt = uy + k * (ny + 1);
    const double* __restrict ez = epsZ.data() + o;
    const double* __restrict dr = dragZ.data() + o;
    const double* __restrict w0 = uz + o;
    double* __restrict pW = zW.data() + o;
    double* __restrict pE = zE.data() + o;
    double* __restrict pS = zS.data() + o;
    double* __restrict pN = zN.data() + o;
    double* __restrict pP = zP.data() + o;
    double* __restrict pR = zR.data() + o;
    double* __restrict pA = zA.data() + o;
    double* __restrict pD = dZ.data() + o;
    double* __restrict pC = cZ.data() + o;
    const double* __restrict cf = cZf.data() + o;
    const double* __restrict ci = cZfInv.data() + o;
    const double dScaleZ = outlet ? dScaleZout : dScaleZin;
    auto face = [&](int j, auto wallW, auto wallE) __attribute__((always_inline)) {
      const double w = w0[j];
      double v;
      if constexpr (decltype(outlet)::value)
        v = 0.5 * (yb[j] + yb[j + 1]);
      else
        v = 0.25 * (yb[j] + yb[j + 1] + yt[j] + yt[j + 1]);
      double aP = idt;
      if constexpr (!decltype(wallW)::value) {  // walls: mirrored ghost (free slip)
        const double aW = pos(v) * idy;
        pW[j] = aW;
        aP += aW;
      } else {
        pW[j] = 0;
      }
      if constexpr (!decltype(wallE)::value) {
        const double aE = pos(-v) * idy;
        pE[j] = aE;
        aP += aE;
      } else {
        pE[j] = 0;
      }
      const double aS = pos(w) * idz;  // k-1 = 0: the inlet value (fixed) or the closed wall (0)
      pS[j] = aS;
      aP += aS;
      if constexpr (!decltype(outlet)::value) {  // outlet: zero-gradient ghost
        const double aN = pos(-w) * idz;
        pN[j] = aN;
        aP += aN;
      } else {
        pN[j] = 0;
      }
      aP += dr[j];
      pP[j] = aP;
      const double r = 1.0 / aP;
      pR[j] = r;
      pA[j] = alpha_u * r;
      const double d = dScaleZ * r;
      pD[j] = d;
      pC[j] = ez[j] * d * dy;
    };
    face(0, Yes{}, No{});
#pragma GCC ivdep
    for (int j = 1; j < ny - 1; ++j) face(j, No{}, No{});
    face(ny - 1, No{}, Yes{});
    for (int j = 0; j < ny; ++j) st = maxBits(st, std::abs(pC[j] - cf[j]) * ci[j]);
  };
  for (int k = 1; k <= kmax; ++k) {
    if (k < nz)
      rowZ(k, No{});
    else
      rowZ(k, Yes{});
  }
  stale = factored ? std::bit_cast<double>(st) : 0.0;
}


[[gnu::always_inline]] inline double SimpleSolver::Impl::continuityBody(const GasState& s) {
  const double* __restrict uy = s.uy.data();
  const double* __restrict uz = s.uz.data();
  const double* __restrict ey = epsY.data();
  const double* __restrict ez = epsZ.data();
  const double* __restrict mb = massBase.data();
  double* __restrict m = mass.data();
  double* __restrict r = cellWork.data();
  std::int64_t mx = 0;
  for (int k = 0; k < nz; ++k) {
    const int c0 = k * ny, y0 = k * (ny + 1), zb = k * ny, zt = (k + 1) * ny;
#pragma GCC ivdep
    for (int j = 0; j < ny; ++j) {
      const double v = mb[c0 + j] + dy * (ez[zt + j] * uz[zt + j] - ez[zb + j] * uz[zb + j]) +
                       dz * (ey[y0 + j + 1] * uy[y0 + j + 1] - ey[y0 + j] * uy[y0 + j]);
      m[c0 + j] = v;
      r[c0 + j] = std::abs(v);
    }
    for (int j = 0; j < ny; ++j) mx = maxBits(mx, r[c0 + j]);
  }
  cellMax = std::bit_cast<double>(mx);
  return cellMax / (U * dy);
}

int SimpleSolver::Impl::worstContinuityCell() const { return findBits(cellWork.data(), nc, bitsOf(cellMax)); }

int SimpleSolver::Impl::worstMomentumCell() const {
  // in the order of the residual: uy faces (the cell beside it), then uz faces
  const std::int64_t b = bitsOf(faceMax);
  for (int k = 0; k < nz; ++k) {
    const int j = findBits(faceWorkY.data() + fy(1, k), ny - 1, b);
    if (j >= 0) return cell(std::min(j + 1, ny - 1), k);
  }
  const int kmax = closed ? nz - 1 : nz;
  for (int k = 1; k <= kmax; ++k) {
    const int j = findBits(faceWorkZ.data() + fz(0, k), ny, b);
    if (j >= 0) return cell(j, std::min(k, nz - 1));
  }
  return -1;
}

[[gnu::always_inline]] inline double SimpleSolver::Impl::momentumResidualAndRhsBody(const GasState& s,
                                                                                           double alpha_u, bool jacobi) {
  // The momentum residual (Simple.hpp) and, from the same neighbour sums and pressure gradients,
  // in uyIt / uzIt either the right-hand sides of the under-relaxed systems that the Gauss-Seidel
  // sweeps solve, (a_P/alpha) u = sum a_nb u_nb + rhs, or (jacobi) the Jacobi update itself,
  // u* = (sum a_nb u_nb + rhs) alpha / a_P, which takeJacobiUpdate() then adopts.
  const double keep = (1.0 - alpha_u) / alpha_u;
  const double* __restrict uy = s.uy.data();
  const double* __restrict uz = s.uz.data();
  const double* __restrict p = s.p.data();
  const int sy = ny + 1;
  const double irdy = 1.0 / (rho * dy), irdz = 1.0 / (rho * dz), irdzOut = 1.0 / (rho * 0.5 * dz);
  std::int64_t mx = 0;
  auto rowY = [&, keep, irdy](int k, auto first, auto last, auto jac) __attribute__((always_inline)) {
    const int o = k * sy;
    const double* __restrict u = uy + o;
    const double* __restrict pc = p + k * ny;
    const double *__restrict cW = yW.data() + o, *__restrict cE = yE.data() + o, *__restrict cS = yS.data() + o,
                 *__restrict cN = yN.data() + o, *__restrict cP = yP.data() + o, *__restrict cR = yR.data() + o,
                 *__restrict cB = yB.data() + o, *__restrict cA = yA.data() + o;
    double* __restrict rr = faceWorkY.data() + o;
    double* __restrict rhs = uyIt.data() + o;
#pragma GCC ivdep
    for (int j = 1; j < ny; ++j) {
      double nb = cW[j] * u[j - 1] + cE[j] * u[j + 1];
      if constexpr (!decltype(first)::value) nb += cS[j] * u[j - sy];
      if constexpr (!decltype(last)::value) nb += cN[j] * u[j + sy];
      const double gp = (pc[j] - pc[j - 1]) * irdy;
      rr[j] = std::abs(cP[j] * u[j] - nb - cB[j] + gp) * cR[j];
      const double b = cB[j] - gp + keep * cP[j] * u[j];
      if constexpr (decltype(jac)::value)
        rhs[j] = (nb + b) * cA[j];
      else
        rhs[j] = b;
    }
    for (int j = 1; j < ny; ++j) mx = maxBits(mx, rr[j]);
  };
  const int kmax = closed ? nz - 1 : nz;
  auto rowZ = [&, keep, irdz, irdzOut](int k, auto outlet, auto jac) __attribute__((always_inline)) {
    const int o = k * ny;
    const double* __restrict u = uz + o;
    const double* __restrict pc = p + k * ny;
    const double *__restrict cW = zW.data() + o, *__restrict cE = zE.data() + o, *__restrict cS = zS.data() + o,
                 *__restrict cN = zN.data() + o, *__restrict cP = zP.data() + o, *__restrict cR = zR.data() + o,
                 *__restrict cB = zB.data() + o, *__restrict cA = zA.data() + o;
    double* __restrict rr = faceWorkZ.data() + o;
    double* __restrict rhs = uzIt.data() + o;
    auto face = [&](int j, auto wallW, auto wallE) __attribute__((always_inline)) {
      double nb = cS[j] * u[j - ny];
      if constexpr (!decltype(wallW)::value) nb += cW[j] * u[j - 1];
      if constexpr (!decltype(wallE)::value) nb += cE[j] * u[j + 1];
      if constexpr (!decltype(outlet)::value) nb += cN[j] * u[j + ny];
      double gp;
      if constexpr (!decltype(outlet)::value)
        gp = (pc[j] - pc[j - ny]) * irdz;
      else
        gp = (0.0 - pc[j - ny]) * irdzOut;  // p = 0 on the outlet face, dz/2 above the last centre
      rr[j] = std::abs(cP[j] * u[j] - nb - cB[j] + gp) * cR[j];
      const double b = cB[j] - gp + keep * cP[j] * u[j];
      if constexpr (decltype(jac)::value)
        rhs[j] = (nb + b) * cA[j];
      else
        rhs[j] = b;
    };
    face(0, Yes{}, No{});
#pragma GCC ivdep
    for (int j = 1; j < ny - 1; ++j) face(j, No{}, No{});
    face(ny - 1, No{}, Yes{});
    for (int j = 0; j < ny; ++j) mx = maxBits(mx, rr[j]);
  };
  auto rows = [&](auto jac) __attribute__((always_inline)) {
    rowY(0, Yes{}, No{}, jac);
    for (int k = 1; k < nz - 1; ++k) rowY(k, No{}, No{}, jac);
    rowY(nz - 1, No{}, Yes{}, jac);
    for (int k = 1; k <= kmax; ++k) {
      if (k < nz)
        rowZ(k, No{}, jac);
      else
        rowZ(k, Yes{}, jac);
    }
  };
  if (jacobi)
    rows(Yes{});
  else
    rows(No{});
  faceMax = std::bit_cast<double>(mx);
  return faceMax / U;
}

void SimpleSolver::Impl::takeJacobiUpdate(GasState& s) const {
  // u* of the interior unknowns from uyIt / uzIt (momentumResidualAndRhs); boundary faces keep
  // their values.
  for (int k = 0; k < nz; ++k)
    std::copy(uyIt.begin() + fy(1, k), uyIt.begin() + fy(ny, k), s.uy.begin() + fy(1, k));
  const int kmax = closed ? nz - 1 : nz;
  std::copy(uzIt.begin() + fz(0, 1), uzIt.begin() + fz(0, kmax + 1), s.uz.begin() + fz(0, 1));
}

void SimpleSolver::Impl::sweepMomentum(GasState& s, int sweeps) {
  // The right-hand sides (pressure, source, relaxation term) are in uyIt / uzIt
  // (momentumResidualAndRhs). Boundary neighbours carry a zero coefficient (or a fixed boundary
  // value), so reading them is harmless except past the array ends: the first/last rows are guarded.
  const int kmax = closed ? nz - 1 : nz;
  double* uy = s.uy.data();
  double* uz = s.uz.data();
  const int sy = ny + 1;
  auto updY = [&](int j, int k) {
    const int f = fy(j, k);
    double nb = yW[f] * uy[f - 1] + yE[f] * uy[f + 1];
    if (k > 0) nb += yS[f] * uy[f - sy];
    if (k < nz - 1) nb += yN[f] * uy[f + sy];
    uy[f] = (nb + uyIt[f]) * yA[f];
  };
  auto updZ = [&](int j, int k) {
    const int f = fz(j, k);
    double nb = zS[f] * uz[f - ny] + zW[f] * uz[f - (j > 0)] + zE[f] * uz[f + (j < ny - 1)];
    if (k < nz) nb += zN[f] * uz[f + ny];
    uz[f] = (nb + uzIt[f]) * zA[f];
  };
  for (int sw = 0; sw < sweeps; ++sw) {
    // forward (with the mean flow, upward) then backward: symmetric Gauss-Seidel. The u_y and u_z
    // systems do not read each other, so their sweeps are interleaved face by face: two
    // independent recurrences that the processor overlaps, each in its own original order.
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        if (j >= 1) updY(j, k);
        if (k + 1 <= kmax) updZ(j, k + 1);
      }
    for (int k = nz - 1; k >= 0; --k)
      for (int j = ny - 1; j >= 0; --j) {
        if (j >= 1) updY(j, k);
        if (k + 1 <= kmax) updZ(j, k + 1);
      }
  }
}

void SimpleSolver::Impl::buildCoefficients(const GasState& s, double dt, double alpha_u) {
  return runIsa<&SimpleSolver::Impl::buildCoefficientsBody>(*this, s, dt, alpha_u);
}

double SimpleSolver::Impl::continuity(const GasState& s) {
  return runIsa<&SimpleSolver::Impl::continuityBody>(*this, s);
}

double SimpleSolver::Impl::momentumResidualAndRhs(const GasState& s, double alpha_u, bool jacobi) {
  return runIsa<&SimpleSolver::Impl::momentumResidualAndRhsBody>(*this, s, alpha_u, jacobi);
}

}  // namespace riser::gas
