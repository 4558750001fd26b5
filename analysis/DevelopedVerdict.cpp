#include "analysis/DevelopedVerdict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace riser::analysis {

bool DevelopedVerdict::has(DevelopedFailure kind) const {
  return std::any_of(failures.begin(), failures.end(), [&](const Failure& f) { return f.kind == kind; });
}

std::string DevelopedVerdict::text() const {
  std::string out;
  for (const auto& f : failures) out += (out.empty() ? "" : "; ") + f.message;
  return out;
}

DevelopedVerdict developedVerdict(const RealizationMetrics& m, const DevelopedCheck& c) {
  DevelopedVerdict v;
  char b[320];
  const auto& d = m.developed;
  if (!(d.particles_per_cell >= c.min_particles_per_cell)) {
    std::snprintf(b, sizeof b, "%.3g simulated particles per developed cell (at least %.3g needed)",
                  d.particles_per_cell, c.min_particles_per_cell);
    v.failures.push_back({DevelopedFailure::TooFewParticles, b});
  }
  if (d.window_samples >= 2 && d.window_injected > 0) {
    double acc = static_cast<double>(d.window_gain) / static_cast<double>(d.window_injected);
    double bottom = static_cast<double>(d.window_left_bottom) / static_cast<double>(d.window_injected);
    if (bottom > c.max_bottom_outflow) {
      std::snprintf(b, sizeof b, "choking: %.0f %% of the solids injected over the window fell out of the bottom (at most %.0f %%)",
                    100 * bottom, 100 * c.max_bottom_outflow);
      v.failures.push_back({DevelopedFailure::Choking, b});
    }
    if (acc > c.max_accumulation) {
      std::snprintf(b, sizeof b,
                    "accumulating: the domain kept %.0f %% of the solids injected over the window (at most %.0f %%)",
                    100 * acc, 100 * c.max_accumulation);
      v.failures.push_back({DevelopedFailure::Accumulating, b});
    }
  }
  auto drift = [&](const char* what, double a, double bb, double z, double scale) {
    double rel = scale > 0 ? (bb - a) / scale : 0.0;
    if (std::fabs(z) > c.stationarity_z && std::fabs(rel) > c.max_relative_drift) {
      std::snprintf(b, sizeof b, "not stationary: %s %.3g in the first half of the window, %.3g in the second (%+.0f %%, z = %.2g)",
                    what, a, bb, 100 * rel, z);
      v.failures.push_back({DevelopedFailure::NotStationary, b});
    }
  };
  if (d.particles_per_cell > 0) {
    drift("hold-up", d.holdup_first, d.holdup_second, d.holdup_z, d.holdup_first);
    drift("relative excess RMS", d.order_first, d.order_second, d.order_z, std::max(d.order_first, d.order_second));
  }
  return v;
}

}  // namespace riser::analysis
