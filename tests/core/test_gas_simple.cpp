//! The gas phase (docs/MODEL.md §7) against the "Gas phase" cases of docs/VERIFICATION.md.
//! Unit tests of riser::gas::SimpleSolver; the step loop's own use of it is tested elsewhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "core/gas/Coupling.hpp"
#include "core/gas/Simple.hpp"

using namespace riser::gas;
using riser::Geometry;

namespace {
//! Patankar's steady-state relaxation pair (0.7 / 0.3): these verification cases were written
//! for the solver's robust setting, not the riser's 1 / 1 default.
SimpleSettings patankarSettings() {
  SimpleSettings s;
  s.relax_velocity = 0.7;
  s.relax_pressure = 0.3;
  return s;
}
}  // namespace

namespace {

constexpr double kPi = std::numbers::pi;

//! Independent evaluation of the discrete continuity residual of Simple.cpp from the returned
//! state: max_c |(eps_new - eps_old) dy dz / dt + sum_f eps_f u_f A_f| / (U dy).
double continuityResidual(const SimpleSolver& solver, const GasState& s,
                          const std::vector<double>& epsOld, double dt, double U,
                          int* worst = nullptr) {
  const GasGrid& g = solver.grid();
  std::vector<double> fy, fz;
  solver.faceFluxes(s, fy, fz);
  double r = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j) {
      const int c = k * g.ny + j;
      const double m = (s.eps[c] - epsOld[c]) * g.dy * g.dz / dt +
                       g.dy * (fz[(k + 1) * g.ny + j] - fz[k * g.ny + j]) +
                       g.dz * (fy[k * (g.ny + 1) + j + 1] - fy[k * (g.ny + 1) + j]);
      if (std::abs(m) / (U * g.dy) > r) {
        r = std::abs(m) / (U * g.dy);
        if (worst) *worst = c;
      }
    }
  return r;
}

//! Steps with a frozen eps until a step starts converged (no SIMPLE iteration needed): the
//! steady state of the discrete equations. Returns the number of steps.
int marchToSteady(SimpleSolver& solver, GasState& s, const std::vector<double>& eps,
                  const std::vector<double>& fy, const std::vector<double>& fz, double dt,
                  int max_steps) {
  for (int n = 1; n <= max_steps; ++n) {
    const SimpleReport r = solver.step(s, eps, fy, fz, dt);
    EXPECT_TRUE(r.converged) << "step " << n << " residual " << r.residual << " momentum "
                             << r.momentum_residual;
    if (r.converged && r.iterations == 0) return n;
  }
  ADD_FAILURE() << "no steady state after " << max_steps << " steps";
  return max_steps;
}

}  // namespace

