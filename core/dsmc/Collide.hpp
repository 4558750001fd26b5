#pragma once
//! The DSMC collision passes of docs/MODEL.md §5 (step 4 of §8): modified Nanbu (Nanbu.cpp) and
//! Bird's no-time-counter scheme (Ntc.cpp), per collision cell of the last sort, with the shared
//! contact law (Contact.hpp) and the impulse of core/physics/Collision.hpp. Every draw is keyed by
//! (step, cell, index): no carried generator state, so a run is a function of (scene, seed).
#include <cstdint>
#include <vector>

#include "core/dsmc/Scratch.hpp"
#include "core/particles/CellIndex.hpp"
#include "core/particles/ParticleStore.hpp"
#include "core/particles/Rng.hpp"
#include "core/physics/Collision.hpp"

namespace riser {
class ThreadPool;
}

namespace riser::dsmc {

//! The collision passes' constants for a run, built once from the scene (core/run/StepParams.cpp).
struct Params {
  double m = 0;     // [kg] particle mass
  double base = 0;  // (n/N) pi d^2 dt: P_ij = base |g_ij| (Eq. 2 and 17) [s/m]
  physics::ImpactParams pair;  // a particle against a particle (M = m/2)
  bool spin = true;            // update spins (else they stay exactly zero)
  bool subcycling = true;      // Nanbu: per-cell sub-cycling when N P_ij > 1
  int maxSubcycles = 1024;     // Nanbu: refuse (SolverError) beyond this many sub-steps
};

//! What one pass did: exact integers, summed by the caller into the run's counters.
struct Tally {
  std::int64_t collisions = 0;     // particles whose velocity changed (a pair counts 2 in NTC)
  std::int64_t violations = 0;     // Nanbu: candidates with P_ik > 1/N
  std::int64_t subcycledCells = 0; // Nanbu: cells that needed sub-cycles
  Tally& operator+=(const Tally& o) {
    collisions += o.collisions, violations += o.violations, subcycledCells += o.subcycledCells;
    return *this;
  }
};

//! Upper bound of the relative speed of any pair among the N particles of p from index o: twice
//! the largest speed about their mean.
double relativeSpeedBound(const ParticleStore& p, int o, int N);

//! Modified Nanbu over every cell of `cells` at step `step`. scratch: one per thread of pool (at
//! least one); with pool, ranges of cells run as tasks, bitwise the serial result. Throws
//! SolverError naming the step and the cell when a cell needs more than maxSubcycles.
Tally collideNanbu(const Params& params, const CounterRng& rng, std::int64_t step, ParticleStore& p,
                   const CellIndex& cells, std::vector<Scratch>& scratch, ThreadPool* pool);

//! Bird's NTC with pair updates over every cell of `cells` at step `step` (serial).
Tally collideNtc(const Params& params, const CounterRng& rng, std::int64_t step, ParticleStore& p,
                 const CellIndex& cells);

}  // namespace riser::dsmc
