#include "adaptive/Design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace riser::adaptive {

using analysis::CriticalVelocity;
using ensemble::AdaptiveDesign;
using ensemble::DesignPoint;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// What the outcomes say about one velocity.
struct Site {
  int runs = 0, developed = 0, unstable = 0, choking = 0, failed = 0, pending = 0;
  double cost = 0;
  int costed = 0;
  bool choked() const { return choking > 0 && 2 * choking >= runs - pending; }
  bool blocked() const { return failed >= 2 || choked(); }
  //! Every completed realization ran but none developed (choking, or not stationary in the run).
  bool barren() const { return developed == 0 && failed < runs - pending; }
};

std::map<double, Site> sites(const std::vector<Outcome>& so_far) {
  std::map<double, Site> m;
  for (const auto& o : so_far) {
    Site& s = m[o.u];
    ++s.runs;
    switch (o.kind) {
      case Outcome::Kind::Pending: ++s.pending; break;
      case Outcome::Kind::Developed:
        ++s.developed;
        s.unstable += o.unstable;
        break;
      case Outcome::Kind::Undeveloped: s.choking += o.choking; break;
      case Outcome::Kind::Failed: ++s.failed; break;
    }
    if (o.kind != Outcome::Kind::Pending && o.core_seconds > 0) s.cost += o.core_seconds, ++s.costed;
  }
  return m;
}

// Mean recorded cost of a realization at the sampled velocity nearest to u (with a cost), else of all.
double costNear(const std::map<double, Site>& m, double u) {
  double best = kInf, cost = 0, all = 0;
  int n = 0;
  for (const auto& [v, s] : m) {
    if (s.costed == 0) continue;
    all += s.cost, n += s.costed;
    if (std::abs(v - u) < best) best = std::abs(v - u), cost = s.cost / s.costed;
  }
  return std::isfinite(best) ? cost : (n ? all / n : 0.0);
}

}  // namespace

double snap(const AdaptiveDesign& d, double u) {
  const double h = d.step();
  double k = std::round((u - d.u_lo) / h);
  double s = std::clamp(d.u_lo + k * h, d.u_lo, d.u_hi);
  return std::round(s * 1e9) / 1e9;
}

double rangeWidth(const CriticalVelocity* est) {
  if (!est) return kInf;
  auto r = est->range();
  if (!r || !std::isfinite(r->lo) || !std::isfinite(r->hi)) return kInf;
  return r->hi - r->lo;
}

std::vector<DesignPoint> accumulate(std::vector<DesignPoint> points, const std::vector<DesignPoint>& add) {
  for (const auto& a : add) {
    auto it = std::find_if(points.begin(), points.end(), [&](const DesignPoint& p) { return p.u == a.u; });
    if (it == points.end()) points.push_back(a);
    else it->seeds += a.seeds;
  }
  return points;
}

const char* phaseName(Phase p) {
  switch (p) {
    case Phase::Initial: return "initial";
    case Phase::Explore: return "explore";
    case Phase::Straddle: return "straddle";
    case Phase::Refine: return "refine";
  }
  return "?";
}

const char* stopReasonName(StopReason s) {
  switch (s) {
    case StopReason::IntervalWidth: return "interval_width";
    case StopReason::Budget: return "budget";
    case StopReason::MaxBatches: return "max_batches";
    case StopReason::Exhausted: return "exhausted";
  }
  return "?";
}

std::optional<Phase> parsePhase(const std::string& name) {
  for (Phase p : {Phase::Initial, Phase::Explore, Phase::Straddle, Phase::Refine})
    if (name == phaseName(p)) return p;
  return std::nullopt;
}

std::optional<StopReason> parseStopReason(const std::string& name) {
  for (StopReason s : {StopReason::IntervalWidth, StopReason::Budget, StopReason::MaxBatches, StopReason::Exhausted})
    if (name == stopReasonName(s)) return s;
  return std::nullopt;
}

