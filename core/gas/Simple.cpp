//! SIMPLE (Patankar 1980, ch. 6) for the inviscid local-mean gas equations, Eq. 18-19 of
//! Tanaka et al. 1996:
//!     d(eps)/dt + div(eps u) = 0
//!     eps Du/Dt = -(eps/rho_f) grad p + F_p/rho_f
//!
//! Discretisation (staggered grid of Simple.hpp, unit depth):
//! - Momentum is solved divided by the face void fraction eps_f (> 0 after the floor):
//!       (u - u_old)/dt + (u . grad) u = -(1/rho_f) grad p + F_f / (rho_f eps_f)
//!   in non-conservative (advective) form, first-order upwind: u_adv+ (u_P - u_W)/h +
//!   u_adv- (u_E - u_P)/h with the advecting velocity of the previous outer iteration (Picard).
//!   Backward Euler in time. eps_f = mean of the two cells beside the face (a boundary face takes
//!   its cell's value); F_f is the mean of the two cell-centred forces. The advecting transverse
//!   velocity is the mean of the four nearest transverse faces.
//! - Drag reaction, implicit option: F_f = F_f(u_old) - B_f (u_f - u_old,f), with B >= 0 the
//!   particles' dF/du per unit volume (their drag factors, frozen over the step). B/(rho eps_f)
//!   joins a_P and B u_old/(rho eps_f) the source. Why: the explicit reaction is a relaxation of
//!   rate B/(rho eps) that is unstable for rate > 2/dt, i.e. in strands denser than a solid
//!   fraction of about 0.3 at the riser's dt (docs/ACCURACY.md §6); implicit it only damps. At a
//!   steady state (u = u_old) both forms agree; in a transient the gas receives F - B du, the
//!   particles F, so the exchange is conservative to O(B du dt) per step.
//! - Continuity per cell c, with eps_old = GasState::eps (previous step) and eps_new the input:
//!       m_c = (eps_new - eps_old) dy dz / dt + sum over faces of eps_f u_f A_f   [m^2/s]
//!   Scaled continuity residual (the tolerance applies to it):
//!       r_c = max_c |m_c| / (U dy)
//!   i.e. the imbalance relative to the superficial inflow through one cell's inlet face.
//! - Scaled momentum residual, on the face equations before relaxation:
//!       r_m = max_f |a_P u_f - sum a_nb u_nb - b_f + (grad p)_f / rho_f| / (a_P,f U)
//!   i.e. the velocity change, relative to U, that the unrelaxed momentum equation would still
//!   ask for at that face (at the riser's dt: about dt times the unbalanced acceleration).
//!   Both residuals are evaluated on the state that step() returns, with the exact equations.
//!   A step is converged when r_c <= tolerance and r_m <= momentum_tolerance.
//!
//! Boundary conditions (PHYSICS.md §6):
//! - inlet z = 0: uz = U / eps(cell) on the inlet face (eps uz = U), uy = 0 on the boundary
//!   (Dirichlet value half a cell below the first uy row: upwind difference over dz/2);
//! - outlet z = L: p = 0 on the boundary face; the outlet uz is an unknown whose momentum
//!   equation uses the pressure difference over dz/2 to the last cell centre; zero normal
//!   gradient of velocity: a ghost value equal to the face's own, so backflow brings no
//!   convective transport, and uy in the last row likewise;
//! - walls y = 0, W: uy = 0; free slip: mirrored (zero-gradient) ghosts for uz.
//!
//! SIMPLE outer iteration (Patankar): with the coefficients from the current velocities, (1)
//! check both residuals, stop if converged; (2) solve the under-relaxed momentum systems
//!   (a_P/alpha_u) u* = sum a_nb u*_nb + b - grad p / rho + (1 - alpha_u)(a_P/alpha_u) u_prev
//! by one Jacobi update computed in the residual pass (the default) or `momentum_sweeps`
//! symmetric Gauss-Seidel sweeps (SimpleSettings::momentum_solver); (3) solve the pressure correction
//!   sum_f C_f (p'_c - p'_nb) = -m_c(u*),   C_f = eps_f d_f A_f,  d_f = alpha_u / (rho h a_P)
//! (symmetric positive definite: Dirichlet p' = 0 at the outlet); (4) u = u* + d grad p' and
//! p += alpha_p p'.
//!
//! Factor reuse: the symbolic analysis (natural row-major ordering: the Cholesky factor of the
//! 5-point matrix stays within its band of half-width ny, which the solve exploits) is done once.
//! The numeric LL^T factor of the correction matrix is kept while every C_f is within refactor_tolerance
//! (relative) of the values it was built from; it is also refreshed when an iteration with a
//! stale factor (off by more than refactor_tolerance / 8) failed to halve the residual.
//! Measured on the riser grid in a developed flow: the factor then lasts for hundreds of steps
//! (eps and the convective part of a_P move little; 1/dt dominates a_P at CFL ~0.1).
//! Relaxation: Patankar's steady-state pair (0.7 / 0.3, the SimpleSettings defaults) is robust at
//! any CFL but slow at the riser's CFL ~0.1: 26 iterations per step measured on the developed
//! U = 5 riser, 7.3 with 0.8 / 0.8, 5.8 with 1 / 1 and one Jacobi update (the scene's defaults;
//! there the rate, about 0.15 per iteration, is that of the neglected neighbour corrections,
//! a_nb / a_P ~ CFL). With Gauss-Seidel sweeps, 1 / 1 diverged for CFL >> 1. See
//! test_gas_simple.cpp, RiserStepTiming. A stale factor is legitimate because the factor only
//! produces the correction; convergence is judged on the exact equations, so a stale factor can
//! cost iterations but cannot change the converged answer or fake convergence.
#include "core/gas/Simple.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <bit>
#include <cstdint>
#include <sstream>
#include <type_traits>

