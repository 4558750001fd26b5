#include "analysis/ReportSections.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "analysis/Filter.hpp"
#include "analysis/ReportFormat.hpp"

namespace riser::analysis {


namespace {

const Summary& find(const PointResult& p, const std::string& n) {
  for (const auto& m : p.metrics)
    if (m.name == n) return m.s;
  throw std::logic_error(n);
}

//! The points in table order: group by group (as the groups first appear), each by increasing U;
//! the study's own order when the velocity is not a grid key.
std::vector<const PointResult*> pointsByU(const StudyResult& r) {
  std::vector<const PointResult*> out;
  if (!r.velocity_in_grid || r.groups.empty()) {
    for (const auto& p : r.points) out.push_back(&p);
    return out;
  }
  for (const auto& g : r.groups) {
    std::vector<std::size_t> idx = g.points;
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return r.points[a].velocity < r.points[b].velocity;
    });
    for (std::size_t i : idx) out.push_back(&r.points[i]);
  }
  return out;
}

}  // namespace

std::vector<Block> reportHeader(const StudyResult& r) {
  Blocks b;
  const auto& c = r.counts;
  b.out.push_back(Heading{"Study report: " + r.name, 1});
  b.para(std::to_string(c.planned) + " realizations planned: " + std::to_string(c.included) + " analysed, " +
         std::to_string(c.excluded) + " excluded (done but unusable), " + std::to_string(c.failed) + " failed, " +
         std::to_string(c.missing) + " missing, " + std::to_string(c.running) + " still running. Metrics from cache: " +
         std::to_string(c.from_cache) + ".");
  if (!r.program_version.empty())
    b.para("Program version: " + r.program_version + ". Settings hash: " + r.settings.hash() + ".");
  for (const auto& w : r.warnings) b.out.push_back(Paragraph{"Warning: " + w, Paragraph::Style::Quote});
  return b.out;
}