Decision decide(const AdaptiveDesign& d, int seeds_per_velocity, const std::vector<Outcome>& so_far,
                const CriticalVelocity* est, int batches) {
  Decision out;
  const int seeds = std::max(1, seeds_per_velocity);
  if (batches >= d.max_batches) {
    out.stop = StopReason::MaxBatches;
    out.why = "the design reached its cap of " + std::to_string(d.max_batches) + " batches";
    return out;
  }
  if (batches == 0) {
    out.phase = Phase::Initial;
    const int n = d.initial_velocities;
    for (int k = 0; k < n; ++k) {
      double u = k == 0 ? d.u_lo : k == n - 1 ? d.u_hi : snap(d, d.u_lo + k * (d.u_hi - d.u_lo) / (n - 1));
      out.add = accumulate(out.add, {{u, seeds}});
    }
    out.why = std::to_string(out.add.size()) + " velocities evenly over [" + num(d.u_lo) + ", " + num(d.u_hi) +
              "] m/s, " + std::to_string(seeds) + " seed" + (seeds == 1 ? "" : "s") + " each";
    return out;
  }

  const auto m = sites(so_far);
  double spent = 0;
  for (const auto& o : so_far) spent += o.core_seconds / 3600.0;
  const double width = rangeWidth(est);
  if (width <= d.interval_width) {
    out.stop = StopReason::IntervalWidth;
    out.why = std::string(est->method == layout::Estimator::Level ? "the U_L set" : "the U_50 range") + " is " + num(width) +
              " m/s wide, at most the target " +
              num(d.interval_width) + " m/s";
    return out;
  }
  if (spent >= d.budget_core_hours) {
    out.stop = StopReason::Budget;
    out.why = "spent " + num(spent) + " of the " + num(d.budget_core_hours) + " core-hour budget";
    return out;
  }

  // Velocities at or below one that chokes are outside the riser's operating range, and so are
  // those below every developed one where nothing developed (runs too short to fill the riser
  // there): no site is placed at or under the highest of them.
  double minDeveloped = kInf, maxDeveloped = -kInf;
  for (const auto& [u, s] : m)
    if (s.developed > 0) minDeveloped = std::min(minDeveloped, u), maxDeveloped = std::max(maxDeveloped, u);
  double floorU = d.u_lo;
  bool chokedFloor = false;
  for (const auto& [u, s] : m)
    if ((s.choked() || (s.barren() && std::isfinite(minDeveloped) && u < minDeveloped)) && u >= floorU)
      floorU = u, chokedFloor = true;
  auto usable = [&](double u) {
    auto it = m.find(u);
    if (chokedFloor && u <= floorU) return false;
    return it == m.end() || !it->second.blocked();
  };

  std::vector<double> chosen;
  auto range = est ? est->range() : std::nullopt;
  const int parts = std::max(1, d.batch / seeds);
  if (range) {
    double lo = std::isfinite(range->lo) ? range->lo : floorU;
    double hi = std::isfinite(range->hi) ? range->hi : d.u_hi;
    lo = std::clamp(lo, floorU, d.u_hi);
    hi = std::clamp(hi, lo, d.u_hi);
    // An open side: the data end before the range does, so the first site goes out there, halfway
    // from the outermost developed velocity to the usable edge.
    std::string outward;
    if (!std::isfinite(range->lo) && std::isfinite(minDeveloped)) {
      double u = snap(d, 0.5 * (floorU + minDeveloped));
      if (u > floorU && u < minDeveloped && usable(u)) chosen.push_back(u), outward = "; open below, so first " + num(u);
    }
    if (!std::isfinite(range->hi) && std::isfinite(maxDeveloped) && static_cast<int>(chosen.size()) < parts) {
      double u = snap(d, 0.5 * (maxDeveloped + d.u_hi));
      if (u > maxDeveloped && u < d.u_hi && usable(u)) chosen.push_back(u), outward += "; open above, so " + num(u);
    }
    const int rest = parts - static_cast<int>(chosen.size());
    out.phase = Phase::Refine;
    if (est->crossing) {
      // The U_L set is a union of grid gaps: only velocities sampled inside it narrow it. Every
      // velocity strictly inside is ambiguous (its median within its bound of L). Bisect the set's
      // gaps between them, widest first; slots left over give more seeds to the ambiguous
      // velocities, fewest seeds first (a velocity whose median sits on L stays ambiguous however
      // many seeds it gets, so new velocities come first).
      std::vector<double> edges = {lo};
      std::vector<std::pair<std::size_t, double>> ambiguous;
      for (const auto& p : est->crossing->points)
        // A velocity with only unresolved runs (counted on neither side) splits no gap.
        if (p.u > lo && p.u < hi && p.counted() > 0) edges.push_back(p.u), ambiguous.emplace_back(p.counted(), p.u);
      edges.push_back(hi);
      std::vector<std::pair<double, double>> gaps;
      for (std::size_t i = 0; i + 1 < edges.size(); ++i) gaps.emplace_back(edges[i], edges[i + 1]);
      std::stable_sort(gaps.begin(), gaps.end(),
                       [](const auto& a, const auto& b) { return a.second - a.first > b.second - b.first; });
      std::string mids;
      // A lattice site where two or more runs ended without developing (still filling in the run's
      // time) gives no class however often it is repeated: the next site up the gap is taken.
      auto fruitless = [&](double u) {
        auto it = m.find(u);
        return it != m.end() && it->second.barren() && it->second.runs - it->second.pending >= 2;
      };
      for (const auto& [a, b] : gaps) {
        if (static_cast<int>(chosen.size()) >= parts) break;
        double u = snap(d, 0.5 * (a + b));
        while (u > a && u < b && fruitless(u)) u = snap(d, u + d.step());
        if (u > a && u < b && usable(u) && std::find(chosen.begin(), chosen.end(), u) == chosen.end())
          chosen.push_back(u), mids += (mids.empty() ? "" : ", ") + num(u);
      }
      std::stable_sort(ambiguous.begin(), ambiguous.end());
      std::string more;
      for (const auto& [n, u] : ambiguous) {
        if (static_cast<int>(chosen.size()) >= parts) break;
        if (usable(u) && std::find(chosen.begin(), chosen.end(), u) == chosen.end())
          chosen.push_back(u), more += (more.empty() ? "" : ", ") + num(u);
      }
      out.why = "the U_L set [" + num(lo) + ", " + num(hi) + "] m/s" +
                (mids.empty() ? std::string() : ": bisect its gaps (" + mids + ")") +
                (more.empty() ? std::string() : "; more seeds where the class is ambiguous (" + more + ")") + outward;
    } else {
      for (int k = 1; k <= rest; ++k) {
        double u = snap(d, lo + k * (hi - lo) / (rest + 1));
        if (usable(u)) chosen.push_back(u);
      }
      out.why = "split the " + analysis::toString(est->method) + " range [" + num(lo) + ", " + num(hi) + "] m/s into " +
                std::to_string(rest + 1) + " parts" + outward;
    }
  }
  if (chosen.empty() && !range) {
    // Nothing located, but the developed realizations already change class: the evidence
    // is thin (one unstable run), not absent. Sample between the highest unstable and the lowest
    // stable velocity (or across their overlap), so that the test gains power where it is decided.
    double minStable = kInf, maxUnstable = -kInf;
    for (const auto& [u, s] : m) {
      if (s.developed > s.unstable) minStable = std::min(minStable, u);
      if (s.unstable > 0) maxUnstable = std::max(maxUnstable, u);
    }
    if (std::isfinite(minStable) && std::isfinite(maxUnstable)) {
      double lo = std::min(minStable, maxUnstable), hi = std::max(minStable, maxUnstable);
      std::string where = "change class between " + num(lo) + " and " + num(hi) + " m/s";
      if (lo == hi) {
        // One velocity holds both classes: sample the gaps on either side of it, up to its sampled
        // neighbours (or the usable edges).
        where = "hold both classes at " + num(lo) + " m/s";
        double below = floorU, above = d.u_hi;
        for (const auto& [u, s] : m) {
          if (u < lo && u > below && usable(u)) below = u;
          if (u > hi && u < above) above = u;
        }
        lo = below, hi = above;
      }
      for (int k = 1; k <= parts; ++k) {
        double u = snap(d, lo + k * (hi - lo) / (parts + 1));
        if (usable(u) && std::find(chosen.begin(), chosen.end(), u) == chosen.end()) chosen.push_back(u);
      }
      out.phase = Phase::Straddle;
      out.why = "nothing located yet, but the developed realizations " + where + ": sample there";
    }
  }
  if (chosen.empty()) {
    // Explore: the widest gaps between the velocities sampled so far, within the usable range; when
    // every developed realization is stable (unstable) the transition lies below (above) them.
    std::vector<double> edges;
    double minStable = kInf, maxUnstable = -kInf;
    int developed = 0;
    for (const auto& [u, s] : m) {
      if (chokedFloor && u <= floorU) continue;
      edges.push_back(u);
      developed += s.developed;
      if (s.developed > s.unstable) minStable = std::min(minStable, u);
      if (s.unstable > 0) maxUnstable = std::max(maxUnstable, u);
    }
    edges.push_back(floorU);
    edges.push_back(d.u_hi);
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    const bool allStable = developed > 0 && !std::isfinite(maxUnstable);
    const bool allUnstable = developed > 0 && !std::isfinite(minStable);
    struct Gap {
      double lo, hi;
    };
    std::vector<Gap> gaps;
    for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
      Gap g{edges[i], edges[i + 1]};
      if (allStable && g.hi > minStable) continue;
      if (allUnstable && g.lo < maxUnstable) continue;
      double mid = snap(d, 0.5 * (g.lo + g.hi));
      if (mid <= g.lo || mid >= g.hi || !usable(mid)) continue;  // nothing new fits in this gap
      gaps.push_back(g);
    }
    std::stable_sort(gaps.begin(), gaps.end(), [](const Gap& a, const Gap& b) { return a.hi - a.lo > b.hi - b.lo; });
    for (std::size_t i = 0; i < gaps.size() && static_cast<int>(i) < parts; ++i)
      chosen.push_back(snap(d, 0.5 * (gaps[i].lo + gaps[i].hi)));
    out.phase = Phase::Explore;
    out.why = std::string(est && est->supported ? "the range gives no new velocity" : "nothing located yet") +
              (allStable ? "; every developed realization is stable, so below them" : "") +
              (allUnstable ? "; every developed realization is unstable, so above them" : "") +
              ": bisect the widest gaps";
    if (chosen.empty()) {
      // The lattice is exhausted between the sampled velocities: replicate where there are fewest.
      std::vector<std::pair<int, double>> few;
      for (const auto& [u, s] : m)
        if (usable(u)) few.emplace_back(s.developed, u);
      std::stable_sort(few.begin(), few.end(), [](auto& a, auto& b) { return a.first < b.first; });
      for (std::size_t i = 0; i < few.size() && static_cast<int>(i) < parts; ++i) chosen.push_back(few[i].second);
      out.why += "; no gap is wider than the lattice, so more seeds where there are fewest";
    }
  }
  if (chosen.empty()) {
    out.stop = StopReason::Exhausted;
    out.why = "no usable velocity is left in the range (every candidate chokes or failed twice)";
    return out;
  }
  std::sort(chosen.begin(), chosen.end());
  for (double u : chosen) out.add = accumulate(out.add, {{u, seeds}});

  // The budget: predict the batch from the recorded costs nearby; drop its most expensive runs
  // until it fits, and stop when not even one does.
  auto predict = [&] {
    double c = 0;
    for (const auto& a : out.add) c += a.seeds * costNear(m, a.u) / 3600.0;
    return c;
  };
  out.predicted_core_hours = predict();
  while (!out.add.empty() && spent + out.predicted_core_hours > d.budget_core_hours) {
    auto worst = std::max_element(out.add.begin(), out.add.end(),
                                  [&](auto& a, auto& b) { return costNear(m, a.u) < costNear(m, b.u); });
    if (--worst->seeds == 0) out.add.erase(worst);
    out.predicted_core_hours = predict();
  }
  if (out.add.empty()) {
    out.stop = StopReason::Budget;
    out.why = "the next realization would take the spent " + num(spent) + " core-hours past the budget of " +
              num(d.budget_core_hours);
  }
  return out;
}