// Reference: docs/VERIFICATION.md "Gas phase", frozen eps(z) steady flow. With eps(z) only and no
// force, continuity gives eps uz = U exactly and the -eps grad p form integrates to Bernoulli,
// p = p0 + (rho U^2 / 2)(1/eps0^2 - 1/eps^2), here with p0 = 0 at the outlet z = L.
// The scheme is first order (upwind convection; the outlet face takes the last cell's eps), so
// the pressure error must halve per refinement.
TEST(GasSimple, FrozenEpsZBernoulli) {
  const double L = 2.0, W = 0.08, U = 5.0, rho = 1.205;
  auto epsOf = [&](double z) { return 0.725 + 0.225 * std::cos(kPi * z / L); };  // 0.95 -> 0.5
  const double dpTotal = 0.5 * rho * U * U * (1 / (0.5 * 0.5) - 1 / (0.95 * 0.95));
  std::vector<double> errors;
  for (int nz : {50, 100, 200, 400}) {
    GasGrid g{4, nz, W / 4, L / nz};
    SimpleSettings set = patankarSettings();
    set.density = rho;
    set.superficial_velocity = U;
    set.tolerance = 1e-13;  // drive to round-off for the eps uz = U check
    set.max_iterations = 500;
    SimpleSolver solver(g, set);
    GasState s;
    solver.initialise(s);
    std::vector<double> eps(g.cells()), zero(g.cells(), 0.0);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < g.ny; ++j) eps[k * g.ny + j] = epsOf((k + 0.5) * g.dz);
    s.eps = eps;  // frozen: no storage term
    const int steps = marchToSteady(solver, s, eps, zero, zero, 0.05, 400);

    std::vector<double> fy, fz;
    solver.faceFluxes(s, fy, fz);
    double fluxErr = 0, uyMax = 0;
    for (double f : fz) fluxErr = std::max(fluxErr, std::abs(f - U) / U);
    for (double v : s.uy) uyMax = std::max(uyMax, std::abs(v));
    EXPECT_LT(fluxErr, 1e-12) << "nz = " << nz;
    EXPECT_LT(uyMax, 1e-12 * U);

    const double pOutEps = epsOf(L);
    double perr = 0;
    for (int k = 0; k < nz; ++k) {
      const double e = epsOf((k + 0.5) * g.dz);
      const double exact = 0.5 * rho * U * U * (1 / (pOutEps * pOutEps) - 1 / (e * e));
      for (int j = 0; j < g.ny; ++j)
        perr = std::max(perr, std::abs(s.p[k * g.ny + j] - exact) / dpTotal);
    }
    errors.push_back(perr);
    std::printf("[bernoulli] nz = %4d: steps to steady %d, max |eps uz - U|/U = %.2e, "
                "max |p - p_B| / dp = %.3e\n",
                nz, steps, fluxErr, perr);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double order = std::log2(errors[i - 1] / errors[i]);
    std::printf("[bernoulli] observed order %zu: %.3f\n", i, order);
    EXPECT_GT(order, 0.9);
  }
  EXPECT_LT(errors.back(), 0.01);  // 1st order: below 1 % of the pressure drop at nz = 400
}

// Reference: docs/VERIFICATION.md "Gas phase", uniform supported suspension. The gas carries the
// weight of the particles through the drag reaction F_p,z = -(1 - eps) rho_p g (Eq. 21 with the
// particles at rest on average); gas feels no gravity and particles no pressure gradient, so
// -eps dp/dz = (1 - eps) rho_p g. Riser grid and dt, from the solver's initial state.
TEST(GasSimple, UniformSupportedSuspension) {
  const GasGrid g = gridOf(Geometry{});  // 20 x 100, 4 mm x 20 mm
  SimpleSettings set = patankarSettings();
  SimpleSolver solver(g, set);
  GasState s;
  solver.initialise(s);
  const double eps0 = 0.97, rho_p = 2620, grav = 9.81;
  const std::vector<double> eps(g.cells(), eps0), fy(g.cells(), 0.0),
      fz(g.cells(), -(1 - eps0) * rho_p * grav);
  s.eps = eps;  // particles already there: no storage term on the first step
  const int steps = marchToSteady(solver, s, eps, fy, fz, 5e-4, 200);
  const double target = (1 - eps0) * rho_p * grav;
  double worst = 0;
  for (int k = 1; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j) {
      const double grad = -eps0 * (s.p[k * g.ny + j] - s.p[(k - 1) * g.ny + j]) / g.dz;
      worst = std::max(worst, std::abs(grad - target) / target);
    }
  for (int j = 0; j < g.ny; ++j) {  // outlet half cell to p = 0
    const double grad = -eps0 * (0 - s.p[(g.nz - 1) * g.ny + j]) / (0.5 * g.dz);
    worst = std::max(worst, std::abs(grad - target) / target);
  }
  std::printf("[suspension] steps to steady %d, max relative error of -eps dp/dz: %.3e "
              "(target %.2f Pa/m)\n",
              steps, worst, target);
  EXPECT_LT(worst, 0.01);
  // and the velocity is the plug flow U / eps, to the continuity tolerance
  double duz = 0;
  for (double w : s.uz) duz = std::max(duz, std::abs(w * eps0 / set.superficial_velocity - 1));
  EXPECT_LT(duz, set.tolerance);
}

