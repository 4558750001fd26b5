#include "core/gas/Coupling.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/particles/Weighting.hpp"
#include "core/physics/Lift.hpp"

namespace riser::gas {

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

void initialise(CouplingState& cs, const Scene& scene) {
  cs.grid = gridOf(scene.geometry);
  const int cells = cs.grid.cells();
  cs.forceY.assign(cells, 0.0);
  cs.forceZ.assign(cells, 0.0);
  cs.forceK.assign(cells, 0.0);
  cs.fpK.assign(cells, 0.0);
  cs.epsRaw.assign(cells, 1.0);
  cs.epsFloored.assign(cells, 1.0);
  cs.fpY.assign(cells, 0.0);
  cs.fpZ.assign(cells, 0.0);
  cs.fields.uy.assign(cells, 0.0);
  cs.fields.uz.assign(cells, 0.0);
  cs.fields.duzdy.assign(cells, 0.0);
  cs.fields.curl.assign(cells, 0.0);
  cs.rootShear.assign(cells, 0.0);
  if (scene.gas.model == GasModel::Uniform) {
    std::fill(cs.fields.uy.begin(), cs.fields.uy.end(), scene.gas.uniform_velocity[0]);
    std::fill(cs.fields.uz.begin(), cs.fields.uz.end(), scene.gas.uniform_velocity[1]);
  }
  if (scene.gas.model == GasModel::Simple) {
    cs.solver = std::make_unique<SimpleSolver>(cs.grid, settingsOf(scene.gas));
    cs.solver->initialise(cs.state);
    refreshCellFields(cs);
  }
}

particles::GasView gasView(const CouplingState& cs) {
  return {cs.fields.uy.data(), cs.fields.uz.data(), cs.fields.duzdy.data(), cs.fields.curl.data(), cs.rootShear.data()};
}

particles::ForceSums forceSums(CouplingState& cs) { return {cs.forceY.data(), cs.forceZ.data(), cs.forceK.data()}; }

void cicCounts(const ParticleStore& p, const GasGrid& grid, std::vector<double>& w) {
  const int ny = grid.ny, nz = grid.nz;
  const double invDy = 1.0 / grid.dy, invDz = 1.0 / grid.dz;
  w.assign(grid.cells(), 0.0);
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) particles::cicStencil(p.y[i], p.z[i], invDy, invDz, ny, nz).deposit(w.data(), 1.0);
}

DepositResult deposit(const DepositParams& params, const ParticleStore& p, const CellIndex& cellIndex, CouplingState& cs) {
  const int cells = cs.grid.cells();
  const double cellVol = cs.grid.dy * cs.grid.dz;  // unit depth
  const double alpha = params.alpha;
  const double vp = params.particleVolume;
  // Eq. 20 (counts after the move: nearest cell, or cloud-in-cell weights) and Eq. 21 (reaction
  // of the fluid forces, deposited by the move kernel with the same weighting).
  if (params.cic) cicCounts(p, cs.grid, cs.cicCount);
  std::int64_t floored = 0;
  for (int c = 0; c < cells; ++c) {
    const double count = params.cic ? cs.cicCount[c] : static_cast<double>(cellIndex.count[c]);
    double eps = 1.0 - alpha * count * vp / cellVol;
    cs.epsRaw[c] = eps;
    if (eps < params.epsMin) {
      ++floored;
      eps = params.epsMin;
    }
    cs.epsFloored[c] = eps;
    cs.fpY[c] = -(alpha / cellVol) * cs.forceY[c];
    cs.fpZ[c] = -(alpha / cellVol) * cs.forceZ[c];
    cs.fpK[c] = (alpha / cellVol) * cs.forceK[c];  // -dF_p/du of Eq. 21 [kg/(m^3 s)]
  }
  return {floored};
}

void clearParticleSources(CouplingState& cs) {
  std::fill(cs.epsFloored.begin(), cs.epsFloored.end(), 1.0);
  std::fill(cs.fpY.begin(), cs.fpY.end(), 0.0);
  std::fill(cs.fpZ.begin(), cs.fpZ.end(), 0.0);
  std::fill(cs.fpK.begin(), cs.fpK.end(), 0.0);
}

SimpleReport advance(CouplingState& cs, double dt, bool implicitDrag) {
  const SimpleReport rep = cs.solver->step(cs.state, cs.epsFloored, cs.fpY, cs.fpZ, dt, implicitDrag ? &cs.fpK : nullptr);
  cs.solvedOnce = true;
  refreshCellFields(cs);
  return rep;
}

void refreshCellFields(CouplingState& cs) {
  if (!cs.solver) return;
  cs.solver->cellFields(cs.state, cs.fields);
  // Per cell, not per particle: the square root in Saffman's lift (Eq. 9) under nearest weighting.
  for (std::size_t c = 0; c < cs.fields.duzdy.size(); ++c) cs.rootShear[c] = physics::signedRootShear(cs.fields.duzdy[c]);
}

}  // namespace riser::gas
