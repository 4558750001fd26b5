#pragma once
//! The step loop of docs/MODEL.md §8: inject, free flight (fluid force, gravity, walls, outflow),
//! sort into cells, DSMC collisions, eps and F_p on the fluid cells, gas step, diagnostics.
//! A Simulation is a pure function of (scene, seed): no global state, counter-based RNG.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/dsmc/Scratch.hpp"
#include "core/gas/Coupling.hpp"
#include "core/gas/Simple.hpp"
#include "core/particles/CellIndex.hpp"
#include "core/physics/Vec3.hpp"
#include "core/physics/CvodeIntegrator.hpp"
#include "core/particles/ParticleStore.hpp"
#include "core/particles/Rng.hpp"
#include "core/scene/Scene.hpp"
#include "core/util/ThreadPool.hpp"

namespace riser {

//! Cumulative counters of a run (all exact integers; see docs/OUTPUT.md).
struct Counters {
  std::int64_t injected = 0, left_top = 0, left_bottom = 0;
  std::int64_t collisions = 0, wall_collisions = 0;
  std::int64_t subcycled_cells = 0, nanbu_violations = 0;
  std::int64_t floored_cells = 0, unconverged_steps = 0;
  std::int64_t last_simple_iterations = 0;
  double last_simple_residual = 0;
  double worst_simple_residual = 0;
};

//! What the scene lets the step loop skip ("skip what a scene doesn't need").
struct ActiveTerms {
  bool fluid = true;       // any fluid force (gas not off, drag on)
  bool field = true;       // spatially varying gas field (else uniform: no lookup, no gradients)
  bool spin = true;        // angular velocity can become non-zero
  bool magnus = true, torque = true, saffman = true;
  bool walls = true;       // else periodic box
  bool collisions = true;
  bool gasSolve = true;    // SIMPLE every step (two-way)
  bool gasOnce = false;    // one-way: SIMPLE once at the start
  bool inlet = true;
  bool fieldOutput = true;
  bool cic = false;        // cloud-in-cell weighting (gas.weighting = "cic") in the move kernel
  std::vector<std::string> skipped() const;  // human-readable list of skipped terms
};
ActiveTerms decideActiveTerms(const Scene& s);

//! Per-cell diagnostic frame for field output ([z][y] row-major, ny x nz).
struct FieldFrame {
  std::vector<double> solid_fraction, gas_velocity_y, gas_velocity_z, pressure, particle_velocity_z, particle_count,
      particle_velocity_y;
};

//! Time spent per phase of the step [s], accumulated (for the benchmark breakdown): CPU time of
//! the stepping thread, or wall time when the step runs on several threads.
struct PhaseTimes {
  double inject = 0, move = 0, sort = 0, collide = 0, deposit = 0, gas = 0;
};

class Simulation {
 public:
  Simulation(const Scene& scene, std::uint64_t seed);
  //! Threads for the step's phases (1: serial). Not a scene key: every result is bitwise the same
  //! for any count (docs/DETERMINISM.md); may change between steps, e.g. after a restore.
  void setThreads(int threads);
  int threads() const;
  //! Override the active-term decision (tests compare pruned and full paths bitwise).
  void setActiveTerms(const ActiveTerms& t) { active_ = t; }
  const ActiveTerms& activeTerms() const { return active_; }

  void step();  //!< one full time step

  //! The phases of step(), in its order. runPhase runs one of them on the current state, for the
  //! micro-benchmarks of the kernels (bench/micro_kernels.cpp): a caller that does not run them
  //! in step()'s order, with step() advancing the step index, gets a state no run would reach.
  enum class Phase { Inject, Move, Sort, Collide, Deposit, Gas };
  void runPhase(Phase ph);
  std::int64_t stepIndex() const { return step_; }
  double time() const { return static_cast<double>(step_) * scene_.numerics.dt; }
  const Scene& scene() const { return scene_; }
  std::uint64_t seed() const { return seed_; }

  const ParticleStore& particles() const { return p_; }
  //! For tests and fault injection. Appending particles and changing velocities or spins is
  //! safe; the next step's forces use the cells of the last sort (positions changed here count
  //! from the next sort on); removing particles is refused by the next step.
  ParticleStore& mutableParticles() { return p_; }
  const Counters& counters() const { return c_; }
  const PhaseTimes& phaseTimes() const { return times_; }
  void resetPhaseTimes() { times_ = {}; }
  const gas::GasState& gasState() const { return coupling_.state; }
  gas::GasState& mutableGasState() { return coupling_.state; }

  double temperatureTranslational() const;  //!< [J] (m/3) <|v - <v>|^2>
  double temperatureRotational() const;     //!< [J] (I/3) <|w - <w>|^2>
  double kineticEnergy() const;             //!< [J] per simulated particle, summed
  //! Bytes held by per-particle arrays (state, sort scratch, cell indices), by capacity.
  std::size_t particleMemoryBytes() const;
  void fieldFrame(FieldFrame& f) const;
  //! Throws SolverError naming the step, the particle or cell and the quantity if any state is
  //! not finite.
  void checkFinite() const;
  //! Cheap test (one pass, no branches per value) that every particle and gas value is finite.
  bool allFinite() const;

  //! Full state for checkpoints: particles, counters, step, gas.
  struct State {
    std::int64_t step;
    Counters counters;
    ParticleStore particles;
    gas::GasState gas;
    std::vector<double> gasFactor;  //!< SimpleSolver::factorState()
  };
  std::vector<double> gasFactorState() const { return coupling_.solver ? coupling_.solver->factorState() : std::vector<double>{}; }
  State saveState() const { return {step_, c_, p_, coupling_.state, gasFactorState()}; }
  void restoreState(const State& s);

 private:
  void initialiseParticles();
  void inject();
  void move();
  void classifyForSort();
  //! classified: the move has already given each particle its cell (the fused path of step()).
  void sortIntoCells(bool classified = false);
  //! The sort's copy of sorted slots [q0, q1) from scratch_ (the order before) into p_.
  void gatherSlots(std::size_t q0, std::size_t q1);
  //! Upper bound of the relative speed of any pair among the N particles from index o.
  double relativeSpeedBound(int o, int N) const;
  void collide();  //!< the scene's collision scheme
  void collideNanbu();
  void collideNtc();
  void deposit();
  //! Cloud-in-cell weighted particle counts per cell of the current positions (Weighting.hpp).
  void cicCounts(std::vector<double>& w) const;
  void solveGas();
  void refreshCellFields();

  Scene scene_;
  std::uint64_t seed_;
  CounterRng rng_;
  ActiveTerms active_;
  std::int64_t step_ = 0;
  Counters c_;
  PhaseTimes times_;
  ParticleStore p_, scratch_;
  CellIndex cells_;              // the sort (core/particles/CellIndex.hpp)
  gas::CouplingState coupling_;  // the gas and the exchange with it (core/gas/Coupling.hpp)
  dsmc::Scratch dsmc_;           // the collision passes' scratch (core/dsmc/Scratch.hpp)
  std::unique_ptr<physics::CvodeIntegrator> cvode_;  // the cvode integrator's state (Move.cpp)
  // Threads (setThreads): the pool, and per-task scratch of the threaded phases.
  std::unique_ptr<ThreadPool> pool_;
  std::vector<std::vector<std::int32_t>> taskCounts_;  // per task: counts per cell (move, sort)
  std::vector<dsmc::Scratch> taskScratch_;             // per thread: the collision scratch
};

}  // namespace riser