namespace {

//! The manufactured solution of docs/VERIFICATION.md on the unit square (a = 2 pi):
//!   eps = 0.8 + 0.1 sin(a y) cos(a z),   eps u = (sin(a y) cos(a z), -cos(a y) sin(a z)),
//!   p = cos(a y) cos(a z) / 2,
//! steady, so the source is F_p = rho eps (u . grad) u + eps grad p (Eq. 19 rearranged).
struct Manufactured {
  double rho = 1.0;
  static constexpr double a = 2 * kPi;
  double eps(double y, double z) const { return 0.8 + 0.1 * std::sin(a * y) * std::cos(a * z); }
  double uy(double y, double z) const { return std::sin(a * y) * std::cos(a * z) / eps(y, z); }
  double uz(double y, double z) const { return -std::cos(a * y) * std::sin(a * z) / eps(y, z); }
  double p(double y, double z) const { return 0.5 * std::cos(a * y) * std::cos(a * z); }
  //! Stream function of the flux: eps u = (d psi/dz, -d psi/dy).
  double psi(double y, double z) const { return std::sin(a * y) * std::sin(a * z) / a; }
  //! F_p (y, z) at a point, from the analytic derivatives.
  void source(double y, double z, double& fy, double& fz) const {
    const double sy = std::sin(a * y), cy = std::cos(a * y), sz = std::sin(a * z),
                 cz = std::cos(a * z);
    const double e = 0.8 + 0.1 * sy * cz, ey = 0.1 * a * cy * cz, ez = -0.1 * a * sy * sz;
    const double Fy = sy * cz, Fz = -cy * sz;                      // flux eps u
    const double Fyy = a * cy * cz, Fyz = -a * sy * sz;            // dFy/dy, dFy/dz
    const double Fzy = a * sy * sz, Fzz = -a * cy * cz;            // dFz/dy, dFz/dz
    const double vy = Fy / e, vz = Fz / e;
    const double vyy = (Fyy - vy * ey) / e, vyz = (Fyz - vy * ez) / e;  // d(F/eps) = (dF - u de)/eps
    const double vzy = (Fzy - vz * ey) / e, vzz = (Fzz - vz * ez) / e;
    const double py = -0.5 * a * sy * cz, pz = -0.5 * a * cy * sz;
    fy = rho * e * (vy * vyy + vz * vyz) + e * py;
    fz = rho * e * (vy * vzy + vz * vzz) + e * pz;
  }
};

struct MmsErrors {
  double uy, uz, p;  // RMS errors over the unknowns
  int iterations;  // mean SIMPLE iterations per step
};

//! The manufactured fields are steady, but the steady inviscid problem is ill-posed here: the
//! flux has closed streamlines (four vortex cells), and along a closed streamline the steady
//! Euler equations fix the vorticity only up to a constant per streamline (Prandtl-Batchelor);
//! the scheme's numerical viscosity then selects a different steady state (observed: RMS uz error
//! about 0.7 on every grid from 16^2 to 128^2, not converging). The well-posed version is the
//! initial-value problem: start from the exact fields and march with the source to a fixed time
//! T; the exact solution stays put, the discrete one departs from it by the truncation error,
//! O(h + dt), with dt proportional to h.
MmsErrors solveManufactured(int n, double T, double dtOverH) {
  const Manufactured ms;
  GasGrid g{n, n, 1.0 / n, 1.0 / n};
  SimpleSettings set = patankarSettings();
  set.density = ms.rho;
  set.superficial_velocity = 1.0;  // residual scale only (closed box)
  set.boundaries = SimpleSettings::Boundaries::ClosedBox;
  set.tolerance = 1e-9;
  SimpleSolver solver(g, set);
  GasState s;
  solver.initialise(s);
  std::vector<double> eps(g.cells()), fy(g.cells()), fz(g.cells());
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j) {
      const double y = (j + 0.5) / n, z = (k + 0.5) / n;
      const int c = k * n + j;
      eps[c] = ms.eps(y, z);
      s.p[c] = ms.p(y, z);
      ms.source(y, z, fy[c], fz[c]);
    }
  // Initial velocity: the exact flux integrated over each face (from the stream function
  // psi = sin(a y) sin(a z) / a of eps u) divided by the solver's face eps, so the initial field
  // is discretely divergence-free. Point values of u would carry an O(h^2) discrete divergence
  // whose projection in the first step is a pressure spike ~ h^2 / dt.
  auto psi = [&](double y, double z) { return ms.psi(y, z); };
  for (int k = 0; k < n; ++k)
    for (int j = 1; j < n; ++j)
      s.uy[k * (n + 1) + j] = (psi(double(j) / n, (k + 1.0) / n) - psi(double(j) / n, double(k) / n)) *
                              n / (0.5 * (eps[k * n + j - 1] + eps[k * n + j]));
  for (int k = 1; k < n; ++k)
    for (int j = 0; j < n; ++j)
      s.uz[k * n + j] = -(psi((j + 1.0) / n, double(k) / n) - psi(double(j) / n, double(k) / n)) *
                        n / (0.5 * (eps[(k - 1) * n + j] + eps[k * n + j]));
  s.eps = eps;
  const int steps = std::max(1, int(std::lround(T * n / dtOverH)));  // dt = dtOverH * h
  const double dt = T / steps;
  int iterations = 0;
  for (int i = 0; i < steps; ++i) {
    const SimpleReport r = solver.step(s, eps, fy, fz, dt);
    iterations += r.iterations;
    if (!r.converged) {
      ADD_FAILURE() << "n = " << n << ", step " << i << ": residual " << r.residual
                    << ", momentum " << r.momentum_residual << " after " << r.iterations;
      break;
    }
  }
  MmsErrors e{0, 0, 0, iterations / steps};
  int count = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 1; j < n; ++j, ++count)
      e.uy += std::pow(s.uy[k * (n + 1) + j] - ms.uy(double(j) / n, (k + 0.5) / n), 2);
  e.uy = std::sqrt(e.uy / count);
  count = 0;
  for (int k = 1; k < n; ++k)
    for (int j = 0; j < n; ++j, ++count)
      e.uz += std::pow(s.uz[k * n + j] - ms.uz((j + 0.5) / n, double(k) / n), 2);
  e.uz = std::sqrt(e.uz / count);
  double pm = 0, pem = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j) {
      pm += s.p[k * n + j];
      pem += ms.p((j + 0.5) / n, (k + 0.5) / n);
    }
  pm /= n * n;
  pem /= n * n;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      e.p += std::pow(s.p[k * n + j] - pm - (ms.p((j + 0.5) / n, (k + 0.5) / n) - pem), 2);
  e.p = std::sqrt(e.p / (n * n));
  return e;
}

}  // namespace

