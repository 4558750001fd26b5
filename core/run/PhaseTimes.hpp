#pragma once
//! Time spent per phase of the step [s], accumulated by Simulation::step (for the benchmark
//! breakdown, `riser bench`): CPU time of the stepping thread, or wall time when the step runs on
//! several threads.

namespace riser {

struct PhaseTimes {
  double inject = 0, move = 0, sort = 0, collide = 0, deposit = 0, gas = 0;
};

}  // namespace riser