#include "core/util/Clones.hpp"
#include "core/util/Errors.hpp"

namespace riser::gas {

namespace {
inline double pos(double x) { return x > 0 ? x : 0; }
}  // namespace

void GasState::resize(const GasGrid& g) {
  uy.resize(std::size_t(g.ny + 1) * g.nz, 0.0);
  uz.resize(std::size_t(g.ny) * (g.nz + 1), 0.0);
  p.resize(g.cells(), 0.0);
  eps.resize(g.cells(), 1.0);
}

struct SimpleSolver::Impl {
  using SpMat = Eigen::SparseMatrix<double>;

  Impl(const GasGrid& g, const SimpleSettings& s);

  int ny, nz, nc, nfy, nfz;
  double dy, dz, rho, U;
  bool closed;
  double mom_tol;

  // face void fraction and body acceleration F/(rho eps_f) of the current step
  std::vector<double> epsY, epsZ, accY, accZ;
  // implicit drag reaction: B_f / (rho eps_f) [1/s] on each face (zero when explicit)
  std::vector<double> dragY, dragZ;
  std::vector<double> uyOld, uzOld, uyIt, uzIt;
  // momentum coefficients: P, W, E, S, N, source b (without pressure)
  std::vector<double> yP, yW, yE, yS, yN, yB;
  std::vector<double> zP, zW, zE, zS, zN, zB;
  // 1/a_P and alpha_u/a_P: the sweeps and residuals multiply (a division per face and use was
  // the largest cost of the iteration, and a latency in the Gauss-Seidel recurrence)
  std::vector<double> yR, zR, yA, zA;
  std::vector<double> dY, dZ;    // velocity-correction coefficient d_f
  std::vector<double> cY, cZ;    // correction conductances C_f
  std::vector<double> cYf, cZf;  // C_f at the last factorization
  std::vector<double> cYfInv, cZfInv;  // their inverses (0 where C_f = 0), for the staleness test
  std::vector<double> mass;      // cell imbalance m_c [m^2/s]
  std::vector<double> massBase;  // its storage term (eps_new - eps_old) dy dz / dt, fixed over a step
  // per-cell / per-face residuals of the last evaluation and their maxima, for the worst cell
  std::vector<double> cellWork, faceWorkY, faceWorkZ;
  double cellMax = 0, faceMax = 0;