// The analytic source above against central finite differences of the exact fields (guards the
// derivation; 1e-6 relative is far below the discretisation errors being measured).
TEST(GasSimple, ManufacturedSourceMatchesFiniteDifferences) {
  const Manufactured ms;
  const double h = 1e-5;
  for (double y : {0.13, 0.41, 0.77})
    for (double z : {0.07, 0.52, 0.91}) {
      auto dy = [&](auto f) { return (f(y + h, z) - f(y - h, z)) / (2 * h); };
      auto dz = [&](auto f) { return (f(y, z + h) - f(y, z - h)) / (2 * h); };
      auto uy = [&](double a, double b) { return ms.uy(a, b); };
      auto uz = [&](double a, double b) { return ms.uz(a, b); };
      auto p = [&](double a, double b) { return ms.p(a, b); };
      const double e = ms.eps(y, z), vy = ms.uy(y, z), vz = ms.uz(y, z);
      const double fyFd = ms.rho * e * (vy * dy(uy) + vz * dz(uy)) + e * dy(p);
      const double fzFd = ms.rho * e * (vy * dy(uz) + vz * dz(uz)) + e * dz(p);
      double fy, fz;
      ms.source(y, z, fy, fz);
      EXPECT_NEAR(fy, fyFd, 1e-6 * (1 + std::abs(fy)));
      EXPECT_NEAR(fz, fzFd, 1e-6 * (1 + std::abs(fz)));
      // and the flux is divergence-free, so continuity holds with the steady eps
      auto Fy = [&](double a, double b) { return ms.eps(a, b) * ms.uy(a, b); };
      auto Fz = [&](double a, double b) { return ms.eps(a, b) * ms.uz(a, b); };
      EXPECT_NEAR(dy(Fy) + dz(Fz), 0.0, 1e-8);
    }
}

