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
  const int ny = grid_.ny, nz = grid_.nz;
  const double invDy = 1.0 / grid_.dy, invDz = 1.0 / grid_.dz;
  w.assign(grid_.cells(), 0.0);
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) gas::cicStencil(p_.y[i], p_.z[i], invDy, invDz, ny, nz).deposit(w.data(), 1.0);
}

void Simulation::deposit() {
  const int cells = grid_.cells();
  const double cellVol = grid_.dy * grid_.dz;  // unit depth
  const double alpha = scene_.alpha();
  const double vp = scene_.particles.volume();
  // Eq. 20 (counts after the move: nearest cell, or cloud-in-cell weights) and Eq. 21 (reaction
  // of the fluid forces, deposited by the move kernel with the same weighting).
  if (active_.cic) cicCounts(cicCount_);
  std::int64_t floored = 0;
  for (int c = 0; c < cells; ++c) {
    const double count = active_.cic ? cicCount_[c] : static_cast<double>(cellCount_[c]);
    double eps = 1.0 - alpha * count * vp / cellVol;
    epsRaw_[c] = eps;
    if (eps < scene_.gas.eps_min) {
      ++floored;
      eps = scene_.gas.eps_min;
    }
    epsFloored_[c] = eps;
    fpY_[c] = -(alpha / cellVol) * forceY_[c];
    fpZ_[c] = -(alpha / cellVol) * forceZ_[c];
    fpK_[c] = (alpha / cellVol) * forceK_[c];  // -dF_p/du of Eq. 21 [kg/(m^3 s)]
  }
  flooredThisStep_ = floored;
}

void Simulation::solveGas() {
  std::int64_t floored = flooredThisStep_;
  if (!active_.gasSolve) {
    if (!active_.gasOnce || gasSolvedOnce_) return;
    // One-way coupling: the gas is solved once, for an empty channel, and frozen.
    std::fill(epsFloored_.begin(), epsFloored_.end(), 1.0);
    std::fill(fpY_.begin(), fpY_.end(), 0.0);
    std::fill(fpZ_.begin(), fpZ_.end(), 0.0);
    std::fill(fpK_.begin(), fpK_.end(), 0.0);
    floored = 0;
  }
  c_.floored_cells += floored;
  gas::SimpleReport rep;
  try {
    const bool implicitDrag = scene_.gas.drag_coupling == DragCoupling::Implicit;
    rep = solver_->step(gas_, epsFloored_, fpY_, fpZ_, scene_.numerics.dt, implicitDrag ? &fpK_ : nullptr);
  } catch (const SolverError& e) {
    std::ostringstream os;
    os << "step " << step_ << " (t = " << time() << " s): " << e.what();
    throw SolverError(os.str());
  }
  gasSolvedOnce_ = true;
  c_.last_simple_iterations = rep.iterations;
  c_.last_simple_residual = rep.residual;
  c_.worst_simple_residual = std::max(c_.worst_simple_residual, rep.residual);
  if (!rep.converged) {
    ++c_.unconverged_steps;
    if (c_.unconverged_steps > scene_.gas.max_unconverged_steps) {
      const int cell = rep.failing_cell >= 0 ? rep.failing_cell : rep.worst_cell;
      int j = cell % grid_.ny, k = cell / grid_.ny;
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
  if (!solver_) return;
  solver_->cellFields(gas_, fields_);
  // Per cell, not per particle: the square root in Saffman's lift (Eq. 9) under nearest weighting.
  for (std::size_t c = 0; c < fields_.duzdy.size(); ++c) rootShear_[c] = physics::signedRootShear(fields_.duzdy[c]);
}

}  // namespace riser