namespace {

// Each velocity's class against the level: what the U_L set is made of; then the groups' notes.
std::vector<Block> levelClassBlocks(const StudyResult& r) {
  Blocks b;
  // Each velocity's class against the level: what the U_L set is made of.
  for (const auto& g : r.groups) {
    const auto& lc = g.uc[kUcLevel].crossing;
    if (!lc) continue;
    const auto t = levelPointTable(*lc);
    b.para("Classes against the level " + num(r.settings.unstable.threshold) + " (" + groupLabel(g.fixed) +
           "): per velocity the counted realizations (developed and dense), the unresolved ones counted aside, "
           "how many lie above and below the level, the exact sign tests' p-values (each sequence tests at " +
           num(lc->alpha_side, 3) + "), the median, the class the sequences gave with the rule that gave it, and "
           "the magnitude set's class (log-symmetric seeds, bounds at " + num(lc->alpha_each, 3) + " each).");
    b.table(t.head, t.rows);
  }
  for (const auto& g : r.groups)
    for (const auto& n : g.notes) b.para("Note (" + groupLabel(g.fixed) + "): " + n, true);
  return b.out;
}

// U_L and U_50 of each group minus the first group's.
std::vector<Block> differenceBlocks(const StudyResult& r) {
  Blocks b;
  if (!r.differences.empty()) {
    b.heading("Critical velocity: differences between groups");
    std::vector<std::vector<std::string>> dr;
    for (const auto& d : r.differences) {
      std::string rs = "n/a";
      if (d.range) {  // appended: GCC 12's -Wrestrict misfires on "[" + std::string&&
        rs = "[";
        rs += std::isfinite(d.range->lo) ? num(d.range->lo) : "open";
        rs += ", ";
        rs += std::isfinite(d.range->hi) ? num(d.range->hi) : "open";
        rs += "]";
      }
      dr.push_back({groupLabel(d.group) + " minus " + groupLabel(d.reference), toString(d.method),
                    d.difference ? num(*d.difference) : "n/a", rs, d.note});
    }
    b.table({"groups", "method", "difference [m/s]", "range", "how"}, dr);
  }
  return b.out;
}

// The critical velocity under the alternative analysis choices, beside the reported one.
std::vector<Block> sensitivityBlocks(const StudyResult& r) {
  Blocks b;
  if (!r.choice_variants.empty()) {
    b.heading("Critical velocity: sensitivity to the analysis choices");
    std::vector<std::vector<std::string>> sr;
    auto briefOf = [&](const CriticalVelocity& u) {
      if (u.method == Estimator::Onset)
        return u.breakpoint && std::isfinite(*u.breakpoint) ? num(*u.breakpoint) + " (descriptive)" : std::string("none");
      const auto rg = u.range();
      if (!u.supported || !rg) return std::string("not supported");
      auto side = [](double v, const char* open) { return std::isfinite(v) ? num(v) : std::string(open); };
      return (u.estimate && std::isfinite(*u.estimate) ? num(*u.estimate) : std::string("-")) + " " +
             (u.rangeKind() == RangeKind::Bracket ? "bracket " : "") + "[" + side(rg->lo, "below") + ", " +
             side(rg->hi, "above") + "]";
    };
    for (std::size_t gi = 0; gi < r.groups.size(); ++gi) {
      std::vector<std::string> base = {groupLabel(r.groups[gi].fixed), "as reported"};
      for (const auto& u : r.groups[gi].uc) base.push_back(briefOf(u));
      sr.push_back(base);
      for (const auto& v : r.choice_variants) {
        if (v.error) {
          sr.push_back({groupLabel(r.groups[gi].fixed), v.description, "error: " + *v.error, ""});
          continue;
        }
        if (gi >= v.groups.size()) continue;
        const auto& g = v.groups[gi];
        std::vector<std::string> row = {groupLabel(r.groups[gi].fixed), v.description};
        for (const auto& m : g.uc) row.push_back(briefOf(m));
        sr.push_back(row);
      }
    }
    b.table({"group", "analysis", "U_L and set", "U_50 and range", "onset breakpoint"}, sr);
  }
  return b.out;
}

}  // namespace

namespace {
// The filter box of the order parameter, and what it is on each grid of the study (Filter.hpp).
std::string filterText(const StudyResult& r) {
  const FilterBox& f = r.settings.filter;
  std::set<std::tuple<int, int, double, double>> grids;
  for (const auto& inc : r.included) grids.insert({inc.metrics.ny, inc.metrics.nz, inc.metrics.width, inc.metrics.height});
  std::string per = f.given ? "" : "the default, the paper's cell";
  for (const auto& [ny, nz, w, h] : grids) {
    const FilterFit fit = fitFilter(f, ny, nz, w, h);
    const std::string grid = std::to_string(ny) + " x " + std::to_string(nz) + " grid of " + num(w) + " x " + num(h) + " m";
    per += (per.empty() ? "" : "; ") +
           (fit.fits ? std::to_string(fit.cells.y) + " x " + std::to_string(fit.cells.z) + " solver cells per box on the " + grid
                     : "the solver's own " + boxText(w / ny, h / nz) + " cell on the " + grid + ", which does not refine the box");
  }
  // In the units of the literature on filtered statistics: particle diameters and Delta g / v_t^2.
  for (const auto& p : r.points)
    if (p.profiles && p.profiles->d_p > 0 && p.profiles->v_t > 0) {
      const PointProfiles& q = *p.profiles;
      const double scale = q.g / (q.v_t * q.v_t);
      per = num(f.width / q.d_p, 3) + " x " + num(f.height / q.d_p, 3) + " particle diameters, Delta g / v_t^2 = " +
            num(f.width * scale, 3) + " x " + num(f.height * scale, 3) + " with v_t = " + num(q.v_t, 3) + " m/s; " + per;
      break;
    }
  return "boxes of " + boxText(f.width, f.height) + (per.empty() ? "" : " (" + per + ")");
}
}  // namespace

