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
//! Boundary conditions (docs/MODEL.md §6):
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

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/gas/SimpleImpl.hpp"
#include "core/util/Errors.hpp"

namespace riser::gas {

void GasState::resize(const GasGrid& g) {
  uy.resize(std::size_t(g.ny + 1) * g.nz, 0.0);
  uz.resize(std::size_t(g.ny) * (g.nz + 1), 0.0);
  p.resize(g.cells(), 0.0);
  eps.resize(g.cells(), 1.0);
}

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
    const bool jacobi = set_.momentum_solver == MomentumSolver::Jacobi;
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
