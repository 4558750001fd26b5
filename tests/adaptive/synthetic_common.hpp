#pragma once
// The adaptive-vs-grid benchmark cases shared by test_synthetic.cpp (fast, default suite) and
// test_synthetic_full.cpp (ctest label `slow`), docs/ADAPTIVE.md "Benchmark": the synthetic riser
// (adaptive/Synthetic.hpp) in one of its shapes and noise sizes, its median crossing 0.6 spread over
// [5, 6.5] m/s, the U_L estimator, six seeds per new velocity, one velocity a batch. The grid is
// `gridVelocities` evenly over [4.5, 9] m/s x `gridSeeds`; the adaptive design's target width is the
// grid's median width, or `targetWidth` when it is positive.
#include "adaptive/Synthetic.hpp"

namespace syn {

inline riser::adaptive::Comparison benchmarkCase(int replicates,
                                                 riser::adaptive::SyntheticRiser::Shape shape =
                                                     riser::adaptive::SyntheticRiser::Shape::Kinked,
                                                 bool realNoise = false, int gridVelocities = 8, int gridSeeds = 8,
                                                 double targetWidth = 0.0) {
  riser::ensemble::AdaptiveDesign d;
  d.enabled = true;
  d.estimator = riser::layout::Estimator::Level;
  d.u_lo = 4.5;
  d.u_hi = 9.0;
  d.interval_width = targetWidth > 0 ? targetWidth : 0.5;  // replaced by the grid's median width when 0
  d.resolution = 0.05;
  d.budget_core_hours = 10.0;
  // Six seeds a new velocity, one velocity a batch: the sign tests of U_L's set need 6 runs on one
  // side of the level at 2.5 %.
  d.batch = 6;
  d.initial_velocities = 3;
  riser::adaptive::SyntheticRiser truth;
  truth.shape = shape;
  truth.real_noise = realNoise;
  riser::analysis::UcOptions opt;
  return riser::adaptive::compare(d, 6, gridVelocities, gridSeeds, truth, opt, replicates, 5.0, 6.5,
                                  targetWidth <= 0);
}

}  // namespace syn