std::vector<Block> criticalVelocitySection(const StudyResult& r) {
  Blocks b;
  const auto& c = r.counts;
  // Critical velocity.
  b.heading("Critical superficial velocity");
  const std::string confPct = num(100 * r.settings.confidence, 3) + " %";
  if (!r.velocity_in_grid) {
    b.para("Not applicable: the grid does not vary " + r.settings.velocity_key + ".");
  } else {
    b.para("Order parameter: " + metricLabel(r.settings.unstable.metric) + " (`" + r.settings.unstable.metric +
         "`) on " + filterText(r) + "; a realization is unstable when it exceeds " + num(r.settings.unstable.threshold) +
         ". Every run is an outcome (" + std::to_string(c.included - c.undeveloped) + " of " +
         std::to_string(c.included) + " developed" +
         (c.continued ? "; " + std::to_string(c.continued) + " not developed at run.t_end were continued, " +
                            num(c.continued_seconds) + " simulated seconds more in all"
                      : std::string()) +
         "): U_L counts a run still choking or accumulating at its end as "
         "above the level (dense) and gives the set the unresolved ones could move it to; U_50 counts the dense "
         "runs as unstable; the onset description fits the developed ones.");
    std::vector<std::vector<std::string>> rows;
    std::vector<bool> bad;
    for (const auto& g : r.groups)
      for (const auto& u : g.uc) {
        const std::string name = u.method == Estimator::Level ? "U_L (level " + num(r.settings.unstable.threshold) + ")"
                                 : u.method == Estimator::Logistic ? "U_50 (logistic)" : "onset breakpoint (descriptive)";
        std::string est = u.method == Estimator::Onset ? (u.breakpoint ? num(*u.breakpoint) + " (this design)" : "none")
                          : u.supported && u.estimate ? num(*u.estimate) + (u.method == Estimator::Level ? " (interpolated)" : "")
                          : (u.supported && u.bracket_lo ? "none (separated)" : "none");
        rows.push_back({groupLabel(g.fixed), name, est, u.method == Estimator::Onset ? "none" : ciUc(u), u.decision, u.validity});
        bad.push_back(u.method != Estimator::Onset && !u.supported);
      }
    b.table({"group", "estimand", "estimate [m/s]", confPct + " set, interval or bracket", "decision", "validity"}, rows,
          bad);
    for (auto* part : {&levelClassBlocks, &differenceBlocks, &sensitivityBlocks}) {
      auto blocks = (*part)(r);
      b.out.insert(b.out.end(), blocks.begin(), blocks.end());
    }
  }
  return b.out;
}

std::vector<Block> developedSection(const StudyResult& r) {
  Blocks b;
  // Developed state.
  b.heading("Developed-state check");
  {
    std::vector<std::vector<std::string>> rows;
    for (const auto& inc : r.included)
      if (!inc.developed)
        rows.push_back({inc.entry.id, valuesLabel(inc.entry.values), std::to_string(inc.entry.seed_index),
                        "not developed: " + inc.developed.text()});
    if (rows.empty()) b.para("Every analysed realization passed the developed-state check.");
    else {
      b.para(std::to_string(rows.size()) + " realization(s) are not developed and enter no mean and no critical velocity:", true);
      b.table({"id", "point", "seed index", "reason"}, rows);
    }
  }

  return b.out;
}

