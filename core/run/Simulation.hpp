#pragma once
//! The step loop of docs/MODEL.md §8: inject, free flight (fluid force, gravity, walls, outflow),
//! sort into cells, DSMC collisions, eps and F_p on the fluid cells, gas step, diagnostics.
//! Each phase is a free function of what it touches, in the folder of its paper step; step() is
//! the one place that sees the whole state and hands each phase its inputs.
//! A Simulation is a pure function of (scene, seed): no global state, counter-based RNG.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/dsmc/Scratch.hpp"
#include "core/gas/Coupling.hpp"
#include "core/gas/Simple.hpp"
#include "core/io/Counters.hpp"
#include "core/io/FieldFrame.hpp"
#include "core/io/Output.hpp"
#include "core/particles/CellIndex.hpp"
#include "core/particles/ParticleStore.hpp"
#include "core/particles/Rng.hpp"
#include "core/physics/CvodeIntegrator.hpp"
#include "core/run/PhaseTimes.hpp"
#include "core/run/StepParams.hpp"
#include "core/scene/ActiveTerms.hpp"
#include "core/scene/Scene.hpp"
#include "core/util/ThreadPool.hpp"

namespace riser {

class Simulation {
 public:
  Simulation(const Scene& scene, std::uint64_t seed);
  //! Threads for the step's phases (1: serial). Not a scene key: every result is bitwise the same
  //! for any count (docs/DETERMINISM.md); may change between steps, e.g. after a restore.
  void setThreads(int threads);
  int threads() const;
  //! Override the active-term decision (tests compare pruned and full paths bitwise).
  void setActiveTerms(const ActiveTerms& t);
  const ActiveTerms& activeTerms() const { return active_; }

  void step();  //!< one full time step

  //! Parts of step(), in its order. runPhase runs one of them on the current state, for the
  //! micro-benchmarks of the kernels (bench/micro_kernels.cpp): a caller that does not run them
  //! in step()'s order, with step() advancing the step index, gets a state no run would reach.
  enum class Phase { Inject, MoveAndSort, Collide, DepositAndGas };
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
  const Counters& counters() const { return counters_; }
  const PhaseTimes& phaseTimes() const { return times_; }
  void resetPhaseTimes() { times_ = {}; }
  const gas::GasState& gasState() const { return coupling_.state; }
  gas::GasState& mutableGasState() { return coupling_.state; }

  double temperatureTranslational() const;  //!< [J] (m/3) <|v - <v>|^2>
  double temperatureRotational() const;     //!< [J] (I/3) <|w - <w>|^2>
  double kineticEnergy() const;             //!< [J] per simulated particle, summed
  //! One sample of the time series (docs/OUTPUT.md): time, temperatures, energy, counters.
  SeriesSample seriesSample() const;
  //! Bytes held by per-particle arrays (state, sort buffers, cell indices), by capacity.
  std::size_t particleMemoryBytes() const;
  void fieldFrame(FieldFrame& f) const;
  //! Throws SolverError naming the step, the particle or cell and the quantity if any state is
  //! not finite.
  void checkFinite() const;
  //! Cheap test (one pass, no branches per value) that every particle and gas value is finite.
  bool allFinite() const;

  //! Full state for checkpoints: particles, counters, step, gas (core/io/Output.hpp).
  using State = CheckpointState;
  std::vector<double> gasFactorState() const { return coupling_.solver ? coupling_.solver->factorState() : std::vector<double>{}; }
  State saveState() const { return {step_, counters_, p_, coupling_.state, gasFactorState()}; }
  //! The same, by reference, for writing a checkpoint without a copy of the particles.
  CheckpointView checkpointView() const { return {step_, counters_, p_, coupling_.state, gasFactorState()}; }
  void restoreState(const State& s);

 private:
  particles::MoveResult moveParticles();
  void sortIntoCells(SortPlan plan);
  void collide();                        //!< the scene's collision scheme, tallies into the counters
  void advanceGas(std::int64_t floored);  //!< the gas step and its counters (two-way or one-way)

  Scene scene_;
  std::uint64_t seed_;
  CounterRng rng_;
  ActiveTerms active_;
  StepParams params_;  // every phase's constants, built from scene_ and active_ (run/StepParams.hpp)
  std::int64_t step_ = 0;
  Counters counters_;
  PhaseTimes times_;
  ParticleStore p_;
  CellIndex cells_;              // the cells of the last sort: the move, collisions, deposit, output
  SortBuffers sortBuffers_;      // the move's classification for the sort, the sort's double buffer
  gas::CouplingState coupling_;  // the gas and the exchange with it (core/gas/Coupling.hpp)
  //! The threads and the scratch of the phases, none of it part of the state: the pool (every
  //! threaded phase), the collision scratch per thread (collide), the CVODE integrator (the move,
  //! integrator cvode only).
  struct Workspace {
    std::unique_ptr<ThreadPool> pool;
    std::vector<dsmc::Scratch> collisionScratch = std::vector<dsmc::Scratch>(1);
    std::unique_ptr<physics::CvodeIntegrator> cvode;
  } work_;
};

}  // namespace riser