// Reference: docs/VERIFICATION.md "Gas phase", manufactured solution on the unit square, as the
// initial-value problem explained at solveManufactured. The closed-box variant of the boundary
// conditions (all four sides impermeable, free slip) matches the solution's zero normal flux on
// every side. Observed order over 3 refinements, >= 0.9 (upwind), for uy, uz and p.
TEST(GasSimple, ManufacturedSolutionOrder) {
  // T = 0.025 with dt = 0.2 h (CFL about 0.25, the riser runs at 0.125): n / 8 steps.
  std::vector<MmsErrors> e;
  const std::vector<int> grids{16, 32, 64, 128};
  for (int n : grids) {
    e.push_back(solveManufactured(n, 0.025, 0.2));
    std::printf("[mms] T = 0.025, n = %3d: RMS error uy %.4e, uz %.4e, p %.4e "
                "(%d SIMPLE iterations per step)\n",
                n, e.back().uy, e.back().uz, e.back().p, e.back().iterations);
  }
  for (std::size_t i = 1; i < e.size(); ++i) {
    const double oy = std::log2(e[i - 1].uy / e[i].uy), oz = std::log2(e[i - 1].uz / e[i].uz),
                 op = std::log2(e[i - 1].p / e[i].p);
    std::printf("[mms] observed order %d -> %d: uy %.3f, uz %.3f, p %.3f\n", grids[i - 1],
                grids[i], oy, oz, op);
    EXPECT_GE(oy, 0.9);
    EXPECT_GE(oz, 0.9);
    // The pressure error at T is the sum of the instantaneous spatial error (first order
    // cleanly, see ManufacturedPressureConsistency) and the response to the grown velocity
    // error; the two do not scale alike on coarse grids (observed 0.65, 0.86, 0.94), so only
    // the finest refinement is held to 0.9, and every refinement must reduce the error.
    EXPECT_GT(op, i + 1 == e.size() ? 0.9 : 0.5);
  }
}

// Reference: docs/VERIFICATION.md "Gas phase", manufactured solution: the spatial discretisation of
// the momentum-pressure coupling alone. One short step (dt = 1e-3) from the exact, discretely
// divergence-free fields: the pressure is then the discrete pressure of the exact flow, and its
// error is the pressure part of the truncation error, first order for upwind convection.
TEST(GasSimple, ManufacturedPressureConsistency) {
  std::vector<MmsErrors> e;
  const std::vector<int> grids{16, 32, 64, 128};
  for (int n : grids) {
    e.push_back(solveManufactured(n, 1e-3, 1e-3 * n));  // one step
    std::printf("[mms-1step] n = %3d: RMS error p %.4e\n", n, e.back().p);
  }
  for (std::size_t i = 1; i < e.size(); ++i) {
    const double op = std::log2(e[i - 1].p / e[i].p);
    std::printf("[mms-1step] observed order of p %d -> %d: %.3f\n", grids[i - 1], grids[i], op);
    EXPECT_GE(op, 0.9);
  }
}