std::vector<Block> pointsSection(const StudyResult& r) {
  Blocks b;
  const std::string confPct = num(100 * r.settings.confidence, 3) + " %";
  // Per point table.
  b.heading("Per grid point (developed realizations, mean over seeds)");
  {
    std::vector<std::vector<std::string>> rows;
    for (const PointResult* pp : pointsByU(r)) {
      const PointResult& p = *pp;
      const auto &ex = find(p, "rms_excess_relative"), &di = find(p, "dispersion_index"), &rr = find(p, "rms_rel"),
                 &ppc = find(p, "particles_per_cell"), &h = find(p, "mean_c"), &cl = find(p, "clusters_per_snapshot"),
                 &ws = find(p, "cluster_wall_share"), &vs = find(p, "v_shaped_per_snapshot"),
                 &cs = find(p, "cluster_central_share"),
                 &pr = find(p, "rms_profile_relative");
      bool any = !p.members.empty();
      auto m = [&](const Summary& x) { return any ? num(x.mean) : std::string("n/a"); };
      rows.push_back({valuesLabel(p.values),
                      std::to_string(p.members.size()) + " / " + std::to_string(p.planned) +
                          (p.undeveloped.empty() ? "" : " (" + std::to_string(p.undeveloped.size()) + " not developed)"),
                      m(ex), ci(ex.t_ci), m(di), ci(di.t_ci), m(rr), m(pr), m(ppc), m(h), m(cl), m(ws),
                      m(cs) + " " + ci(cs.t_ci), m(vs),
                      any ? num(p.unstable_fraction) : "n/a"});
    }
    b.table({"point", "developed / planned", "rel. excess RMS", "t-CI", "dispersion index D", "D t-CI", "raw rel. RMS",
           "steady-profile rel. RMS", "particles / cell", "hold-up mean c", "clusters / snapshot", "wall share",
           "central-band share (t-CI)", "V-shaped / snapshot", "P(unstable)"},
          rows);
  }
  b.para("Intervals: Student-t over seeds (" + confPct + "), lower ends held at 0 for these non-negative quantities. "
       "All other per-point metrics (absolute RMS, cluster areas, solids in clusters, wall strands, V-index, bootstrap "
       "intervals) are in report.json.");

  return b.out;
}

std::vector<Block> clusterDynamicsSection(const StudyResult& r) {
  Blocks b;
  // Cluster dynamics and the velocities in and behind clusters (ClusterDynamics.hpp).
  b.heading("Cluster dynamics and velocities (developed realizations, mean over seeds)");
  {
    std::vector<std::vector<std::string>> rows;
    for (const PointResult* pp : pointsByU(r)) {
      const PointResult& p = *pp;
      if (p.members.empty()) continue;
      auto m = [&](const char* n) { return num(find(p, n).mean); };
      auto mc = [&](const char* n) { return num(find(p, n).mean) + " " + ci(find(p, n).t_ci); };
      rows.push_back({valuesLabel(p.values), m("cluster_births_per_pair"), m("cluster_vanishings_per_pair"),
                      m("cluster_mergers_per_pair"), m("cluster_splits_per_pair"), m("cluster_continuations_per_pair"),
                      m("cluster_growth_per_frame"), mc("wall_cluster_vz"), m("wall_cluster_descending_share"),
                      m("gas_uz_cluster") + " / " + m("gas_uz_wake") + " / " + m("gas_uz_dilute"),
                      m("particle_vz_cluster") + " / " + m("particle_vz_wake") + " / " + m("particle_vz_dilute")});
    }
    b.table({"point", "births / pair", "vanishings / pair", "mergers / pair", "splits / pair", "continued / pair",
           "area ratio / frame", "wall-cluster v_z [m/s] (t-CI)", "share descending",
           "gas u_z: cluster / wake / dilute [m/s]", "particle v_z: cluster / wake / dilute [m/s]"},
          rows);
  }
  b.para("Clusters of consecutive snapshots are linked when they share a cell: no predecessor is a birth, two or more a "
       "merger; no successor a vanishing, two or more a split. A one-to-one link is a continuation; the wall-cluster "
       "velocity is the solids-weighted centroid velocity of continuing clusters that touch a wall (negative: sliding "
       "down). Wake: cells within two rows above a cluster cell of the same column that are not in a cluster. Gas u_z "
       "is a cell mean, particle v_z weighted by the simulated particles per cell. Per pair counts depend on the "
       "snapshot interval (output.field_interval): a cluster that moves more than its length between snapshots "
       "counts as a vanishing and a birth.");

  return b.out;
}

