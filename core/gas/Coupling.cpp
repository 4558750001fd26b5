#include "core/gas/Coupling.hpp"

#include "core/run/Simulation.hpp"

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <vector>

#include "core/gas/Weighting.hpp"
#include "core/physics/Lift.hpp"
#include "core/util/Errors.hpp"

namespace riser {

namespace gas {

GasGrid gridOf(const Geometry& g) { return {g.ny, g.nz, g.dy(), g.dz()}; }

SimpleSettings settingsOf(const GasParams& g) {
  SimpleSettings set;
  set.density = g.density;
  set.superficial_velocity = g.superficial_velocity;
  set.eps_min = g.eps_min;
  set.tolerance = g.tolerance;
  set.max_iterations = g.max_iterations;
  set.relax_velocity = g.relax_velocity;
  set.relax_pressure = g.relax_pressure;
  set.momentum_solver = g.momentum_solver;
  return set;
}

}  // namespace gas

void Simulation::cicCounts(std::vector<double>& w) const {
  const int ny = coupling_.grid.ny, nz = coupling_.grid.nz;
  const double invDy = 1.0 / coupling_.grid.dy, invDz = 1.0 / coupling_.grid.dz;
  w.assign(coupling_.grid.cells(), 0.0);
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) gas::cicStencil(p_.y[i], p_.z[i], invDy, invDz, ny, nz).deposit(w.data(), 1.0);
}

void Simulation::deposit() {
  const int cells = coupling_.grid.cells();
  const double cellVol = coupling_.grid.dy * coupling_.grid.dz;  // unit depth
  const double alpha = scene_.alpha();
  const double vp = scene_.particles.volume();
  // Eq. 20 (counts after the move: nearest cell, or cloud-in-cell weights) and Eq. 21 (reaction
  // of the fluid forces, deposited by the move kernel with the same weighting).
  if (active_.cic) cicCounts(coupling_.cicCount);
  std::int64_t floored = 0;
  for (int c = 0; c < cells; ++c) {
    const double count = active_.cic ? coupling_.cicCount[c] : static_cast<double>(cells_.count[c]);
    double eps = 1.0 - alpha * count * vp / cellVol;
    coupling_.epsRaw[c] = eps;
    if (eps < scene_.gas.eps_min) {
      ++floored;
      eps = scene_.gas.eps_min;
    }
    coupling_.epsFloored[c] = eps;
    coupling_.fpY[c] = -(alpha / cellVol) * coupling_.forceY[c];
    coupling_.fpZ[c] = -(alpha / cellVol) * coupling_.forceZ[c];
    coupling_.fpK[c] = (alpha / cellVol) * coupling_.forceK[c];  // -dF_p/du of Eq. 21 [kg/(m^3 s)]
  }
  coupling_.flooredThisStep = floored;
}

void Simulation::solveGas() {
  std::int64_t floored = coupling_.flooredThisStep;
  if (!active_.gasSolve) {
    if (!active_.gasOnce || coupling_.solvedOnce) return;
    // One-way coupling: the gas is solved once, for an empty channel, and frozen.
    std::fill(coupling_.epsFloored.begin(), coupling_.epsFloored.end(), 1.0);
    std::fill(coupling_.fpY.begin(), coupling_.fpY.end(), 0.0);
    std::fill(coupling_.fpZ.begin(), coupling_.fpZ.end(), 0.0);
    std::fill(coupling_.fpK.begin(), coupling_.fpK.end(), 0.0);
    floored = 0;
  }
  c_.floored_cells += floored;
  gas::SimpleReport rep;
  try {
    const bool implicitDrag = scene_.gas.drag_coupling == DragCoupling::Implicit;
    rep = coupling_.solver->step(coupling_.state, coupling_.epsFloored, coupling_.fpY, coupling_.fpZ, scene_.numerics.dt, implicitDrag ? &coupling_.fpK : nullptr);
  } catch (const SolverError& e) {
    std::ostringstream os;
    os << "step " << step_ << " (t = " << time() << " s): " << e.what();
    throw SolverError(os.str());
  }
  coupling_.solvedOnce = true;
  c_.last_simple_iterations = rep.iterations;
  c_.last_simple_residual = rep.residual;
  c_.worst_simple_residual = std::max(c_.worst_simple_residual, rep.residual);
  if (!rep.converged) {
    ++c_.unconverged_steps;
    if (c_.unconverged_steps > scene_.gas.max_unconverged_steps) {
      const int cell = rep.failing_cell >= 0 ? rep.failing_cell : rep.worst_cell;
      int j = cell % coupling_.grid.ny, k = cell / coupling_.grid.ny;
      std::ostringstream os;
      os << "step " << step_ << ": SIMPLE did not converge (" << rep.iterations << " iterations, continuity residual "
         << rep.residual << ", momentum residual " << rep.momentum_residual << ", tolerance " << scene_.gas.tolerance
         << ", failing cell " << cell << " = (j "
         << j << ", k " << k << ")); " << c_.unconverged_steps << " non-converged steps exceed gas.max_unconverged_steps = "
         << scene_.gas.max_unconverged_steps;
      throw SolverError(os.str());
    }
  }
  refreshCellFields();
}

void Simulation::refreshCellFields() {
  if (!coupling_.solver) return;
  coupling_.solver->cellFields(coupling_.state, coupling_.fields);
  // Per cell, not per particle: the square root in Saffman's lift (Eq. 9) under nearest weighting.
  for (std::size_t c = 0; c < coupling_.fields.duzdy.size(); ++c) coupling_.rootShear[c] = physics::signedRootShear(coupling_.fields.duzdy[c]);
}

}  // namespace riser