namespace {

//! A synthetic riser load on the paper's 20 x 100 grid (no particles in this unit test): a dense
//! blob (eps down to 0.85) moving up at 1 m/s and swaying across, on a background eps(z), with
//! the drag reaction of particles moving at (0, v_p) with a linearised drag that holds them up
//! at a slip of v_t: F_p = -(1 - eps) rho_p g (u_gas - v_particle) / v_t, evaluated from the
//! gas field of the previous step (as the step loop does). Optionally per-cell shot noise like
//! nearest-cell counts of ~37 simulated particles (one particle is d eps = 1.9e-4), as an AR(1)
//! process with a step-to-step change of about 4e-4.
//! (Note for the coupling: this explicit drag reaction relaxes the gas at the rate
//! (1 - eps) rho_p / (eps rho_f tau_p), tau_p = v_t / g = 0.39 s; that exceeds 2/dt = 4000/s
//! for a solid fraction above about 0.4, so the dense floored cells are where explicit two-way
//! coupling at dt = 5e-4 can go unstable.)
struct RiserLoad {
  GasGrid g = gridOf(Geometry{});
  std::vector<double> eps, fy, fz, noise;
  std::mt19937_64 rng{12345};
  std::normal_distribution<double> normal{0.0, 1.0};
  explicit RiserLoad(const GasGrid& grid)
      : g(grid), eps(g.cells()), fy(g.cells()), fz(g.cells()), noise(g.cells(), 0.0) {}
  void at(double t, bool withNoise, const CellFields& gas) {
    const double W = g.ny * g.dy, L = g.nz * g.dz;
    const double y0 = W * (0.5 + 0.25 * std::sin(2 * kPi * 2 * t)), z0 = 0.4 + 1.0 * t;
    const double rho_p = 2620, grav = 9.81, vt = 3.83, vp = 1.0;
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j) {
        const int c = k * g.ny + j;
        const double y = (j + 0.5) * g.dy, z = (k + 0.5) * g.dz;
        const double r2 = std::pow((y - y0) / 0.015, 2) + std::pow((z - z0) / 0.1, 2);
        if (withNoise) {
          const double rho = 0.945;  // sqrt(2 (1 - rho)) * sigma ~ 4e-4 per step
          noise[c] = rho * noise[c] + std::sqrt(1 - rho * rho) * 1.2e-3 * normal(rng);
        }
        eps[c] = std::clamp(0.97 - 0.02 * z / L - 0.12 * std::exp(-r2) + noise[c], 0.4, 1.0);
        const double beta = (1 - eps[c]) * rho_p * grav / vt;
        fz[c] = -beta * (gas.uz[c] - vp);
        fy[c] = -beta * gas.uy[c];
      }
  }
};

//! The developed synthetic riser flow: from the initial state, `steps` converged steps of the
//! moving load (cell fields refreshed each step, as the coupling does).
void warmUp(SimpleSolver& solver, GasState& s, RiserLoad& load, CellFields& gas, double dt, int steps) {
  solver.initialise(s);
  solver.cellFields(s, gas);
  load.at(0, true, gas);
  s.eps = load.eps;
  for (int n = 1; n <= steps; ++n) {
    solver.cellFields(s, gas);
    load.at(n * dt, true, gas);
    ASSERT_TRUE(solver.step(s, load.eps, load.fy, load.fz, dt).converged) << "warm-up " << n;
  }
}
}  // namespace

// Reference: docs/VERIFICATION.md "Gas phase", mass: the discrete continuity residual after each
// converged SIMPLE step is below the stated tolerance. eps changes in time (storage term), the
// residual is recomputed here from the returned state (faceFluxes) and the two eps, independently
// of the solver's own report, and must agree with it.
TEST(GasSimple, TransientContinuityResidualPerStep) {
  const GasGrid g = gridOf(Geometry{});
  SimpleSettings set = patankarSettings();
  SimpleSolver solver(g, set);
  GasState s;
  solver.initialise(s);
  RiserLoad load(g);
  CellFields gas;
  solver.cellFields(s, gas);
  load.at(0, false, gas);
  s.eps = load.eps;
  const double dt = 5e-4;
  int worstStep = -1, iterations = 0, maxIterations = 0, factorizations = 0;
  double worst = 0;
  const int steps = 600;  // 0.3 s: the blob moves 0.3 m and sways 1.2 periods
  for (int n = 1; n <= steps; ++n) {
    const std::vector<double> epsOld = s.eps;
    solver.cellFields(s, gas);
    load.at(n * dt, false, gas);
    const SimpleReport r = solver.step(s, load.eps, load.fy, load.fz, dt);
    ASSERT_TRUE(r.converged) << "step " << n << ": residual " << r.residual << " (cell "
                             << r.worst_cell << "), momentum " << r.momentum_residual;
    const double mine = continuityResidual(solver, s, epsOld, dt, set.superficial_velocity);
    ASSERT_LE(mine, set.tolerance) << "step " << n;
    ASSERT_NEAR(mine, r.residual, 1e-9 * set.tolerance + 1e-6 * r.residual) << "step " << n;
    if (mine > worst) {
      worst = mine;
      worstStep = n;
    }
    iterations += r.iterations;
    maxIterations = std::max(maxIterations, r.iterations);
    factorizations += r.factorizations;
  }
  std::printf("[transient] %d steps: worst continuity residual %.2e (step %d), mean %.2f / max %d "
              "SIMPLE iterations, %d factorizations\n",
              steps, worst, worstStep, double(iterations) / steps, maxIterations, factorizations);
  // the storage term was real: the gas must have been pushed around by the moving blob
  double uyMax = 0;
  for (double v : s.uy) uyMax = std::max(uyMax, std::abs(v));
  EXPECT_GT(uyMax, 0.01);
}

