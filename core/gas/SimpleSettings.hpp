#pragma once
//! The settings of the SIMPLE gas solver (Simple.hpp) and their defaults. These are the one
//! source of the gas numerics' defaults: the scene's GasParams (core/scene/Scene.hpp) takes its
//! defaults from kSimpleDefaults, and gas::settingsOf (Coupling.hpp) maps a scene back onto them.

namespace riser::gas {

//! The solver's grid: ny x nz cells of dy x dz (Simple.hpp). It has no defaults of its own: the
//! scene's Geometry is the one source (gas::gridOf in Coupling.hpp).
struct GasGrid {
  int ny = 0, nz = 0;
  double dy = 0, dz = 0;  // [m]
  int cells() const { return ny * nz; }
};

//! How each outer iteration solves the (linearised, under-relaxed) momentum systems for u*
//! (SimpleSettings::momentum_solver); the scene's gas.momentum_solver is this enum.
enum class MomentumSolver { Jacobi, GaussSeidel };

struct SimpleSettings {
  double density = 1.205;            // [kg/m^3] rho_f
  double superficial_velocity = 5;   // [m/s] U: eps uz at the inlet
  double eps_min = 0.4;              // [-] floor for the solve (counted by the caller's deposit)
  double tolerance = 1e-6;           // [-] scaled continuity residual for convergence
  int max_iterations = 200;          // outer SIMPLE iterations per step
  // 1 / 1 with one Jacobi momentum update per outer iteration: 5.8 SIMPLE iterations per step in
  // the developed U = 5 riser, against 7.3 with 0.8 / 0.8 (Gauss-Seidel, a former default) and 26
  // with Patankar's steady-state pair 0.7 / 0.3; the 20 s U = 4 run (the densest case) completes
  // with it, 0 non-converged steps (docs/PERFORMANCE.md, docs/ACCURACY.md §6). With the explicit
  // drag reaction it diverged at U = 4 (0.8 / 0.8). The stress runs at 10x and 80x the paper's dt
  // also complete with it; Patankar's pair remains the robust fallback if a scene at CFL >> 1
  // does not converge.
  double relax_velocity = 1.0;       // [-]
  double relax_pressure = 1.0;       // [-]
  //! Scaled momentum residual for convergence (see Simple.cpp); <= 0 means "same as tolerance".
  double momentum_tolerance = 0;     // [-]
  //! How each outer iteration solves the (linearised, under-relaxed) momentum systems for u*.
  //! Jacobi: one Jacobi update from the current velocities, computed in the same pass as the
  //! momentum residual (no separate sweep). GaussSeidel: `momentum_sweeps` symmetric Gauss-Seidel
  //! sweeps. At the riser's CFL (~0.1) the systems are strongly diagonally dominant (a_nb / a_P ~
  //! CFL) and the outer iteration, not the inner solve, sets the convergence: measured on the
  //! developed U = 5 riser, one Jacobi update, one forward Gauss-Seidel sweep and a symmetric one
  //! take the same number of outer iterations at relaxation 1 / 1 (docs/PERFORMANCE.md). At
  //! CFL >> 1 Gauss-Seidel converges in fewer outer iterations.
  MomentumSolver momentum_solver = MomentumSolver::Jacobi;
  int momentum_sweeps = 1;  // Gauss-Seidel only
  //! Refactor the pressure-correction matrix when any of its face coefficients has moved by more
  //! than this fraction since the factor was computed (0: refactor every outer iteration, i.e.
  //! textbook SIMPLE). A stale factor is also refreshed when an iteration stalls.
  double refactor_tolerance = 0.25;  // [-]
  //! Boundary conditions. InletOutlet is the riser (docs/MODEL.md §6). ClosedBox, for verification
  //! only (the manufactured solution of docs/VERIFICATION.md has zero normal flux on all four sides):
  //! z = 0 and z = L are impermeable free-slip walls like y = 0, W, and the pressure level is
  //! pinned by p' = 0 in cell 0 (p is defined up to a constant).
  enum class Boundaries { InletOutlet, ClosedBox };
  Boundaries boundaries = Boundaries::InletOutlet;
};

inline constexpr SimpleSettings kSimpleDefaults{};

}  // namespace riser::gas