  SpMat A;
  std::vector<int> posDiag, posY1, posY2, posZ1, posZ2;  // value slots in A
  // Natural (row-major) ordering: the factor of the 5-point matrix then lies within the band of
  // half-width ny (fill stays inside the band), so it is copied to a dense band (lBand, row i
  // holds columns i-ny .. i-1, zero-padded) and the solve, done every outer iteration, runs as
  // fixed-length contiguous loops instead of Eigen's indexed sparse triangular solves (which
  // were a third of the gas time).
  Eigen::SimplicialLLT<SpMat, Eigen::Lower, Eigen::NaturalOrdering<int>> llt;
  bool factored = false;
  int band = 0;
  std::vector<double> lBand, invDiag;
  std::vector<double> work;  // band + nc: the right-hand side, then the solution, after band zeros
  void solveBand(const std::vector<double>& rhs, double* x);
  std::vector<double> rhs;

  int fy(int j, int k) const { return k * (ny + 1) + j; }
  int fz(int j, int k) const { return k * ny + j; }
  int cell(int j, int k) const { return k * ny + j; }
  int slot(int r, int c) const {
    const int* inner = A.innerIndexPtr();
    const int b = A.outerIndexPtr()[c], e = A.outerIndexPtr()[c + 1];
    const int* it = std::lower_bound(inner + b, inner + e, r);
    return int(it - inner);
  }

  void faceEps(const std::vector<double>& eps, std::vector<double>& ey,
               std::vector<double>& ez) const;
  void prepareStep(const GasState& s, const std::vector<double>& epsNew, double dt);
  void buildCoefficients(const GasState& s, double dt, double alpha_u);
  double continuity(const GasState& s);
  double momentumResidualAndRhs(const GasState& s, double alpha_u, bool jacobi);
  int worstContinuityCell() const;
  int worstMomentumCell() const;
  double stale = 0;  // largest relative change of a C_f since the factorization (buildCoefficients)
  void sweepMomentum(GasState& s, int sweeps);
  void takeJacobiUpdate(GasState& s) const;
  void assembleAndFactor();
};

SimpleSolver::Impl::Impl(const GasGrid& g, const SimpleSettings& s)
    : ny(g.ny),
      nz(g.nz),
      nc(g.cells()),
      nfy((g.ny + 1) * g.nz),
      nfz(g.ny * (g.nz + 1)),
      dy(g.dy),
      dz(g.dz),
      rho(s.density),
      U(s.superficial_velocity),
      closed(s.boundaries == SimpleSettings::Boundaries::ClosedBox),
      mom_tol(s.momentum_tolerance > 0 ? s.momentum_tolerance : s.tolerance) {
  for (auto* v : {&epsY, &accY, &dragY, &uyOld, &uyIt, &yP, &yW, &yE, &yS, &yN, &yB, &yR, &yA, &dY, &cY, &cYf, &cYfInv, &faceWorkY})
    v->assign(nfy, 0.0);
  for (auto* v : {&epsZ, &accZ, &dragZ, &uzOld, &uzIt, &zP, &zW, &zE, &zS, &zN, &zB, &zR, &zA, &dZ, &cZ, &cZf, &cZfInv, &faceWorkZ})
    v->assign(nfz, 0.0);
  for (auto* v : {&mass, &massBase, &cellWork}) v->assign(nc, 0.0);
  rhs.assign(nc, 0.0);
  band = ny;
  lBand.assign(std::size_t(nc) * band, 0.0);
  invDiag.assign(nc, 0.0);
  work.assign(std::size_t(nc) + band, 0.0);

  // Pattern of the 5-point correction matrix (full symmetric storage; the factorization reads the lower part).
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(5 * nc);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int c = cell(j, k);
      t.emplace_back(c, c, 1.0);
      if (j > 0) t.emplace_back(c, c - 1, 0.0);
      if (j < ny - 1) t.emplace_back(c, c + 1, 0.0);
      if (k > 0) t.emplace_back(c, c - ny, 0.0);
      if (k < nz - 1) t.emplace_back(c, c + ny, 0.0);
    }
  A.resize(nc, nc);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  posDiag.resize(nc);
  for (int c = 0; c < nc; ++c) posDiag[c] = slot(c, c);
  posY1.assign(nfy, -1);
  posY2.assign(nfy, -1);
  for (int k = 0; k < nz; ++k)
    for (int j = 1; j < ny; ++j) {
      const int l = cell(j - 1, k), r = cell(j, k);
      posY1[fy(j, k)] = slot(l, r);
      posY2[fy(j, k)] = slot(r, l);
    }
  posZ1.assign(nfz, -1);
  posZ2.assign(nfz, -1);
  for (int k = 1; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int b = cell(j, k - 1), a = cell(j, k);
      posZ1[fz(j, k)] = slot(b, a);
      posZ2[fz(j, k)] = slot(a, b);
    }
  llt.analyzePattern(A);  // symbolic analysis once: the pattern never changes
}