// Reference: Simple.cpp / Patankar: the inner momentum solver only produces u* for the outer
// iteration, so the converged step cannot depend on it. One step of the developed synthetic
// riser flow (shot noise, warmUp) from the same state, with one Jacobi update per
// outer iteration and with symmetric Gauss-Seidel sweeps, at relaxation 1 / 1 and 0.7 / 0.3:
// the four results agree to the size of the tolerance, and each satisfies the discrete
// continuity equation within it. Bound: both states have scaled residuals <= tol = 1e-6 (a
// velocity change of tol U that the momentum equations still ask for), so they may differ by a
// small multiple of tol U; 10 tol U is asserted.
TEST(GasSimple, JacobiAndGaussSeidelGiveTheSameStep) {
  const GasGrid g = gridOf(Geometry{});
  SimpleSettings warmSet = patankarSettings();
  SimpleSolver warm(g, warmSet);
  GasState s0;
  RiserLoad load(g);
  CellFields gas;
  const double dt = 5e-4;
  warmUp(warm, s0, load, gas, dt, 100);
  if (HasFatalFailure()) return;
  warm.cellFields(s0, gas);
  load.at(101 * dt, true, gas);
  using MS = MomentumSolver;
  std::vector<GasState> out;
  for (const double relax : {1.0, 0.7})
    for (const MS ms : {MS::Jacobi, MS::GaussSeidel}) {
      SimpleSettings set = patankarSettings();
      set.relax_velocity = relax;
      set.relax_pressure = relax == 1.0 ? 1.0 : 0.3;
      set.momentum_solver = ms;
      SimpleSolver solver(g, set);
      GasState s = s0;
      const SimpleReport r = solver.step(s, load.eps, load.fy, load.fz, dt);
      ASSERT_TRUE(r.converged) << "relax " << relax << " solver " << int(ms);
      EXPECT_LE(continuityResidual(solver, s, s0.eps, dt, set.superficial_velocity), set.tolerance);
      std::printf("[inner solver] relax %.1f/%.1f, %s: %d iterations\n", set.relax_velocity, set.relax_pressure,
                  ms == MS::Jacobi ? "jacobi" : "gauss_seidel", r.iterations);
      out.push_back(s);
    }
  const double U = warmSet.superficial_velocity, tol = warmSet.tolerance;
  for (std::size_t a = 1; a < out.size(); ++a) {
    double du = 0;
    for (std::size_t f = 0; f < out[0].uy.size(); ++f) du = std::max(du, std::abs(out[a].uy[f] - out[0].uy[f]));
    for (std::size_t f = 0; f < out[0].uz.size(); ++f) du = std::max(du, std::abs(out[a].uz[f] - out[0].uz[f]));
    std::printf("[inner solver] result %zu vs jacobi 1/1: max |du| = %.3e U\n", a, du / U);
    EXPECT_LE(du, 10 * tol * U) << "result " << a;
  }
}

