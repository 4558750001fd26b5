#pragma once
//! The settings of the SIMPLE gas solver and their defaults: plain data, the one source of the gas
//! numerics' defaults, below both the scene and the solver. The scene's GasParams
//! (core/scene/Scene.hpp) takes its defaults from kSimpleDefaults, the solver (core/gas/Simple.hpp)
//! runs with a SimpleSettings, and gas::settingsOf (core/gas/Coupling.hpp) maps a scene onto one.
//! Why the defaults are what they are (iteration counts per relaxation and momentum solver):
//! docs/PERFORMANCE.md, "The SIMPLE defaults".

namespace riser::gas {

//! How each outer iteration solves the (linearised, under-relaxed) momentum systems for u*
//! (SimpleSettings::momentum_solver); the scene's gas.momentum_solver is this enum.
enum class MomentumSolver { Jacobi, GaussSeidel };

struct SimpleSettings {
  double density = 1.205;            // [kg/m^3] rho_f
  double superficial_velocity = 5;   // [m/s] U: eps uz at the inlet
  double eps_min = 0.4;              // [-] floor for the solve (counted by the caller's deposit)
  double tolerance = 1e-6;           // [-] scaled continuity residual for convergence
  int max_iterations = 200;          // outer SIMPLE iterations per step
  double relax_velocity = 1.0;       // [-] under-relaxation of the velocity (measured: see above)
  double relax_pressure = 1.0;       // [-] under-relaxation of the pressure correction
  //! Scaled momentum residual for convergence (see Simple.cpp); <= 0 means "same as tolerance".
  double momentum_tolerance = 0;     // [-]
  //! Jacobi: one Jacobi update from the current velocities, computed in the same pass as the
  //! momentum residual (no separate sweep). GaussSeidel: `momentum_sweeps` symmetric Gauss-Seidel
  //! sweeps (fewer outer iterations at CFL >> 1).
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
