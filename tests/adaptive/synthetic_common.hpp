#pragma once
// The adaptive-vs-grid benchmark case shared by test_synthetic.cpp (fast, default suite) and
// test_synthetic_full.cpp (ctest label `slow`), docs/ADAPTIVE.md "Benchmark": the synthetic riser
// (adaptive/Synthetic.hpp) with its true U_c spread over [5, 6.5] m/s, the U_L estimator, two
// seeds per new velocity, batches of four; the grid is 8 velocities x 8 seeds over [4.5, 9] m/s,
// and the adaptive design's target width is the grid's median width.
#include "adaptive/Synthetic.hpp"

namespace syn {

inline riser::adaptive::Comparison benchmarkCase(int replicates) {
  riser::ensemble::AdaptiveDesign d;
  d.enabled = true;
  d.estimator = "level";
  d.u_lo = 4.5;
  d.u_hi = 9.0;
  d.interval_width = 0.5;  // replaced by the grid's median width
  d.resolution = 0.05;
  d.budget_core_hours = 10.0;
  d.batch = 4;
  d.initial_velocities = 4;
  riser::adaptive::SyntheticRiser truth;
  riser::analysis::UcOptions opt;
  return riser::adaptive::compare(d, 2, 8, 8, truth, opt, replicates, 5.0, 6.5, true);
}

}  // namespace syn