// Reference: docs/VERIFICATION.md "Gas phase": a non-converged step is reported, never passed
// silently. A dense blob appears at once in a plug flow (hard: the gas must be pushed out of it
// within one step) and the iteration limit is 2.
TEST(GasSimple, IterationLimitIsReportedNotConverged) {
  const GasGrid g = gridOf(Geometry{});
  SimpleSettings set = patankarSettings();
  set.max_iterations = 2;
  SimpleSolver solver(g, set);
  GasState s;
  solver.initialise(s);
  std::vector<double> eps(g.cells(), 1.0), zero(g.cells(), 0.0);
  const int jc = 5, kc = 60;  // blob centre
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      eps[k * g.ny + j] = 1 - 0.5 * std::exp(-std::pow((j - jc) / 2.0, 2) - std::pow((k - kc) / 2.0, 2));
  const std::vector<double> epsOld = s.eps;
  const SimpleReport r = solver.step(s, eps, zero, zero, 5e-4);
  std::printf("[limit] iterations %d, converged %d, continuity %.3e (cell %d), momentum %.3e "
              "(cell %d), failing cell %d\n",
              r.iterations, int(r.converged), r.residual, r.worst_cell, r.momentum_residual,
              r.momentum_worst_cell, r.failing_cell);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_TRUE(r.residual > set.tolerance || r.momentum_residual > set.tolerance);
  // the residual reported is that of the returned state
  EXPECT_NEAR(continuityResidual(solver, s, epsOld, 5e-4, set.superficial_velocity), r.residual,
              1e-9 * r.residual + 1e-15);
  // the failing cell is in or next to the blob
  ASSERT_GE(r.failing_cell, 0);
  EXPECT_LE(std::abs(r.failing_cell % g.ny - jc), 4);
  EXPECT_LE(std::abs(r.failing_cell / g.ny - kc), 4);
  // and with the default limit the same step converges
  SimpleSettings relaxed = patankarSettings();
  SimpleSolver solver2(g, relaxed);
  GasState s2;
  solver2.initialise(s2);
  const SimpleReport r2 = solver2.step(s2, eps, zero, zero, 5e-4);
  EXPECT_TRUE(r2.converged) << r2.residual << " " << r2.momentum_residual;
  std::printf("[limit] default limit: converged after %d iterations\n", r2.iterations);
}

// Reference: Simple.hpp / Simple.cpp cellFields: face averages, central differences, mirrored
// (free-slip) ghosts at the walls, odd ghost for uy at the inlet. Hand-set linear fields.
TEST(GasSimple, CellFieldsGradientsAndCurl) {
  const GasGrid g{6, 8, 0.01, 0.02};
  SimpleSolver solver(g, patankarSettings());
  GasState s;
  solver.initialise(s);
  const double a = 30.0, b = -7.0;  // uz = 5 + a y, uy = b z (uy at the walls left at b z too)
  for (int k = 0; k <= g.nz; ++k)
    for (int j = 0; j < g.ny; ++j) s.uz[k * g.ny + j] = 5 + a * (j + 0.5) * g.dy;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j <= g.ny; ++j) s.uy[k * (g.ny + 1) + j] = b * (k + 0.5) * g.dz;
  CellFields f;
  solver.cellFields(s, f);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j) {
      const int c = k * g.ny + j;
      EXPECT_NEAR(f.uz[c], 5 + a * (j + 0.5) * g.dy, 1e-12);
      EXPECT_NEAR(f.uy[c], b * (k + 0.5) * g.dz, 1e-12);
      // wall cells: mirrored ghost halves the one-sided gradient
      const double dUz = (j == 0 || j == g.ny - 1) ? 0.5 * a : a;
      EXPECT_NEAR(f.duzdy[c], dUz, 1e-9) << j << " " << k;
      // inlet row: odd ghost (uy = 0 at z = 0): (uy(1) + uy(0)) / (2 dz) = b; top row:
      // mirrored ghost: b / 2
      const double dUy = k == g.nz - 1 ? 0.5 * b : b;
      EXPECT_NEAR(f.curl[c], dUz - dUy, 1e-9) << j << " " << k;
    }
}
