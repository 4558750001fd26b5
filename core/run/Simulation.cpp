#include "core/run/Simulation.hpp"

#include <algorithm>
#include <sstream>
#include <utility>

#include "core/dsmc/Collide.hpp"
#include "core/gas/Coupling.hpp"
#include "core/particles/Injection.hpp"
#include "core/particles/Move.hpp"
#include "core/util/CpuTime.hpp"
#include "core/util/Errors.hpp"

namespace riser {

// ---------------------------------------------------------------------------------------------
// Construction and initial state

Simulation::Simulation(const Scene& scene, std::uint64_t seed)
    : scene_(scene), seed_(seed), rng_(seed), active_(decideActiveTerms(scene)), params_(stepParams(scene, active_)) {
  if (scene_.stepCount() >= (1LL << 40)) throw SceneError("scene: /run/t_end: too many steps (>= 2^40)");
  gas::initialise(coupling_, scene_);
  if (scene_.numerics.integrator == Integrator::Cvode)
    work_.cvode = std::make_unique<physics::CvodeIntegrator>(scene_.numerics.rtol, 1e-12, 1e-9);
  counters_.injected = particles::placeInitialParticles(scene_, rng_, p_);
  sortIntoCells(particles::classifyForSort(params_.grid, p_, sortBuffers_, step_, time()));
}

void Simulation::setActiveTerms(const ActiveTerms& t) {
  active_ = t;
  params_ = stepParams(scene_, active_);
}

// ---------------------------------------------------------------------------------------------
// One step

void Simulation::step() {
  // The phases' clock: the stepping thread's CPU time, or wall time when threads share the work.
  double (*const clock)() = work_.pool ? &wallSeconds : &threadCpuSeconds;
  double t0 = clock();
  auto lap = [&](double& acc) {
    double t = clock();
    acc += t - t0;
    t0 = t;
  };
  // Where the gas solve outlasts the pool's spin the workers sleep through it: start waking them
  // now, so that the wake-up overlaps the injection (a hint; nothing waits for it).
  if (work_.pool) work_.pool->wake();
  // 1. N_IN particles at the inlet.
  if (active_.inlet)
    counters_.injected += particles::injectInlet(scene_.inlet, scene_.particles.diameter, scene_.geometry.width,
                                          scene_.numerics.dt, rng_, step_, p_);
  lap(times_.inject);
  // 2. Free flight with the fluid force of the current gas field, walls, outflow.
  particles::MoveResult moved = moveParticles();
  lap(times_.move);
  // 3. The sort into collision cells, from the move's classification.
  sortIntoCells(std::move(moved.sort));
  lap(times_.sort);
  // 4. DSMC collisions per cell.
  if (active_.collisions) collide();
  lap(times_.collide);
  ++step_;
  if (coupling_.solver) {
    // 5. eps and F_p on the fluid cells (one-way coupling: the gas never sees the particles).
    gas::DepositResult deposited;
    if (active_.gasSolve) deposited = gas::deposit(params_.deposit, p_, cells_, coupling_);
    lap(times_.deposit);
    // 6. The gas step.
    advanceGas(deposited.flooredCells);
    lap(times_.gas);
  }
}

particles::MoveResult Simulation::moveParticles() {
  const auto sorted = static_cast<std::size_t>(cells_.start[params_.grid.cells()]);
  if (sorted > p_.size())
    throw Error("step " + std::to_string(step_) + ": " + std::to_string(p_.size()) + " particles but " +
                std::to_string(sorted) + " sorted into cells: particles were removed outside the step loop");
  particles::MoveResult moved = particles::move(params_.move, gas::gasView(coupling_), gas::forceSums(coupling_), p_,
                                                cells_, sortBuffers_, work_.cvode.get(), work_.pool.get());
  counters_.wall_collisions += moved.wallCollisions;
  return moved;
}

void Simulation::sortIntoCells(SortPlan plan) {
  const particles::Departures left =
      particles::sortIntoCells(params_.grid, std::move(plan), p_, sortBuffers_, cells_, work_.pool.get(), step_, time());
  counters_.left_top += left.top;
  counters_.left_bottom += left.bottom;
}

void Simulation::collide() {
  const dsmc::Tally t = scene_.numerics.collision_scheme == CollisionScheme::Nanbu
                            ? dsmc::collideNanbu(params_.collide, rng_, step_, p_, cells_, work_.collisionScratch,
                                                 work_.pool.get())
                            : dsmc::collideNtc(params_.collide, rng_, step_, p_, cells_);
  counters_.collisions += t.collisions;
  counters_.nanbu_violations += t.violations;
  counters_.subcycled_cells += t.subcycledCells;
}

void Simulation::advanceGas(std::int64_t floored) {
  if (!active_.gasSolve) {
    if (!active_.gasOnce || coupling_.solvedOnce) return;
    // One-way coupling: the gas is solved once, for an empty channel, and frozen.
    gas::clearParticleSources(coupling_);
    floored = 0;
  }
  counters_.floored_cells += floored;
  gas::SimpleReport rep;
  try {
    rep = gas::advance(coupling_, scene_.numerics.dt, scene_.gas.drag_coupling == DragCoupling::Implicit);
  } catch (const SolverError& e) {
    std::ostringstream os;
    os << "step " << step_ << " (t = " << time() << " s): " << e.what();
    throw SolverError(os.str());
  }
  counters_.last_simple_iterations = rep.iterations;
  counters_.last_simple_residual = rep.residual;
  counters_.worst_simple_residual = std::max(counters_.worst_simple_residual, rep.residual);
  if (!rep.converged) {
    ++counters_.unconverged_steps;
    if (counters_.unconverged_steps > scene_.gas.max_unconverged_steps) {
      const int cell = rep.failing_cell >= 0 ? rep.failing_cell : rep.worst_cell;
      int j = cell % coupling_.grid.ny, k = cell / coupling_.grid.ny;
      std::ostringstream os;
      os << "step " << step_ << ": SIMPLE did not converge (" << rep.iterations << " iterations, continuity residual "
         << rep.residual << ", momentum residual " << rep.momentum_residual << ", tolerance " << scene_.gas.tolerance
         << ", failing cell " << cell << " = (j "
         << j << ", k " << k << ")); " << counters_.unconverged_steps << " non-converged steps exceed gas.max_unconverged_steps = "
         << scene_.gas.max_unconverged_steps;
      throw SolverError(os.str());
    }
  }
}

void Simulation::setThreads(int threads) {
  if (threads < 1 || threads > 1024) throw SceneError("--threads: expected 1 to 1024, got " + std::to_string(threads));
  if (threads == this->threads()) return;
  work_.pool = threads > 1 ? std::make_unique<ThreadPool>(threads) : nullptr;
  work_.collisionScratch.resize(threads);
}

int Simulation::threads() const { return work_.pool ? work_.pool->size() : 1; }

void Simulation::runPhase(Phase ph) {
  switch (ph) {
    case Phase::Inject:
      counters_.injected += particles::injectInlet(scene_.inlet, scene_.particles.diameter, scene_.geometry.width,
                                            scene_.numerics.dt, rng_, step_, p_);
      return;
    case Phase::MoveAndSort: return sortIntoCells(moveParticles().sort);
    case Phase::Collide: return collide();
    case Phase::DepositAndGas: {
      if (!coupling_.solver) return;
      gas::DepositResult deposited;
      if (active_.gasSolve) deposited = gas::deposit(params_.deposit, p_, cells_, coupling_);
      return advanceGas(deposited.flooredCells);
    }
  }
}

void Simulation::restoreState(const State& s) {
  step_ = s.step;
  counters_ = s.counters;
  p_ = s.particles;
  if (coupling_.solver) {
    coupling_.state = s.gas;
    coupling_.solver->restoreFactorState(s.gasFactor);
    coupling_.solvedOnce = step_ > 0;
    gas::refreshCellFields(coupling_);
  }
  // Particles are stored sorted; this rebuilds the cell index without reordering.
  sortIntoCells(particles::classifyForSort(params_.grid, p_, sortBuffers_, step_, time()));
}

}  // namespace riser