CriticalVelocity estimate(const std::vector<Outcome>& so_far, layout::Estimator estimator,
                          const analysis::UcOptions& opt) {
  std::vector<double> u, y;
  std::vector<int> unstable, stratum;
  std::vector<double> distinct;
  for (const auto& o : so_far)
    if (o.kind == Outcome::Kind::Developed) distinct.push_back(o.u);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  // U_L counts every run that ended: developed with its y, dense above the level, the other
  // undeveloped ones aside (unresolved); U_50 sees the developed and the dense.
  std::vector<double> lu, ly;
  std::vector<int> ls;
  std::vector<analysis::Outcome> lo;
  for (const auto& o : so_far) {
    if (o.kind == Outcome::Kind::Pending || o.kind == Outcome::Kind::Failed) continue;
    const int st = static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), o.u) - distinct.begin());
    const analysis::Outcome k = o.kind == Outcome::Kind::Developed ? analysis::Outcome::Developed
                                : o.dense                          ? analysis::Outcome::Dense
                                                                   : analysis::Outcome::Unresolved;
    lu.push_back(o.u), ly.push_back(o.kind == Outcome::Kind::Developed ? o.y : std::nan("")), ls.push_back(st);
    lo.push_back(k);
    if (k == analysis::Outcome::Unresolved) continue;
    u.push_back(o.u);
    y.push_back(o.y);
    unstable.push_back(o.unstable || k == analysis::Outcome::Dense ? 1 : 0);
    stratum.push_back(st);
  }
  return estimator == layout::Estimator::Logistic ? analysis::logisticCriticalVelocity(u, unstable, stratum, opt)
                                 : analysis::levelCriticalVelocity(lu, ly, ls, opt, lo);
}

}  // namespace riser::adaptive