namespace {

std::string methodsText(const StudyResult& r) {
  const auto& s = r.settings;
  std::ostringstream m;
  m << "- Developed region: snapshots with t >= " << num(s.developed.t_discard) << " s and cells with centre "
    << num(s.developed.z_min) << " m <= z <= " << (std::isfinite(s.developed.z_max) ? num(s.developed.z_max) + " m" : "top")
    << (s.developed.given ? "" : " (not given: defaults)") << ".\n";
  m << "- Order parameter: c = kappa N per cell (N simulated particles, kappa = sum c / sum N over the developed "
       "set). A homogeneous suspension has Poisson N, so var(c) = kappa mean(c) is the sampling floor of the "
       "simulated particles. Dispersion index D = var(c) / (kappa mean c) (1 when homogeneous; grows with N_IN "
       "where there is structure); relative excess RMS = sqrt(max(var(c) - kappa mean c, 0)) / mean c (does not "
       "move with N_IN). Raw RMS = sqrt(var(c)) over all developed cells and snapshots. Standard errors from the "
       "effective sample size of the per-snapshot series (Geyer initial positive sequence), delta method.\n";
  m << "- Filter: solid fraction and simulated-particle counts are summed over " << filterText(r)
    << " before the RMS, its Poisson floor and D are taken, so that grids of different resolution measure the "
       "variance at one scale (docs/ANALYSIS.md, \"Filter\"); the clusters are found on the solver's cells.\n";
  m << "- Developed-state check: at least " << num(s.check.min_particles_per_cell)
    << " simulated particles per developed filter box; hold-up and relative excess RMS stationary (halves of the window "
       "differ by more than " << num(100 * s.check.max_relative_drift) << " % with |z| > " << num(s.check.stationarity_z)
    << ", each half's SE from its own effective sample size); over the window the domain keeps at most "
    << num(100 * s.check.max_accumulation) << " % of the injected solids and at most "
    << num(100 * s.check.max_bottom_outflow) << " % fall out of the bottom (choking).\n";
  m << "- Clusters: " << s.cluster.connectivity << "-connected regions of cells with c > "
    << (s.cluster.threshold >= 0 ? num(s.cluster.threshold) + " (absolute)"
                                 : num(s.cluster.threshold_factor) + " x the realization's developed mean c")
    << ", at least " << s.cluster.min_cells << " cell(s). Near-wall: cell centre within " << num(s.cluster.wall_band)
    << " W of a wall. Wall strand: near-wall share >= " << num(s.cluster.wall_share_min)
    << " and taller than wide. V-shaped: centroid within " << num(s.cluster.central_band)
    << " W of the centre line, near-wall share below that, >= 3 columns and V-index >= " << num(s.cluster.v_index_min)
    << ".\n";
  m << "- Per grid point: mean, sample sd, Student-t " << num(100 * s.confidence) << " % interval (lower end held at 0) "
       "and percentile bootstrap interval (" << s.bootstrap_resamples << " resamples) over the developed seeds.\n";
  m << "- Critical velocity, (a) U_L, the headline: the velocity at which the median over seeds of y = "
    << s.unstable.metric << " crosses the level L = " << num(s.unstable.threshold)
    << ". Per velocity the mean of log y (clamped at " << num(s.onset.floor)
    << ") with a moderated variance (its own sample variance combined with a log-variance model linear in U, "
       "pooled across velocities, whose prior degrees of freedom are estimated and capped by those it rests on); "
       "one-sided " << num(100 * s.confidence) << " % bounds with Bonferroni's correction over the tested velocities "
       "class each velocity as above, below or ambiguous; the set runs from the highest velocity significantly "
       "above L to the lowest one above it significantly below L, a union of whole grid gaps; the point inside it is "
       "interpolated on the antitonic (pool-adjacent-violators) fit of the means. (b) U_50, where P(y > L) = 1/2: "
       "Firth-penalised logistic regression; the slope test compares the full model's penalised likelihood with its "
       "maximum at slope 0; interval by profile penalised likelihood; under complete or quasi-complete separation no "
       "point estimate but the grid's bracket. (c) Onset, descriptive only: the breakpoint of the broken-stick fit "
       "log y = a + b (U - mean U) + d (U_c - U)_+ (d >= 0) to the per-velocity means, weighted by moderated "
       "variances (" << num(s.onset.prior_df)
    << " prior degrees of freedom) with a between-velocity discrepancy tau^2, given with its residual degrees of "
       "freedom; no interval and no claim: its noise-free limit moves with the sampled velocities.\n";
  m << "- Excluded realizations (unreadable, wrong scene_hash or seed, status not complete, missing datasets, mass "
       "balance violated) are listed below and never enter any statistic. Details: docs/ANALYSIS.md.\n";
  return m.str();
}

}  // namespace