void SimpleSolver::Impl::faceEps(const std::vector<double>& eps, std::vector<double>& ey,
                                 std::vector<double>& ez) const {
  for (int k = 0; k < nz; ++k) {
    ey[fy(0, k)] = eps[cell(0, k)];
    ey[fy(ny, k)] = eps[cell(ny - 1, k)];
    for (int j = 1; j < ny; ++j) ey[fy(j, k)] = 0.5 * (eps[cell(j - 1, k)] + eps[cell(j, k)]);
  }
  for (int j = 0; j < ny; ++j) {
    ez[fz(j, 0)] = eps[cell(j, 0)];
    ez[fz(j, nz)] = eps[cell(j, nz - 1)];
  }
  for (int k = 1; k < nz; ++k)
    for (int j = 0; j < ny; ++j) ez[fz(j, k)] = 0.5 * (eps[cell(j, k - 1)] + eps[cell(j, k)]);
}

void SimpleSolver::Impl::prepareStep(const GasState& s, const std::vector<double>& epsNew, double dt) {
  // The parts of the equations that are fixed over the step's outer iterations: the momentum
  // sources b (old velocity, drag reaction, body force) and the storage term of continuity.
  const double idt = 1.0 / dt;
  for (int k = 0; k < nz; ++k)
    for (int j = 1; j < ny; ++j) {
      const int f = fy(j, k);
      yB[f] = uyOld[f] * (idt + dragY[f]) + accY[f];
    }
  const int kmax = closed ? nz - 1 : nz;
  for (int k = 1; k <= kmax; ++k)
    for (int j = 0; j < ny; ++j) {
      const int f = fz(j, k);
      zB[f] = uzOld[f] * (idt + dragZ[f]) + accZ[f];
    }
  const double vol = dy * dz / dt;
  for (int c = 0; c < nc; ++c) massBase[c] = (epsNew[c] - s.eps[c]) * vol;
}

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

