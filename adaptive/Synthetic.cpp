#include "adaptive/Synthetic.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "analysis/Stats.hpp"
#include "core/util/Hash.hpp"

namespace riser::adaptive {

using analysis::CriticalVelocity;
using nlohmann::json;

double SyntheticRiser::mu(double u) const {
  const double base = 0.15 * std::exp(0.1 * (7.0 - u));
  switch (shape) {
    case Shape::Saturating: return base * std::exp(std::log(7.0) / (1.0 + std::exp(8.0 * (u - uc))));
    case Shape::Smooth: return 0.15 + 0.45 * std::exp(-1.8 * (u - uc));
    case Shape::Kinked: break;
  }
  return base * std::exp(jump * std::max(uc - u, 0.0));
}
double SyntheticRiser::sdLog(double u) const {
  return real_noise ? 0.01 + 0.06 / (1.0 + std::exp(4.0 * (u - uc))) : 0.05 + 0.25 / (1.0 + std::exp(2.0 * (u - uc)));
}
double SyntheticRiser::cost(double u) const {
  return cost_high + (cost_low - cost_high) / (1.0 + std::exp(4.0 * (u - 5.3)));
}

Outcome SyntheticRiser::draw(double u, int seed_index, std::uint64_t replicate) const {
  analysis::Rng rng(hashCombine(hashCombine(replicate, std::bit_cast<std::uint64_t>(u)),
                                static_cast<std::uint64_t>(seed_index)));
  Outcome o;
  o.u = u;
  o.seed_index = seed_index;
  o.core_seconds = cost(u) * (0.8 + 0.4 * rng.uniform());
  if (rng.uniform() < failure_rate) {
    o.kind = Outcome::Kind::Failed;
    o.core_seconds *= rng.uniform();  // a run fails part way
    o.cause = "synthetic numerical failure";
    return o;
  }
  if (u < u_choke) {
    o.kind = Outcome::Kind::Undeveloped;
    o.choking = true;
    o.dense = true;
    o.cause = "choking";
    return o;
  }
  o.kind = Outcome::Kind::Developed;
  o.y = std::max(mu(u) * std::exp(rng.gaussian(sdLog(u))) + rng.gaussian(floor_sd), 0.0);
  o.unstable = o.y > threshold;
  return o;
}

namespace {

json rangeJson(const CriticalVelocity& c) {
  auto r = c.range();
  auto side = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return r ? json::array({side(r->lo), side(r->hi)}) : json(nullptr);
}

}  // namespace

DesignTrace runAdaptive(const ensemble::AdaptiveDesign& d, int seeds, const SyntheticRiser& truth,
                        const analysis::UcOptions& opt, std::uint64_t replicate) {
  DesignTrace t;
  std::vector<ensemble::DesignPoint> points;
  std::optional<CriticalVelocity> est;
  for (;;) {
    Decision dec = decide(d, seeds, t.outcomes, est ? &*est : nullptr, t.batches);
    if (dec.stop) {
      t.stop = dec.stop;
      break;
    }
    for (const auto& a : dec.add) {
      int first = 0;
      for (const auto& p : points)
        if (p.u == a.u) first = p.seeds;
      for (int k = first; k < first + a.seeds; ++k) {
        t.outcomes.push_back(truth.draw(a.u, k, replicate));
        t.core_hours += t.outcomes.back().core_seconds / 3600.0;
      }
    }
    points = accumulate(points, dec.add);
    ++t.batches;
    est = estimate(t.outcomes, d.estimator, opt);
    json us = json::array();
    for (const auto& a : dec.add) us.push_back({a.u, a.seeds});
    t.history.push_back({{"phase", phaseName(dec.phase)}, {"add", us}, {"core_hours", t.core_hours}, {"range", rangeJson(*est)}});
  }
  t.final = est ? *est : estimate(t.outcomes, d.estimator, opt);
  return t;
}

DesignTrace runGrid(const std::vector<double>& u, int seeds, layout::Estimator estimator, const SyntheticRiser& truth,
                    const analysis::UcOptions& opt, std::uint64_t replicate) {
  DesignTrace t;
  for (double v : u)
    for (int k = 0; k < seeds; ++k) {
      t.outcomes.push_back(truth.draw(v, k, replicate));
      t.core_hours += t.outcomes.back().core_seconds / 3600.0;
    }
  t.batches = 1;
  t.final = estimate(t.outcomes, estimator, opt);
  return t;
}

json Comparison::toJson() const {
  return {{"replicates", replicates},
          {"grid", {{"core_hours", grid_core_hours}, {"median_width", grid_width}, {"coverage", grid_coverage}}},
          {"adaptive",
           {{"core_hours", adaptive_core_hours},
            {"median_width", adaptive_width},
            {"coverage", adaptive_coverage},
            {"reached_width", adaptive_reached}}},
          {"cost_ratio", cost_ratio}};
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

//! A U_L set that located nothing is the whole line (it holds the truth); a U_50 that is not
//! supported makes no claim and covers nothing.
bool covers(const CriticalVelocity& c, double truth) {
  auto r = c.range();
  if (!r) return c.method == layout::Estimator::Level;
  return r->lo <= truth && truth <= r->hi;
}

}  // namespace

Comparison compare(const ensemble::AdaptiveDesign& design, int seeds, int grid_velocities, int grid_seeds,
                   SyntheticRiser truth, const analysis::UcOptions& opt, int replicates, double uc_lo, double uc_hi,
                   bool target_from_grid) {
  Comparison c;
  c.replicates = replicates;
  std::vector<double> gridU;
  for (int k = 0; k < grid_velocities; ++k)
    gridU.push_back(design.u_lo + k * (design.u_hi - design.u_lo) / (grid_velocities - 1));
  // Replicate r's truth, and the value both estimands share: where the median of y (mu, the floor
  // noise aside) crosses the threshold, which is U_L and also where P(unstable) = 1/2.
  auto truthOf = [&](int r) {
    double f = 0.5 + 0.6180339887498949 * r;
    truth.uc = uc_lo + (uc_hi - uc_lo) * (f - std::floor(f));
    double lo = design.u_lo - 5, hi = design.u_hi + 5;
    for (int it = 0; it < 200; ++it) {
      double mid = 0.5 * (lo + hi);
      (truth.mu(mid) > truth.threshold ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  std::vector<double> gw, aw;
  int gc = 0, ac = 0, reached = 0;
  std::vector<DesignTrace> grids;
  for (int r = 0; r < replicates; ++r) {
    analysis::UcOptions o = opt;
    o.seed = opt.seed + 7919ULL * static_cast<std::uint64_t>(r);
    const double target = truthOf(r);
    DesignTrace g = runGrid(gridU, grid_seeds, design.estimator, truth, o, 1000003ULL + static_cast<std::uint64_t>(r));
    c.grid_core_hours += g.core_hours / replicates;
    gw.push_back(rangeWidth(&g.final));
    gc += covers(g.final, target);
  }
  c.grid_width = median(gw);
  c.grid_coverage = static_cast<double>(gc) / replicates;
  ensemble::AdaptiveDesign d = design;
  if (target_from_grid && std::isfinite(c.grid_width)) d.interval_width = c.grid_width;
  for (int r = 0; r < replicates; ++r) {
    analysis::UcOptions o = opt;
    o.seed = opt.seed + 7919ULL * static_cast<std::uint64_t>(r);
    const double target = truthOf(r);
    DesignTrace a = runAdaptive(d, seeds, truth, o, 2000003ULL + static_cast<std::uint64_t>(r));
    c.adaptive_core_hours += a.core_hours / replicates;
    aw.push_back(rangeWidth(&a.final));
    ac += covers(a.final, target);
    reached += a.stop == StopReason::IntervalWidth;
  }
  c.adaptive_width = median(aw);
  c.adaptive_coverage = static_cast<double>(ac) / replicates;
  c.adaptive_reached = static_cast<double>(reached) / replicates;
  c.cost_ratio = c.adaptive_core_hours > 0 ? c.grid_core_hours / c.adaptive_core_hours : 0;
  return c;
}

}  // namespace riser::adaptive