std::vector<Block> inputSensitivitySection(const StudyResult& r) {
  Blocks b;
  if (r.input_sensitivity.empty()) return b.out;
  b.heading("Uncertain inputs: Sobol' indices");
  b.para("Per group of the other grid keys and per output: the first-order index S_i and the total index S_Ti of "
         "each uncertain input and the seed's share of the variance, all relative to the variance of one "
         "realization (so the S_i and the seed share add to at most 1 for an additive output), from the rows of the "
         "Saltelli design whose every run developed in every seed; " + num(100 * r.settings.confidence, 3) +
         " % bootstrap-t intervals over rows (docs/SENSITIVITY.md).");
  // Indices are shares of one variance: three decimals for all, so 0.249 stands beside -0.016.
  auto fix3 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  std::size_t fewest = 0;
  for (const auto& s : r.input_sensitivity)
    if (s.indices && (fewest == 0 || s.rows_used < fewest)) fewest = s.rows_used;
  if (fewest > 0 && fewest < 64)
    b.para("Only " + std::to_string(fewest) + " rows: below 64 rows the bootstrap-t intervals of the indices "
           "undercover (measured on the Ishigami function: 0.6 to 0.95 at 8 rows, docs/SENSITIVITY.md \"Small N\"); "
           "read them as rough, and the linear effects below as the sharper statement when R^2 is high.",
           true);
  auto est = [&](const Estimate& e) {
    return fix3(e.value) + (e.ci ? " [" + fix3(e.ci->lo) + ", " + fix3(e.ci->hi) + "]" : std::string());
  };
  std::vector<std::vector<std::string>> rows;
  for (const auto& s : r.input_sensitivity) {
    const std::string group = groupLabel(s.fixed), used = std::to_string(s.rows_used) + " / " + std::to_string(s.rows_planned);
    if (!s.indices) {
      rows.push_back({group, s.output, used, "-", "-", "-", s.why_not});
      continue;
    }
    for (std::size_t i = 0; i < s.inputs.size(); ++i)
      rows.push_back({group, s.output, used, s.inputs[i], est(s.indices->first[i]), est(s.indices->total[i]), ""});
    rows.push_back({group, s.output, used, "seed (intrinsic)", est(s.indices->seed_share), "",
                    s.dominant ? s.dominant->reading : ""});
  }
  b.table({"group", "output", "rows used", "input", "first-order S_i", "total S_Ti", "note"}, rows);
  // The output's distribution over the inputs and the seeds.
  std::vector<std::vector<std::string>> dist;
  for (const auto& s : r.input_sensitivity) {
    if (!s.distribution || s.distribution->quantiles.size() != 5) continue;
    const auto& d = *s.distribution;
    const std::string mean = s.indices && s.indices->mean.ci ? num(d.mean, 4) + " " + ci(s.indices->mean.ci) : num(d.mean, 4);
    dist.push_back({groupLabel(s.fixed), s.output, std::to_string(d.n), mean, num(d.sd, 3),
                    num(d.quantiles[0], 4) + " / " + num(d.quantiles[2], 4) + " / " + num(d.quantiles[4], 4)});
  }
  if (!dist.empty()) {
    b.para("The outputs under the input distribution and the seeds: the realizations of the design's A and B runs "
           "(the A_B^(i) runs repeat their coordinates); the mean's interval is the bootstrap's over rows. The CDF of "
           "the first output is a plot.");
    b.table({"group", "output", "realizations", "mean", "sd", "5 / 50 / 95 %"}, dist);
  }
  // The linear effects beside them: every run, not only the rows' differences.
  std::vector<std::vector<std::string>> lin;
  std::vector<std::string> head = {"group", "output", "runs", "R^2"};
  const auto& inputs = r.input_sensitivity.front().inputs;
  for (const auto& k : inputs) head.push_back("SRC " + k);
  head.push_back("reading");
  for (const auto& s : r.input_sensitivity) {
    if (!s.linear) continue;
    std::vector<std::string> row = {groupLabel(s.fixed), s.output, std::to_string(s.linear->n)};
    if (s.linear->effects.empty()) {
      row.push_back("-");
      for (std::size_t k = 0; k < inputs.size(); ++k) row.push_back("-");
      row.push_back(s.linear->why_not);
    } else {
      row.push_back(fix3(s.linear->r2));
      for (const auto& e : s.linear->effects)
        row.push_back(fix3(e.src) + " [" + fix3(e.src_ci.lo) + ", " + fix3(e.src_ci.hi) + "]");
      row.push_back(s.linear_dominant);
    }
    lin.push_back(row);
  }
  if (!lin.empty()) {
    b.para("Linear effects: least squares of each run's mean over its seeds on the standardized inputs, over every "
           "run of the design with all its seeds developed; SRC = the change of the output per sd of the input over "
           "the sd of the output (for a linear response of independent inputs SRC^2 is the first-order index of the "
           "mean response, and the SRC^2 add to R^2); intervals at 1 - alpha / d each (Bonferroni over the inputs).");
    b.table(head, lin);
  }
  return b.out;
}