RISER_AVX2_CLONES void SimpleSolver::Impl::buildCoefficients(const GasState& s, double dt,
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


RISER_AVX2_CLONES double SimpleSolver::Impl::continuity(const GasState& s) {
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

RISER_AVX2_CLONES double SimpleSolver::Impl::momentumResidualAndRhs(const GasState& s,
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

void SimpleSolver::Impl::assembleAndFactor() {
  double* val = A.valuePtr();
  std::fill(val, val + A.nonZeros(), 0.0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int c = cell(j, k);
      val[posDiag[c]] = cY[fy(j, k)] + cY[fy(j + 1, k)] + cZ[fz(j, k)] + cZ[fz(j, k + 1)];
    }
  for (int k = 0; k < nz; ++k)
    for (int j = 1; j < ny; ++j) {
      const int f = fy(j, k);
      val[posY1[f]] = val[posY2[f]] = -cY[f];
    }
  for (int k = 1; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int f = fz(j, k);
      val[posZ1[f]] = val[posZ2[f]] = -cZ[f];
    }
  if (closed) {
    // pin p' = 0 in cell 0: identity row and column (keeps the matrix symmetric); the neighbours
    // keep their coupling on the diagonal, i.e. they see a Dirichlet value p'_0 = 0.
    val[posDiag[0]] = 1.0;
    if (ny > 1) val[slot(0, 1)] = val[slot(1, 0)] = 0.0;
    if (nz > 1) val[slot(0, ny)] = val[slot(ny, 0)] = 0.0;
  }
  llt.factorize(A);
  if (llt.info() != Eigen::Success)
    throw SolverError(
        "gas: pressure-correction factorization failed: SIMPLE diverged (non-finite coefficients); "
        "lower relax_velocity / relax_pressure or dt");
  // Copy the factor L (lower, column-major sparse) into the dense band.
  const SpMat L = llt.matrixL();
  std::fill(lBand.begin(), lBand.end(), 0.0);
  for (int j = 0; j < nc; ++j)
    for (SpMat::InnerIterator e(L, j); e; ++e) {
      const int i = int(e.row());
      if (i == j) {
        invDiag[i] = 1.0 / e.value();
      } else {
        if (i < j || i - j > band) throw Error("gas: pressure-correction factor outside its band (internal)");
        lBand[std::size_t(i) * band + (j - (i - band))] = e.value();
      }
    }
  cYf = cY;
  cZf = cZ;
  cYfInv.resize(cYf.size());
  cZfInv.resize(cZf.size());
  for (std::size_t f = 0; f < cYf.size(); ++f) cYfInv[f] = cYf[f] > 0 ? 1.0 / cYf[f] : 0.0;
  for (std::size_t f = 0; f < cZf.size(); ++f) cZfInv[f] = cZf[f] > 0 ? 1.0 / cZf[f] : 0.0;
  factored = true;
}

RISER_AVX2_CLONES void SimpleSolver::Impl::solveBand(const std::vector<double>& b, double* w) {
  // L L^T x = b on the band: w[band + i] holds b_i, then y_i, then x_i; w[0 .. band) stay zero so
  // that every row has exactly `band` terms. Forward: y_i = (b_i - sum_t L_i,t y) / L_ii, the
  // terms before the last as four partial sums (fixed order: deterministic), then the last one,
  // L_i,i-1 y_i-1: it is the only term on the recurrence, so y_i-1 stays in a register and the
  // rest is computed ahead. Backward by rows of L: once x_i is known, subtract L_ik x_i from the
  // k < i (a contiguous axpy), the element i-1 first and in a register (the next x).
  const int nb = band;
  double* y = w + nb;
  for (int i = 0; i < nc; ++i) y[i] = b[i];
  double prev = 0.0;  // y_i-1 (the padding's zero for i = 0)
  for (int i = 0; i < nc; ++i) {
    const double* row = lBand.data() + std::size_t(i) * nb;
    const double* yy = y + i - nb;
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int t = 0;
    for (; t + 4 <= nb - 1; t += 4) {
      s0 += row[t] * yy[t];
      s1 += row[t + 1] * yy[t + 1];
      s2 += row[t + 2] * yy[t + 2];
      s3 += row[t + 3] * yy[t + 3];
    }
    for (; t < nb - 1; ++t) s0 += row[t] * yy[t];
    prev = ((y[i] - ((s0 + s1) + (s2 + s3))) - row[nb - 1] * prev) * invDiag[i];
    y[i] = prev;
  }
  double cur = y[nc - 1];  // y_i less the contributions of every row below i
  for (int i = nc - 1; i >= 0; --i) {
    const double xi = cur * invDiag[i];
    y[i] = xi;
    const double* row = lBand.data() + std::size_t(i) * nb;
    double* yy = y + i - nb;
    cur = yy[nb - 1] - row[nb - 1] * xi;  // row i is the last contribution to element i-1
    for (int t = 0; t < nb - 1; ++t) yy[t] -= row[t] * xi;
  }
  for (int t = 0; t < nb; ++t) w[t] = 0.0;  // the padding took the updates of rows < band
}

std::vector<double> SimpleSolver::factorState() const {
  const Impl& m = *impl_;
  if (!m.factored) return {};
  std::vector<double> out(m.cYf);
  out.insert(out.end(), m.cZf.begin(), m.cZf.end());
  return out;
}

void SimpleSolver::restoreFactorState(const std::vector<double>& state) {
  Impl& m = *impl_;
  if (state.empty()) {
    m.factored = false;
    return;
  }
  if (state.size() != static_cast<std::size_t>(m.nfy + m.nfz))
    throw SolverError("gas: checkpointed factor state has " + std::to_string(state.size()) + " values, expected " +
                      std::to_string(m.nfy + m.nfz));
  m.cY.assign(state.begin(), state.begin() + m.nfy);
  m.cZ.assign(state.begin() + m.nfy, state.end());
  m.assembleAndFactor();
}

SimpleSolver::SimpleSolver(const GasGrid& grid, const SimpleSettings& settings)
    : grid_(grid), set_(settings) {
  auto bad = [](const std::string& what) { throw SceneError("gas: " + what); };
  if (grid_.ny < 2 || grid_.nz < 2) bad("grid needs ny >= 2 and nz >= 2 cells");
  if (!(grid_.dy > 0) || !(grid_.dz > 0)) bad("cell sizes dy, dz must be > 0");
  if (!(set_.density > 0)) bad("density must be > 0");
  if (!(set_.superficial_velocity > 0))
    bad("superficial_velocity must be > 0 (it also scales the residuals)");
  if (!(set_.eps_min > 0) || set_.eps_min > 1) bad("eps_min must be in (0, 1]");
  if (!(set_.tolerance > 0)) bad("tolerance must be > 0");
  if (set_.max_iterations < 1) bad("max_iterations must be >= 1");
  if (!(set_.relax_velocity > 0 && set_.relax_velocity <= 1)) bad("relax_velocity must be in (0, 1]");
  if (!(set_.relax_pressure > 0 && set_.relax_pressure <= 1)) bad("relax_pressure must be in (0, 1]");
  if (set_.momentum_sweeps < 1) bad("momentum_sweeps must be >= 1");
  if (!(set_.refactor_tolerance >= 0)) bad("refactor_tolerance must be >= 0");
  impl_ = std::make_shared<Impl>(grid_, set_);
}

void SimpleSolver::initialise(GasState& s) const {
  s.resize(grid_);
  std::fill(s.uy.begin(), s.uy.end(), 0.0);
  std::fill(s.uz.begin(), s.uz.end(), set_.superficial_velocity);
  std::fill(s.p.begin(), s.p.end(), 0.0);
  std::fill(s.eps.begin(), s.eps.end(), 1.0);
  if (set_.boundaries == SimpleSettings::Boundaries::ClosedBox)
    std::fill(s.uz.begin(), s.uz.end(), 0.0);
}

SimpleReport SimpleSolver::step(GasState& s, const std::vector<double>& epsNew,
                                const std::vector<double>& fy, const std::vector<double>& fz,
                                double dt, const std::vector<double>* dragB) {
  Impl& m = *impl_;
  const int ny = m.ny, nz = m.nz, nc = m.nc;
  if (int(epsNew.size()) != nc || int(fy.size()) != nc || int(fz.size()) != nc ||
      int(s.eps.size()) != nc || int(s.p.size()) != nc || int(s.uy.size()) != m.nfy ||
      int(s.uz.size()) != m.nfz || (dragB && int(dragB->size()) != nc))
    throw Error("gas: SimpleSolver::step called with arrays not sized for the grid");
  if (!(dt > 0)) throw Error("gas: SimpleSolver::step needs dt > 0");
  for (int c = 0; c < nc; ++c)
    if (!(epsNew[c] >= set_.eps_min * (1 - 1e-12)) || !(epsNew[c] <= 1 + 1e-12) ||
        !std::isfinite(fy[c]) || !std::isfinite(fz[c]) || (dragB && !(std::isfinite((*dragB)[c]) && (*dragB)[c] >= 0))) {
      std::ostringstream os;
      os << "gas: bad input in cell " << c << " (j = " << c % ny << ", k = " << c / ny
         << "): eps = " << epsNew[c] << " (must be in [eps_min, 1]), F = (" << fy[c] << ", "
         << fz[c] << ")";
      if (dragB) os << ", drag coefficient B = " << (*dragB)[c] << " (must be finite and >= 0)";
      throw SolverError(os.str());
    }

  // Per-step data: face eps, body accelerations, old velocities, boundary values.
  m.faceEps(epsNew, m.epsY, m.epsZ);
  for (int k = 0; k < nz; ++k)
    for (int j = 1; j < ny; ++j) {
      const int f = m.fy(j, k);
      m.accY[f] = 0.5 * (fy[m.cell(j - 1, k)] + fy[m.cell(j, k)]) / (m.rho * m.epsY[f]);
      m.dragY[f] = dragB ? 0.5 * ((*dragB)[m.cell(j - 1, k)] + (*dragB)[m.cell(j, k)]) / (m.rho * m.epsY[f]) : 0.0;
    }
  for (int k = 1; k <= nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int f = m.fz(j, k);
      const double F = k < nz ? 0.5 * (fz[m.cell(j, k - 1)] + fz[m.cell(j, k)])
                              : fz[m.cell(j, nz - 1)];
      m.accZ[f] = F / (m.rho * m.epsZ[f]);
      const double B = !dragB ? 0.0
                       : k < nz ? 0.5 * ((*dragB)[m.cell(j, k - 1)] + (*dragB)[m.cell(j, k)])
                                : (*dragB)[m.cell(j, nz - 1)];
      m.dragZ[f] = B / (m.rho * m.epsZ[f]);
    }
  for (int k = 0; k < nz; ++k) s.uy[m.fy(0, k)] = s.uy[m.fy(ny, k)] = 0.0;
  for (int j = 0; j < ny; ++j) {
    if (m.closed) {
      s.uz[m.fz(j, 0)] = s.uz[m.fz(j, nz)] = 0.0;
    } else {
      s.uz[m.fz(j, 0)] = set_.superficial_velocity / m.epsZ[m.fz(j, 0)];  // eps uz = U
    }
  }
  m.uyOld = s.uy;  // same sizes: no allocation
  m.uzOld = s.uz;
  m.prepareStep(s, epsNew, dt);

  const double au = set_.relax_velocity, ap = set_.relax_pressure;
  SimpleReport rep;
  bool staleUsed = false;
  double lastCombined = 0;
  for (int it = 0;; ++it) {
    m.buildCoefficients(s, dt, au);
    const double rc = m.continuity(s);
    const bool jacobi = set_.momentum_solver == SimpleSettings::MomentumSolver::Jacobi;
    const double rm = m.momentumResidualAndRhs(s, au, jacobi);
    rep.iterations = it;
    rep.residual = rc;
    rep.momentum_residual = rm;
    if (!std::isfinite(rc) || !std::isfinite(rm)) {
      std::ostringstream os;
      os << "gas: non-finite residual after " << it << " SIMPLE iterations (continuity worst cell "
         << m.worstContinuityCell() << ", momentum worst cell " << m.worstMomentumCell() << ")";
      throw SolverError(os.str());
    }
    if (rc <= set_.tolerance && rm <= m.mom_tol) {
      rep.converged = true;
      break;
    }
    if (it >= set_.max_iterations) break;
    // Did the last iteration, done with a stale factor, fail to halve the residual?
    const double combined = std::max(rc / set_.tolerance, rm / m.mom_tol);
    const bool stalled = staleUsed && it > 0 && combined > 0.5 * lastCombined;
    lastCombined = combined;

    if (jacobi)
      m.takeJacobiUpdate(s);
    else
      m.sweepMomentum(s, set_.momentum_sweeps);
    // d_f and C_f stay those built from the start-of-iteration velocities
    m.continuity(s);  // m.mass <- imbalance of u*

    // Staleness of the factor: largest relative change of a correction coefficient.
    const double stale = m.stale;
    const double rtol = set_.refactor_tolerance;
    const bool refactor = !m.factored || stale > rtol || (stalled && stale > 0.125 * rtol);
    if (refactor) {
      m.assembleAndFactor();
      ++rep.factorizations;
    }
    staleUsed = stale > 0 && !refactor;

    for (int c = 0; c < nc; ++c) m.rhs[c] = -m.mass[c];
    if (m.closed) m.rhs[0] = 0.0;
    m.solveBand(m.rhs, m.work.data());
    const double* pc = m.work.data() + m.band;

    for (int k = 0; k < nz; ++k)
      for (int j = 1; j < ny; ++j) {
        const int f = m.fy(j, k);
        s.uy[f] += m.dY[f] * (pc[m.cell(j - 1, k)] - pc[m.cell(j, k)]);
      }
    const int kmax = m.closed ? nz - 1 : nz;
    for (int k = 1; k <= kmax; ++k)
      for (int j = 0; j < ny; ++j) {
        const int f = m.fz(j, k);
        const double above = k < nz ? pc[m.cell(j, k)] : 0.0;  // outlet: p' = 0
        s.uz[f] += m.dZ[f] * (pc[m.cell(j, k - 1)] - above);
      }
    for (int c = 0; c < nc; ++c) s.p[c] += ap * pc[c];
  }
  // the worst cells of the residuals at exit (the last evaluation: both maxima are of the state returned)
  rep.worst_cell = m.worstContinuityCell();
  rep.momentum_worst_cell = m.worstMomentumCell();
  if (!rep.converged)
    rep.failing_cell = rep.residual / set_.tolerance >= rep.momentum_residual / m.mom_tol
                           ? rep.worst_cell
                           : rep.momentum_worst_cell;
  s.eps = epsNew;  // same size: no allocation
  return rep;
}

void SimpleSolver::cellFields(const GasState& s, CellFields& out) const {
  const int ny = grid_.ny, nz = grid_.nz, nc = grid_.cells();
  const double dy = grid_.dy, dz = grid_.dz;
  out.uy.resize(nc);
  out.uz.resize(nc);
  out.duzdy.resize(nc);
  out.curl.resize(nc);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int c = k * ny + j;
      out.uy[c] = 0.5 * (s.uy[k * (ny + 1) + j] + s.uy[k * (ny + 1) + j + 1]);
      out.uz[c] = 0.5 * (s.uz[k * ny + j] + s.uz[(k + 1) * ny + j]);
    }
  // Central differences of the cell-centred values. Boundaries, consistent with the ghosts of
  // the momentum equations:
  // - walls (free slip): mirrored ghost uz(-1) = uz(0), so duz/dy = (uz(1) - uz(0)) / (2 dy) in
  //   the wall cell (the mean of the wall's zero gradient and the gradient one cell in);
  // - inlet (uy = 0 on z = 0): odd ghost uy(-1) = -uy(0); closed-box bottom/top and the outlet
  //   (zero normal gradient): mirrored ghost.
  const bool closed = set_.boundaries == SimpleSettings::Boundaries::ClosedBox;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int c = k * ny + j;
      const double uzW = j > 0 ? out.uz[c - 1] : out.uz[c];
      const double uzE = j < ny - 1 ? out.uz[c + 1] : out.uz[c];
      const double uyS = k > 0 ? out.uy[c - ny] : (closed ? out.uy[c] : -out.uy[c]);
      const double uyN = k < nz - 1 ? out.uy[c + ny] : out.uy[c];
      out.duzdy[c] = (uzE - uzW) / (2 * dy);
      out.curl[c] = out.duzdy[c] - (uyN - uyS) / (2 * dz);
    }
}

void SimpleSolver::faceFluxes(const GasState& s, std::vector<double>& fluxY,
                              std::vector<double>& fluxZ) const {
  const Impl& m = *impl_;
  fluxY.resize(m.nfy);
  fluxZ.resize(m.nfz);
  m.faceEps(s.eps, fluxY, fluxZ);
  for (int f = 0; f < m.nfy; ++f) fluxY[f] *= s.uy[f];
  for (int f = 0; f < m.nfz; ++f) fluxZ[f] *= s.uz[f];
}

}  // namespace riser::gas
