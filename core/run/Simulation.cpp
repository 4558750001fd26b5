#include "core/run/Simulation.hpp"

#include <algorithm>
#include <bit>
#include <array>
#include <ctime>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "core/gas/Coupling.hpp"
#include "core/gas/Weighting.hpp"
#include "core/physics/Collision.hpp"
#include "core/util/Clones.hpp"
#include "core/util/CpuTime.hpp"
#include "core/physics/CvodeIntegrator.hpp"
#include "core/physics/Drag.hpp"
#include "core/physics/Integrators.hpp"
#include "core/physics/Lift.hpp"
#include "core/physics/Torque.hpp"
#include "core/util/Errors.hpp"

namespace riser {

using physics::ImpactParams;


// ---------------------------------------------------------------------------------------------
// Construction and initial state

Simulation::Simulation(const Scene& scene, std::uint64_t seed)
    : scene_(scene), seed_(seed), rng_(seed), active_(decideActiveTerms(scene)) {
  if (scene_.stepCount() >= (1LL << 40)) throw SceneError("scene: /run/t_end: too many steps (>= 2^40)");
  const auto& g = scene_.geometry;
  coupling_.grid = gas::gridOf(g);
  const int cells = coupling_.grid.cells();
  cells_.start.assign(cells + 1, 0);
  cells_.count.assign(cells, 0);
  coupling_.forceY.assign(cells, 0.0);
  coupling_.forceZ.assign(cells, 0.0);
  coupling_.forceK.assign(cells, 0.0);
  coupling_.fpK.assign(cells, 0.0);
  coupling_.epsRaw.assign(cells, 1.0);
  coupling_.epsFloored.assign(cells, 1.0);
  coupling_.fpY.assign(cells, 0.0);
  coupling_.fpZ.assign(cells, 0.0);
  coupling_.fields.uy.assign(cells, 0.0);
  coupling_.fields.uz.assign(cells, 0.0);
  coupling_.fields.duzdy.assign(cells, 0.0);
  coupling_.fields.curl.assign(cells, 0.0);
  coupling_.rootShear.assign(cells, 0.0);
  if (scene_.gas.model == GasModel::Uniform) {
    std::fill(coupling_.fields.uy.begin(), coupling_.fields.uy.end(), scene_.gas.uniform_velocity[0]);
    std::fill(coupling_.fields.uz.begin(), coupling_.fields.uz.end(), scene_.gas.uniform_velocity[1]);
  }
  if (scene_.gas.model == GasModel::Simple) {
    coupling_.solver = std::make_unique<gas::SimpleSolver>(coupling_.grid, gas::settingsOf(scene_.gas));
    coupling_.solver->initialise(coupling_.state);
    refreshCellFields();
  }
  initialiseParticles();
  sortIntoCells();
}

// ---------------------------------------------------------------------------------------------
// One step

void Simulation::step() {
  // The phases' clock: the stepping thread's CPU time, or wall time when threads share the work.
  double (*const clock)() = pool_ ? &wallSeconds : &threadCpuSeconds;
  double t0 = clock();
  auto lap = [&](double& acc) {
    double t = clock();
    acc += t - t0;
    t0 = t;
  };
  // Where the gas solve outlasts the pool's spin the workers sleep through it: start waking them
  // now, so that the wake-up overlaps the injection (a hint; nothing waits for it).
  if (pool_) pool_->wake();
  if (active_.inlet) inject();
  lap(times_.inject);
  move();
  lap(times_.move);
  sortIntoCells(true);
  lap(times_.sort);
  if (active_.collisions) collide();
  lap(times_.collide);
  ++step_;
  if (coupling_.solver) {
    if (active_.gasSolve) deposit();  // one-way coupling: the gas never sees the particles
    lap(times_.deposit);
    solveGas();
    lap(times_.gas);
  }
}

void Simulation::setThreads(int threads) {
  if (threads < 1 || threads > 1024) throw SceneError("--threads: expected 1 to 1024, got " + std::to_string(threads));
  if (threads == this->threads()) return;
  pool_ = threads > 1 ? std::make_unique<ThreadPool>(threads) : nullptr;
  taskScratch_.assign(threads, dsmc::Scratch{});
}

int Simulation::threads() const { return pool_ ? pool_->size() : 1; }

void Simulation::collide() {
  if (scene_.numerics.collision_scheme == CollisionScheme::Nanbu)
    collideNanbu();
  else
    collideNtc();
}

void Simulation::runPhase(Phase ph) {
  switch (ph) {
    case Phase::Inject: return inject();
    case Phase::Move: return move();
    case Phase::Sort: return sortIntoCells(true);
    case Phase::Collide: return collide();
    case Phase::Deposit: return deposit();
    case Phase::Gas: return solveGas();
  }
}

void Simulation::restoreState(const State& s) {
  step_ = s.step;
  c_ = s.counters;
  p_ = s.particles;
  if (coupling_.solver) {
    coupling_.state = s.gas;
    coupling_.solver->restoreFactorState(s.gasFactor);
    coupling_.solvedOnce = step_ > 0;
    refreshCellFields();
  }
  sortIntoCells();  // particles are stored sorted; this rebuilds the cell index without reordering
}

}  // namespace riser
