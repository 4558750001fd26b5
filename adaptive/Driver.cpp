#include "adaptive/Driver.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>

#include "adaptive/Design.hpp"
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

constexpr const char* kFormat = "riser.design.v1";

std::string statePath(const StudyDir& dir) { return dir.root + "/design.json"; }

std::string num(double v, const char* f = "%.3g") {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

json freshState(const StudySpec& spec) {
  return {{"format", kFormat},   {"study", spec.name}, {"design_hash", designHash(spec)},
          {"batches", json::array()}, {"stopped", nullptr}};
}

// The state as the file says, checked against this spec; a fresh state when there is none.
json loadState(const StudySpec& spec, const StudyDir& dir) {
  const std::string path = statePath(dir);
  if (!fs::exists(path)) return freshState(spec);
  json j = ensemble::readJsonOrNull(path);
  if (!j.is_object() || j.value("format", "") != kFormat || !j.contains("batches") || !j["batches"].is_array())
    throw SceneError(path + ": not a design state of this program (expected an object with format \"" +
                     std::string(kFormat) + "\" and batches); move it aside to start the design afresh");
  if (j.value("design_hash", "") != designHash(spec))
    throw SceneError(path + ": written for another spec (design hash " + j.value("design_hash", "?") + ", " +
                     spec.origin + " has " + designHash(spec) +
                     "): its scene, seeds, range, batch, resolution or analysis changed. Use another --results, "
                     "or move the results aside; only interval_width, budget_core_hours and max_batches may change");
  return j;
}

// The design's settings as this spec has them (the stopping ones may change between runs).
json settingsJson(const StudySpec& spec) {
  const auto& d = spec.design;
  return {{"target", d.target},           {"estimator", ensemble::toString(d.estimator)},
          {"velocity_key", d.velocity_key}, {"u_lo", d.u_lo},
          {"u_hi", d.u_hi},               {"interval_width", d.interval_width},
          {"budget_core_hours", d.budget_core_hours}, {"batch", d.batch},
          {"initial_velocities", d.initial_velocities}, {"resolution", d.step()},
          {"max_batches", d.max_batches}, {"seeds_per_velocity", spec.seed_count}};
}

void saveState(const StudySpec& spec, const StudyDir& dir, json& j) {
  j["settings"] = settingsJson(spec);
  ensemble::writeJsonAtomic(statePath(dir), j);
}

std::vector<DesignPoint> pointsOf(const json& state) {
  std::vector<DesignPoint> pts;
  for (const auto& b : state["batches"]) {
    std::vector<DesignPoint> add;
    for (const auto& a : b["add"]) add.push_back({a.at("u").get<double>(), a.at("seeds").get<int>()});
    pts = accumulate(pts, add);
  }
  return pts;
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
  json index = ensemble::indexJson(plan, states);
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
          o.cause = inc.developed_reason;
          o.choking = inc.developed_reason.find("choking") != std::string::npos;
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
    a.est = r.groups[0].uc[spec.design.estimator == ensemble::ThresholdEstimand::Logistic ? analysis::kUcLogistic : analysis::kUcLevel];
  return a;
}

json afterJson(const Analysed& a) {
  const CriticalVelocity* e = a.est ? &*a.est : nullptr;
  double w = rangeWidth(e);
  return {{"core_hours", a.core_hours},
          {"developed", a.developed},
          {"undeveloped", a.undeveloped},
          {"failed", a.failed},
          {"uc", e ? e->brief() : json(nullptr)},
          {"decision", e ? json(e->decision) : json(nullptr)},
          {"width", std::isfinite(w) ? json(w) : json(nullptr)}};
}

std::string rangeText(const json& uc) {
  if (uc.is_null() || !uc.value("supported", false) || uc["range"].is_null()) return "nothing located yet";
  auto side = [](const json& v, const char* open) { return v.is_null() ? std::string(open) : num(v.get<double>()); };
  std::string est = uc["estimate"].is_null() ? "" : num(uc["estimate"].get<double>()) + " ";
  const std::string kind = uc.value("range_kind", "");
  return std::string(uc.value("method", "") == "level" ? "U_L " : "U_50 ") + est + (kind == "set" ? "set " : "") + "[" +
         side(uc["range"][0], "below") + ", " + side(uc["range"][1], "above") + "] m/s" +
         (kind == "bracket" ? " (bracket)" : "");
}

std::string addText(const json& add) {
  std::string s;
  for (const auto& a : add) s += (s.empty() ? "" : ", ") + num(a["u"].get<double>(), "%.4g") + " x" + a["seeds"].dump();
  return s;
}

// Realization ids a batch adds, in plan order, for the history.
json batchIds(const Plan& plan, const std::vector<DesignPoint>& before, const std::vector<DesignPoint>& add,
              const std::string& key) {
  json ids = json::array();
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
  json state = loadState(spec, dir);
  auto say = [&](const std::string& s) {
    if (!pool.quiet) std::fprintf(stderr, "[%s] %s\n", spec.name.c_str(), s.c_str());
  };
  for (;;) {
    auto points = pointsOf(state);
    json& batches = state["batches"];
    if (!batches.empty() && batches.back().value("state", "") != "done") {
      json& b = batches.back();
      Plan plan = ensemble::expandAt(spec, points);
      say("batch " + b["index"].dump() + " (" + b.value("phase", "") + "): " + addText(b["add"]));
      ensemble::PoolOptions p = pool;
      p.next.clear();
      p.quiet = true;  // the design prints its own lines; the pool's summary would repeat per batch
      runBatch(plan, dir, p, points);
      auto states = ensemble::scanAll(plan, dir);
      for (std::size_t i = 0; i < states.size(); ++i)
        if (states[i].status == Status::Missing || states[i].status == Status::Running) {
          say("batch " + b["index"].dump() + " is not complete (" + plan.realizations[i].id + " " +
              ensemble::statusName(states[i].status) + "); run again to continue");
          return 1;
        }
      Analysed a = analyse(spec, plan, dir, states);
      b["state"] = "done";
      b["after"] = afterJson(a);
      saveState(spec, dir, state);
      say("after batch " + b["index"].dump() + ": " + num(a.core_hours) + " core-hours, " + rangeText(b["after"]["uc"]) +
          (b["after"]["width"].is_null() ? "" : " (width " + num(b["after"]["width"].get<double>()) + ", target " +
                                                   num(d.interval_width) + ")"));
      continue;
    }
    // Decide the next batch from every result so far.
    Analysed a;
    if (!points.empty()) {
      Plan plan = ensemble::expandAt(spec, points);
      a = analyse(spec, plan, dir, ensemble::scanAll(plan, dir));
    }
    Decision dec = decide(d, spec.seed_count, a.outcomes, a.est ? &*a.est : nullptr, static_cast<int>(batches.size()));
    if (!dec.stop.empty()) {
      json stopped = {{"reason", dec.stop}, {"why", dec.why}, {"core_hours", a.core_hours},
                      {"batches", batches.size()}, {"uc", a.est ? a.est->brief() : json(nullptr)}};
      bool again = !state["stopped"].is_null() && state["stopped"] == stopped;
      state["stopped"] = stopped;
      saveState(spec, dir, state);
      if (again) say("the design is finished (" + dec.stop + ": " + dec.why + "); nothing to run");
      else say("design stopped after " + std::to_string(batches.size()) + " batches (" + dec.stop + "): " + dec.why);
      if (!pool.quiet && !pool.next.empty()) std::fprintf(stderr, "%s\n", pool.next.c_str());
      return 0;
    }
    state["stopped"] = nullptr;
    json add = json::array();
    for (const auto& p : dec.add) add.push_back({{"u", p.u}, {"seeds", p.seeds}});
    auto after = accumulate(points, dec.add);
    Plan plan = ensemble::expandAt(spec, after);
    batches.push_back({{"index", batches.size()},
                       {"phase", dec.phase},
                       {"why", dec.why},
                       {"add", add},
                       {"predicted_core_hours", dec.predicted_core_hours},
                       {"realizations", batchIds(plan, points, dec.add, d.velocity_key)},
                       {"state", "decided"}});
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
  json state = loadState(spec, dir);
  if (as_json) {
    std::printf("%s\n", state.dump(1).c_str());
    return 0;
  }
  const auto& d = spec.design;
  const auto& batches = state["batches"];
  double spent = 0;
  for (const auto& b : batches)
    if (b.contains("after")) spent = b["after"].value("core_hours", 0.0);
  std::printf("adaptive study %s in %s: %zu batch%s, %.3g of %.3g core-hours, target width %.3g m/s (%s)\n",
              spec.name.c_str(), dir.root.c_str(), batches.size(), batches.size() == 1 ? "" : "es", spent,
              d.budget_core_hours, d.interval_width, ensemble::toString(d.estimator));
  for (const auto& b : batches) {
    std::printf("  batch %2d %-8s %-40s %s\n", b["index"].get<int>(), b.value("phase", "").c_str(),
                addText(b["add"]).c_str(),
                b.contains("after") ? (num(b["after"].value("core_hours", 0.0)) + " core-h, " +
                                       rangeText(b["after"]["uc"])).c_str()
                                    : "decided, not finished");
  }
  if (!state["stopped"].is_null())
    std::printf("  stopped (%s): %s\n", state["stopped"].value("reason", "").c_str(),
                state["stopped"].value("why", "").c_str());
  else if (batches.empty())
    std::printf("  not started (`riser study run %s`)\n", spec.origin.c_str());
  else
    std::printf("  running or interrupted: `riser study run %s` continues it\n", spec.origin.c_str());
  return 0;
}

int designPlan(const StudySpec& spec, const std::string& results, bool as_json) {
  StudyDir dir(results, spec.name);
  json state = loadState(spec, dir);
  auto points = pointsOf(state);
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
    json j = ensemble::indexJson(plan, std::vector<RealizationState>(plan.realizations.size()));
    j.erase("counts");
    j.erase("updated");
    for (auto& r : j["realizations"]) r.erase("status");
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
