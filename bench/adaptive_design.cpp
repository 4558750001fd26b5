// The adaptive threshold design against fixed grids on the synthetic riser (adaptive/Synthetic.hpp):
// per row, R replicates with the median curve's 0.6 crossing spread over [5, 6.5] m/s, in one of three
// shapes (kinked, saturating, smooth convex) and two noise sizes (fig4's, heavier); the grid is
// `grid` velocities x seeds over [4.5, 9] m/s, the adaptive target its median width or a fixed one.
// Prints a markdown table (docs/ADAPTIVE.md, "Benchmark"). Usage: riser_bench_adaptive [R]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "adaptive/Synthetic.hpp"

using namespace riser;
using Shape = adaptive::SyntheticRiser::Shape;

int main(int argc, char** argv) {
  const int replicates = argc > 1 ? std::atoi(argv[1]) : 200;
  struct Row {
    const char* estimator;
    int seeds, batch;
    Shape shape;
    bool real_noise;
    int grid_u, grid_seeds;
    double width;  // 0: the grid's median width
  };
  // U_L rows: six seeds per new velocity (the sign tests of the headline set need 6 on one side of
  // the level at 2.5 %), one velocity a batch, three initial velocities; the fine grid has 6 seeds
  // a velocity for the same reason (3 decide nothing). The 2-seed rows are the design before the sign
  // tests, kept for comparison. U_50 rows as before.
  const Row rows[] = {{"level", 6, 6, Shape::Kinked, true, 8, 8, 0},        {"level", 6, 6, Shape::Kinked, true, 19, 6, 0.25},
                      {"level", 6, 6, Shape::Saturating, true, 8, 8, 0},    {"level", 6, 6, Shape::Saturating, true, 19, 6, 0.25},
                      {"level", 6, 6, Shape::Smooth, true, 8, 8, 0},        {"level", 6, 6, Shape::Smooth, true, 19, 6, 0.25},
                      {"level", 6, 6, Shape::Kinked, false, 8, 8, 0},       {"level", 6, 6, Shape::Kinked, false, 19, 6, 0.25},
                      {"level", 2, 4, Shape::Kinked, true, 8, 8, 0},
                      {"logistic", 2, 4, Shape::Saturating, true, 8, 8, 0}, {"logistic", 1, 2, Shape::Saturating, true, 8, 8, 0}};
  const char* names[] = {"kinked", "saturating", "smooth convex"};
  std::printf("| estimator | seeds/new U | batch | shape | noise | grid | target width | grid core-h | grid width | grid "
              "coverage | adaptive core-h | adaptive width | adaptive coverage | reached target | cost ratio |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    ensemble::AdaptiveDesign d;
    d.enabled = true;
    d.estimator = *layout::estimatorFromName(r.estimator);
    d.u_lo = 4.5;
    d.u_hi = 9.0;
    d.interval_width = r.width > 0 ? r.width : 0.5;
    d.resolution = 0.05;
    d.budget_core_hours = 10.0;
    d.batch = r.batch;
    d.initial_velocities = r.seeds >= 6 ? 3 : 4;
    adaptive::SyntheticRiser truth;
    truth.shape = r.shape;
    truth.real_noise = r.real_noise;
    analysis::UcOptions opt;
    auto c = adaptive::compare(d, r.seeds, r.grid_u, r.grid_seeds, truth, opt, replicates, 5.0, 6.5, r.width <= 0);
    std::string target = r.width > 0 ? std::to_string(r.width).substr(0, 4) : "grid's";
    std::printf("| %s | %d | %d | %s | %s | %d x %d | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f |\n",
                r.estimator, r.seeds, r.batch, names[static_cast<int>(r.shape)], r.real_noise ? "fig4's" : "heavy",
                r.grid_u, r.grid_seeds, target.c_str(), c.grid_core_hours, c.grid_width, c.grid_coverage,
                c.adaptive_core_hours, c.adaptive_width, c.adaptive_coverage, c.adaptive_reached, c.cost_ratio);
    std::fflush(stdout);
  }
  return 0;
}