std::vector<Block> exclusionsSection(const StudyResult& r) {
  Blocks b;
  b.heading("Excluded, failed and missing realizations");
  if (r.excluded.empty() && r.failed.empty() && r.not_done.empty()) {
    b.para("None.");
    return b.out;
  }
  std::vector<std::vector<std::string>> rows;
  auto row = [&](const layout::IndexRealization& e, const std::string& status, const std::string& reason) {
    rows.push_back({e.id, valuesLabel(e.values), std::to_string(e.seed_index), status, reason});
  };
  for (const auto& e : r.excluded) row(e.entry, "excluded", e.reason);
  for (const auto& e : r.failed) row(e, "failed", e.error);
  for (const auto& e : r.not_done) row(e, layout::statusName(e.status), "");
  b.table({"id", "point", "seed index", "status", "reason"}, rows);
  return b.out;
}

std::vector<Block> methodsSection(const StudyResult& r) {
  Blocks b;
  b.heading("How the numbers were obtained");
  BulletList list;
  std::istringstream ms(methodsText(r));
  std::string line;
  while (std::getline(ms, line))
    if (line.size() > 2) list.items.push_back(line.substr(2));
  b.out.push_back(list);
  return b.out;
}

std::vector<Block> plotsSection(const Gnuplot& gp, const std::vector<Figure>& figures,
                                const std::vector<std::string>& notes) {
  Blocks b;
  b.heading("Plots");
  if (!gp.available()) b.para("No plots: " + gp.why() + ".", true);
  for (const auto& f : figures)
    if (f.made || gp.available()) b.out.push_back(f);
  for (const auto& n : notes) b.para("Note: " + n, true);
  return b.out;
}

}  // namespace riser::analysis
