#pragma once
//! The cumulative counters of a run (docs/OUTPUT.md): the series and the checkpoint write them
//! by name (Output.cpp); the step loop (core/run/Simulation.cpp) sums them from the tallies the
//! phases return.
#include <cstdint>

namespace riser {

struct Counters {
  std::int64_t injected = 0, left_top = 0, left_bottom = 0;  // exact: injected = in domain + left
  std::int64_t collisions = 0, wall_collisions = 0;           // a particle pair counts 2
  std::int64_t subcycled_cells = 0, nanbu_violations = 0;     // cell-steps
  std::int64_t floored_cells = 0, unconverged_steps = 0;      // cell-steps, steps
  std::int64_t last_simple_iterations = 0;
  double last_simple_residual = 0;
  double worst_simple_residual = 0;
};

}  // namespace riser
