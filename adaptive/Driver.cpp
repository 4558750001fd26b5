#include "adaptive/Driver.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>

#include "adaptive/Design.hpp"
#include "adaptive/DesignState.hpp"
#include "analysis/Analyze.hpp"
#include "analysis/Study.hpp"
#include "core/util/Errors.hpp"
#include "core/util/Hash.hpp"
#include "ensemble/Mpi.hpp"
#include "ensemble/Results.hpp"

namespace riser::adaptive {

using analysis::CriticalVelocity;
using ensemble::DesignPoint;
using ensemble::Plan;
using ensemble::RealizationState;
using ensemble::Status;
using ensemble::StudyDir;
using ensemble::StudySpec;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string statePath(const StudyDir& dir) { return dir.root + "/design.json"; }

std::string num(double v, const char* f = "%.3g") {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The state as the file says, checked against this spec; a fresh state when there is none.
DesignState loadState(const StudySpec& spec, const StudyDir& dir) {
  const std::string path = statePath(dir);
  if (!fs::exists(path)) return DesignState{spec.name, designHash(spec), std::nullopt, {}, std::nullopt};
  DesignState s = readDesignState(path);
  if (s.design_hash != designHash(spec))
    throw SceneError(path + ": written for another spec (design hash " + s.design_hash + ", " + spec.origin + " has " +
                     designHash(spec) +
                     "): its scene, seeds, range, batch, resolution or analysis changed. Use another --results, "
                     "or move the results aside; only interval_width, budget_core_hours and max_batches may change");
  return s;
}

// Written with the design's settings as this spec has them (the stopping ones may change between runs).
void saveState(const StudySpec& spec, const StudyDir& dir, DesignState& s) {
  s.settings = DesignSettings{spec.design, spec.seed_count};
  writeDesignState(statePath(dir), s);
}

struct Analysed {
  std::vector<Outcome> outcomes;
  std::optional<CriticalVelocity> est;
  double core_hours = 0;
  int developed = 0, undeveloped = 0, failed = 0;
};

// The files -> outcomes and the estimator, through the analysis the report uses (same settings,
// same functions), so the design stops on the interval the report then shows.
Analysed analyse(const StudySpec& spec, const Plan& plan, const StudyDir& dir,
                 const std::vector<RealizationState>& states) {
  Analysed a;
  ensemble::writeIndex(plan, dir, states);
  const layout::StudyIndex index = ensemble::studyIndex(plan, states);
  analysis::AnalysisSettings settings = analysis::studySettings(index, dir.index(), spec.raw, spec.origin);
  std::ostream quiet(nullptr);
  analysis::StudyResult r = analysis::analyzeStudy(dir.root, index, settings, quiet, false);
  for (std::size_t i = 0; i < plan.realizations.size(); ++i) {
    const auto& rz = plan.realizations[i];
    Outcome o;
    o.u = plan.points[rz.point].values.at(spec.design.velocity_key).get<double>();
    o.seed_index = rz.seed_index;
    o.core_seconds = states[i].wall_time > 0 ? states[i].wall_time : 0.0;
    if (states[i].status == Status::Failed) {
      o.kind = Outcome::Kind::Failed;
      o.cause = states[i].error;
    } else if (states[i].status != Status::Done) {
      o.kind = Outcome::Kind::Pending;
    } else {
      o.kind = Outcome::Kind::Undeveloped;
      o.cause = "not analysed";
      for (const auto& inc : r.included)
        if (inc.entry.id == rz.id) {
          o.kind = inc.developed ? Outcome::Kind::Developed : Outcome::Kind::Undeveloped;
          o.y = analysis::orderParameter(inc.metrics, settings.unstable.metric);
          o.unstable = inc.unstable;
          o.cause = inc.developed.text();
          o.choking = inc.developed.has(analysis::DevelopedFailure::Choking);
          o.dense = inc.outcome == analysis::Outcome::Dense;
        }
      for (const auto& ex : r.excluded)
        if (ex.entry.id == rz.id) o.cause = ex.reason;
    }
    a.developed += o.kind == Outcome::Kind::Developed;
    a.undeveloped += o.kind == Outcome::Kind::Undeveloped;
    a.failed += o.kind == Outcome::Kind::Failed;
    a.core_hours += o.core_seconds / 3600.0;
    a.outcomes.push_back(o);
  }
  if (!r.groups.empty() && r.groups[0].uc.size() > analysis::kUcLogistic)
    a.est = r.groups[0].ucOf(spec.design.estimator);  // one enum: no translation
  return a;
}

BatchResult resultOf(const Analysed& a) {
  const CriticalVelocity* e = a.est ? &*a.est : nullptr;
  double w = rangeWidth(e);
  BatchResult r;
  r.core_hours = a.core_hours;
  r.developed = a.developed, r.undeveloped = a.undeveloped, r.failed = a.failed;
  if (e) r.uc = RangeRecord::of(*e), r.decision = e->decision;
  if (std::isfinite(w)) r.width = w;
  return r;
}

std::string rangeText(const std::optional<RangeRecord>& uc) { return uc ? uc->text() : "nothing located yet"; }

std::string addText(const std::vector<DesignPoint>& add) {
  std::string s;
  for (const auto& a : add) s += (s.empty() ? "" : ", ") + num(a.u, "%.4g") + " x" + std::to_string(a.seeds);
  return s;
}

// Realization ids a batch adds, in plan order, for the history.
std::vector<std::string> batchIds(const Plan& plan, const std::vector<DesignPoint>& before,
                                  const std::vector<DesignPoint>& add, const std::string& key) {
  std::vector<std::string> ids;
  for (const auto& r : plan.realizations) {
    double u = plan.points[r.point].values.at(key).get<double>();
    int first = 0;
    bool added = false;
    for (const auto& p : before)
      if (p.u == u) first = p.seeds;
    for (const auto& a : add)
      if (a.u == u && r.seed_index >= first && r.seed_index < first + a.seeds) added = true;
    if (added) ids.push_back(r.id);
  }
  return ids;
}

}  // namespace

std::string designHash(const StudySpec& spec) {
  json raw = spec.raw;
  raw.erase("description");
  raw.erase("$schema");
  if (raw.contains("design") && raw["design"].contains("adaptive"))
    for (const char* k : {"interval_width", "budget_core_hours", "max_batches"}) raw["design"]["adaptive"].erase(k);
  raw["scene"] = spec.scene_user;  // a scene file's content, not its name
  return hex16(fnv1a64("riser.design:" + raw.dump()));
}

namespace {

// Runs one batch's missing realizations (the local pool, or the MPI workers).
using BatchFn = std::function<void(const Plan&, const StudyDir&, const ensemble::PoolOptions&,
                                   const std::vector<DesignPoint>&)>;

int designLoop(const StudySpec& spec, const std::string& results, const ensemble::PoolOptions& pool,
               const BatchFn& runBatch) {
  const auto& d = spec.design;
  StudyDir dir(results, spec.name);
  fs::create_directories(dir.runs());
  DesignState state = loadState(spec, dir);
  auto say = [&](const std::string& s) {
    if (!pool.quiet) std::fprintf(stderr, "[%s] %s\n", spec.name.c_str(), s.c_str());
  };
  for (;;) {
    auto points = state.points();
    auto& batches = state.batches;
    if (!batches.empty() && !batches.back().after) {
      Batch& b = batches.back();
      Plan plan = ensemble::expandAt(spec, points);
      const std::string index = std::to_string(b.index);
      say("batch " + index + " (" + phaseName(b.phase) + "): " + addText(b.add));
      ensemble::PoolOptions p = pool;
      p.next.clear();
      p.quiet = true;  // the design prints its own lines; the pool's summary would repeat per batch
      runBatch(plan, dir, p, points);
      auto states = ensemble::scanAll(plan, dir);
      for (std::size_t i = 0; i < states.size(); ++i)
        if (states[i].status == Status::Missing || states[i].status == Status::Running) {
          say("batch " + index + " is not complete (" + plan.realizations[i].id + " " +
              ensemble::statusName(states[i].status) + "); run again to continue");
          return 1;
        }
      Analysed a = analyse(spec, plan, dir, states);
      b.after = resultOf(a);
      saveState(spec, dir, state);
      say("after batch " + index + ": " + num(a.core_hours) + " core-hours, " + rangeText(b.after->uc) +
          (b.after->width ? " (width " + num(*b.after->width) + ", target " + num(d.interval_width) + ")" : ""));
      continue;
    }
    // Decide the next batch from every result so far.
    Analysed a;
    if (!points.empty()) {
      Plan plan = ensemble::expandAt(spec, points);
      a = analyse(spec, plan, dir, ensemble::scanAll(plan, dir));
    }
    Decision dec = decide(d, spec.seed_count, a.outcomes, a.est ? &*a.est : nullptr, static_cast<int>(batches.size()));
    if (dec.stop) {
      const std::string reason = stopReasonName(*dec.stop);
      Stopped stopped{*dec.stop, dec.why, a.core_hours, batches.size(),
                      a.est ? std::optional<RangeRecord>(RangeRecord::of(*a.est)) : std::nullopt};
      bool again = state.stopped && *state.stopped == stopped;
      state.stopped = stopped;
      saveState(spec, dir, state);
      if (again) say("the design is finished (" + reason + ": " + dec.why + "); nothing to run");
      else say("design stopped after " + std::to_string(batches.size()) + " batches (" + reason + "): " + dec.why);
      if (!pool.quiet && !pool.next.empty()) std::fprintf(stderr, "%s\n", pool.next.c_str());
      return 0;
    }
    state.stopped.reset();
    auto after = accumulate(points, dec.add);
    Plan plan = ensemble::expandAt(spec, after);
    batches.push_back({static_cast<int>(batches.size()), dec.phase, dec.why, dec.add, dec.predicted_core_hours,
                       batchIds(plan, points, dec.add, d.velocity_key), std::nullopt});
    saveState(spec, dir, state);  // decided before anything runs: a crash now resumes this batch
  }
}

}  // namespace

int runDesign(const StudySpec& spec, const std::string& results, const ensemble::PoolOptions& pool, bool mpi) {
  if (mpi)
    return ensemble::runMpiSession(spec, results, [&](ensemble::BatchRunner& runner) {
      return designLoop(spec, results, pool, [&](const Plan& plan, const StudyDir& dir, const ensemble::PoolOptions& p,
                                                 const std::vector<DesignPoint>& points) {
        runner.run(plan, dir, p, points);
      });
    }, pool.threads);
  const std::string exe = ensemble::riserExecutable();
  return designLoop(spec, results, pool, [&](const Plan& plan, const StudyDir& dir, const ensemble::PoolOptions& p,
                                            const std::vector<DesignPoint>&) { ensemble::runLocal(plan, dir, p, exe); });
}

int designStatus(const StudySpec& spec, const std::string& results, bool as_json) {
  StudyDir dir(results, spec.name);
  DesignState state = loadState(spec, dir);
  if (as_json) {
    std::printf("%s\n", designStateJson(state).dump(1).c_str());
    return 0;
  }
  const auto& d = spec.design;
  const auto& batches = state.batches;
  double spent = 0;
  for (const auto& b : batches)
    if (b.after) spent = b.after->core_hours;
  std::printf("adaptive study %s in %s: %zu batch%s, %.3g of %.3g core-hours, target width %.3g m/s (%s)\n",
              spec.name.c_str(), dir.root.c_str(), batches.size(), batches.size() == 1 ? "" : "es", spent,
              d.budget_core_hours, d.interval_width, layout::toString(d.estimator).c_str());
  for (const auto& b : batches) {
    std::printf("  batch %2d %-8s %-40s %s\n", b.index, phaseName(b.phase), addText(b.add).c_str(),
                b.after ? (num(b.after->core_hours) + " core-h, " + rangeText(b.after->uc)).c_str()
                        : "decided, not finished");
  }
  if (state.stopped)
    std::printf("  stopped (%s): %s\n", stopReasonName(state.stopped->reason), state.stopped->why.c_str());
  else if (batches.empty())
    std::printf("  not started (`riser study run %s`)\n", spec.origin.c_str());
  else
    std::printf("  running or interrupted: `riser study run %s` continues it\n", spec.origin.c_str());
  return 0;
}

int designPlan(const StudySpec& spec, const std::string& results, bool as_json) {
  StudyDir dir(results, spec.name);
  auto points = loadState(spec, dir).points();
  if (points.empty()) {
    if (as_json) std::printf("{\"study\": \"%s\", \"realizations\": []}\n", spec.name.c_str());
    else
      std::printf("adaptive study %s: nothing decided yet; the first batch is %d velocities over [%g, %g] m/s x %d seeds\n",
                  spec.name.c_str(), spec.design.initial_velocities, spec.design.u_lo, spec.design.u_hi,
                  spec.seed_count);
    return 0;
  }
  Plan plan = ensemble::expandAt(spec, points);
  if (as_json) {
    const json j = layout::planJson(ensemble::studyIndex(plan, std::vector<RealizationState>(plan.realizations.size())));
    std::printf("%s\n", j.dump(1).c_str());
    return 0;
  }
  std::printf("adaptive study %s: %zu realizations decided so far at %zu velocities -> %s (later batches depend on "
              "their results)\n",
              spec.name.c_str(), plan.realizations.size(), plan.points.size(), dir.root.c_str());
  for (const auto& r : plan.realizations)
    std::printf("%-16s  %5d  %-19llu  %s/%s | %s\n", r.id.c_str(), r.seed_index, static_cast<unsigned long long>(r.seed),
                dir.root.c_str(), r.path().c_str(), ensemble::describeValues(plan.points[r.point].values).c_str());
  return 0;
}

}  // namespace riser::adaptive
