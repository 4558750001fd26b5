// The adaptive threshold design against a fixed grid on the synthetic riser (adaptive/Synthetic.hpp):
// per row, R replicates with the true U_c spread over [uc_lo, uc_hi]; the grid is 8 velocities x 8
// seeds over the design's u_range, the adaptive design's target width the grid's median width.
// Prints a markdown table (docs/ADAPTIVE.md, "Benchmark"). Usage: riser_bench_adaptive [R]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "adaptive/Synthetic.hpp"

using namespace riser;

int main(int argc, char** argv) {
  const int replicates = argc > 1 ? std::atoi(argv[1]) : 200;
  struct Row {
    const char* estimator;
    int seeds, batch;
    double uc_lo, uc_hi;
    bool from_grid;
    double width;
  };
  const Row rows[] = {{"onset", 2, 4, 5.0, 6.5, true, 0},  {"onset", 2, 4, 5.5, 5.5, false, 0.5},
                      {"onset", 2, 4, 5.0, 6.5, false, 0.5}, {"onset", 2, 4, 5.0, 6.5, false, 0.3},
                      {"logistic", 1, 2, 5.0, 6.5, true, 0}, {"logistic", 1, 2, 5.0, 6.5, false, 0.3}};
  std::printf("| estimator | seeds/new U | batch | true U_c | target width | grid core-h | grid width | grid coverage "
              "| adaptive core-h | adaptive width | adaptive coverage | reached target | cost ratio |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    ensemble::AdaptiveDesign d;
    d.enabled = true;
    d.estimator = r.estimator;
    d.u_lo = 4.5;
    d.u_hi = 9.0;
    d.interval_width = r.from_grid ? 0.5 : r.width;
    d.resolution = 0.05;
    d.budget_core_hours = 10.0;
    d.batch = r.batch;
    d.initial_velocities = 4;
    adaptive::SyntheticRiser truth;
    analysis::UcOptions opt;
    opt.null_resamples = 99;
    auto c = adaptive::compare(d, r.seeds, 8, 8, truth, opt, replicates, r.uc_lo, r.uc_hi, r.from_grid);
    char uc[32];
    std::snprintf(uc, sizeof uc, r.uc_lo == r.uc_hi ? "%.2g" : "U(%.2g, %.2g)", r.uc_lo, r.uc_hi);
    std::string target = r.from_grid ? "grid's" : std::to_string(r.width).substr(0, 4);
    std::printf("| %s | %d | %d | %s | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f |\n", r.estimator,
                r.seeds, r.batch, uc, target.c_str(), c.grid_core_hours, c.grid_width, c.grid_coverage,
                c.adaptive_core_hours, c.adaptive_width, c.adaptive_coverage, c.adaptive_reached, c.cost_ratio);
    std::fflush(stdout);
  }
  return 0;
}
