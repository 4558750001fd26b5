#include "adaptive/DesignState.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/util/Errors.hpp"
#include "ensemble/Results.hpp"

namespace riser::adaptive {

using nlohmann::json;

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

json optNum(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// Reads one design.json; every complaint names the file and the JSON path.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw SceneError(path_ + ": " + (where.empty() ? std::string("/") : where) + ": " + what +
                     "; move it aside to start the design afresh");
  }
  const json& member(const json& obj, const std::string& where, const char* key) const {
    if (!obj.is_object() || !obj.contains(key)) fail(where, std::string("missing '") + key + "'");
    return obj[key];
  }
  double number(const json& obj, const std::string& where, const char* key) const {
    const json& v = member(obj, where, key);
    if (!v.is_number()) fail(where + "/" + key, "expected a number");
    return v.get<double>();
  }
  std::optional<double> optNumber(const json& v, const std::string& where) const {
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) fail(where, "expected a number or null");
    return v.get<double>();
  }
  int integer(const json& obj, const std::string& where, const char* key) const {
    const json& v = member(obj, where, key);
    if (!v.is_number_integer()) fail(where + "/" + key, "expected an integer");
    return v.get<int>();
  }
  std::string text(const json& obj, const std::string& where, const char* key) const {
    const json& v = member(obj, where, key);
    if (!v.is_string()) fail(where + "/" + key, "expected a string");
    return v.get<std::string>();
  }

  std::optional<RangeRecord> range(const json& v, const std::string& where) const {
    if (v.is_null()) return std::nullopt;
    RangeRecord r;
    const std::string method = text(v, where, "method");
    const auto m = layout::estimatorFromName(method);
    if (!m) fail(where + "/method", "expected level, logistic or onset, got '" + method + "'");
    r.method = *m;
    const json& s = member(v, where, "supported");
    if (!s.is_boolean()) fail(where + "/supported", "expected true or false");
    r.supported = s.get<bool>();
    r.estimate = optNumber(member(v, where, "estimate"), where + "/estimate");
    r.breakpoint = optNumber(member(v, where, "breakpoint"), where + "/breakpoint");
    const json& rg = member(v, where, "range");
    if (!rg.is_null()) {
      if (!rg.is_array() || rg.size() != 2) fail(where + "/range", "expected [lo, hi] or null");
      r.located = true;
      r.lo = optNumber(rg[0], where + "/range/0");
      r.hi = optNumber(rg[1], where + "/range/1");
    }
    const std::string kind = text(v, where, "range_kind");
    const auto known = analysis::rangeKindFromString(kind);
    if (!known) fail(where + "/range_kind", "expected set, ci, bracket or none, got '" + kind + "'");
    r.kind = *known;
    return r;
  }

  DesignSettings settings(const json& v, const std::string& where) const {
    DesignSettings s;
    auto& d = s.design;
    d.enabled = true;
    d.target = text(v, where, "target");
    const std::string estimator = text(v, where, "estimator");
    const auto e = layout::estimatorFromName(estimator);
    if (!e || *e == layout::Estimator::Onset) fail(where + "/estimator", "expected level or logistic, got '" + estimator + "'");
    d.estimator = *e;
    d.velocity_key = text(v, where, "velocity_key");
    d.u_lo = number(v, where, "u_lo");
    d.u_hi = number(v, where, "u_hi");
    d.interval_width = number(v, where, "interval_width");
    d.budget_core_hours = number(v, where, "budget_core_hours");
    d.batch = integer(v, where, "batch");
    d.initial_velocities = integer(v, where, "initial_velocities");
    d.resolution = number(v, where, "resolution");
    d.max_batches = integer(v, where, "max_batches");
    s.seeds_per_velocity = integer(v, where, "seeds_per_velocity");
    return s;
  }

  Batch batch(const json& v, const std::string& where) const {
    Batch b;
    b.index = integer(v, where, "index");
    const std::string phase = text(v, where, "phase");
    auto p = parsePhase(phase);
    if (!p) fail(where + "/phase", "expected initial, explore, straddle or refine, got '" + phase + "'");
    b.phase = *p;
    b.why = text(v, where, "why");
    const json& add = member(v, where, "add");
    if (!add.is_array()) fail(where + "/add", "expected an array");
    for (std::size_t k = 0; k < add.size(); ++k) {
      const std::string w = where + "/add/" + std::to_string(k);
      b.add.push_back({number(add[k], w, "u"), integer(add[k], w, "seeds")});
    }
    b.predicted_core_hours = number(v, where, "predicted_core_hours");
    const json& ids = member(v, where, "realizations");
    if (!ids.is_array()) fail(where + "/realizations", "expected an array of ids");
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (!ids[k].is_string()) fail(where + "/realizations/" + std::to_string(k), "expected a realization id");
      b.realizations.push_back(ids[k].get<std::string>());
    }
    const std::string state = text(v, where, "state");
    if (state != "decided" && state != "done") fail(where + "/state", "expected decided or done, got '" + state + "'");
    if (state == "done") {
      const json& a = member(v, where, "after");
      const std::string w = where + "/after";
      BatchResult r;
      r.core_hours = number(a, w, "core_hours");
      r.developed = integer(a, w, "developed");
      r.undeveloped = integer(a, w, "undeveloped");
      r.failed = integer(a, w, "failed");
      r.uc = range(member(a, w, "uc"), w + "/uc");
      const json& dec = member(a, w, "decision");
      if (!dec.is_null() && !dec.is_string()) fail(w + "/decision", "expected a string or null");
      if (dec.is_string()) r.decision = dec.get<std::string>();
      r.width = optNumber(member(a, w, "width"), w + "/width");
      b.after = r;
    }
    return b;
  }

  Stopped stopped(const json& v, const std::string& where) const {
    Stopped s;
    const std::string reason = text(v, where, "reason");
    auto r = parseStopReason(reason);
    if (!r) fail(where + "/reason", "expected interval_width, budget, max_batches or exhausted, got '" + reason + "'");
    s.reason = *r;
    s.why = text(v, where, "why");
    s.core_hours = number(v, where, "core_hours");
    s.batches = static_cast<std::size_t>(integer(v, where, "batches"));
    s.uc = range(member(v, where, "uc"), where + "/uc");
    return s;
  }

 private:
  std::string path_;
};

json rangeJson(const std::optional<RangeRecord>& r) {
  if (!r) return nullptr;
  return {{"method", analysis::toString(r->method)},
          {"supported", r->supported},
          {"estimate", optNum(r->estimate)},
          {"breakpoint", optNum(r->breakpoint)},
          {"range", r->located ? json::array({optNum(r->lo), optNum(r->hi)}) : json(nullptr)},
          {"range_kind", analysis::toString(r->kind)}};
}

}  // namespace

RangeRecord RangeRecord::of(const analysis::CriticalVelocity& c) {
  RangeRecord r;
  r.method = c.method;
  r.supported = c.supported;
  r.estimate = c.estimate && std::isfinite(*c.estimate) ? c.estimate : std::nullopt;
  r.breakpoint = c.breakpoint && std::isfinite(*c.breakpoint) ? c.breakpoint : std::nullopt;
  if (auto rg = c.range()) {
    r.located = true;
    if (std::isfinite(rg->lo)) r.lo = rg->lo;
    if (std::isfinite(rg->hi)) r.hi = rg->hi;
  }
  r.kind = c.rangeKind();
  return r;
}

std::string RangeRecord::text() const {
  if (!supported || !located) return "nothing located yet";
  auto side = [](const std::optional<double>& v, const char* open) { return v ? num(*v) : std::string(open); };
  return std::string(method == layout::Estimator::Level ? "U_L " : "U_50 ") + (estimate ? num(*estimate) + " " : "") +
         (kind == analysis::RangeKind::Set ? "set " : "") + "[" + side(lo, "below") + ", " + side(hi, "above") + "] m/s" +
         (kind == analysis::RangeKind::Bracket ? " (bracket)" : "");
}

std::vector<ensemble::DesignPoint> DesignState::points() const {
  std::vector<ensemble::DesignPoint> pts;
  for (const auto& b : batches) pts = accumulate(pts, b.add);
  return pts;
}

json designStateJson(const DesignState& s) {
  json j = {{"format", kDesignFormat}, {"study", s.study}, {"design_hash", s.design_hash}};
  if (s.settings) {
    const auto& d = s.settings->design;
    j["settings"] = {{"target", d.target},           {"estimator", layout::toString(d.estimator)},
                     {"velocity_key", d.velocity_key}, {"u_lo", d.u_lo},
                     {"u_hi", d.u_hi},               {"interval_width", d.interval_width},
                     {"budget_core_hours", d.budget_core_hours}, {"batch", d.batch},
                     {"initial_velocities", d.initial_velocities}, {"resolution", d.step()},
                     {"max_batches", d.max_batches}, {"seeds_per_velocity", s.settings->seeds_per_velocity}};
  }
  json batches = json::array();
  for (const auto& b : s.batches) {
    json add = json::array();
    for (const auto& a : b.add) add.push_back({{"u", a.u}, {"seeds", a.seeds}});
    json e = {{"index", b.index},
              {"phase", phaseName(b.phase)},
              {"why", b.why},
              {"add", add},
              {"predicted_core_hours", b.predicted_core_hours},
              {"realizations", b.realizations},
              {"state", b.after ? "done" : "decided"}};
    if (b.after)
      e["after"] = {{"core_hours", b.after->core_hours},
                    {"developed", b.after->developed},
                    {"undeveloped", b.after->undeveloped},
                    {"failed", b.after->failed},
                    {"uc", rangeJson(b.after->uc)},
                    {"decision", b.after->decision ? json(*b.after->decision) : json(nullptr)},
                    {"width", optNum(b.after->width)}};
    batches.push_back(e);
  }
  j["batches"] = batches;
  j["stopped"] = s.stopped ? json{{"reason", stopReasonName(s.stopped->reason)},
                                  {"why", s.stopped->why},
                                  {"core_hours", s.stopped->core_hours},
                                  {"batches", s.stopped->batches},
                                  {"uc", rangeJson(s.stopped->uc)}}
                           : json(nullptr);
  return j;
}

DesignState readDesignState(const std::string& path) {
  json j = ensemble::readJsonOrNull(path);
  if (!j.is_object() || j.value("format", "") != kDesignFormat || !j.contains("batches") || !j["batches"].is_array())
    throw SceneError(path + ": not a design state of this program (expected an object with format \"" +
                     std::string(kDesignFormat) + "\" and batches); move it aside to start the design afresh");
  Reader in(path);
  DesignState s;
  s.study = in.text(j, "", "study");
  s.design_hash = in.text(j, "", "design_hash");
  if (j.contains("settings")) s.settings = in.settings(j["settings"], "/settings");
  for (std::size_t k = 0; k < j["batches"].size(); ++k) s.batches.push_back(in.batch(j["batches"][k], "/batches/" + std::to_string(k)));
  const json& st = in.member(j, "", "stopped");
  if (!st.is_null()) s.stopped = in.stopped(st, "/stopped");
  return s;
}

void writeDesignState(const std::string& path, const DesignState& state) {
  ensemble::writeJsonAtomic(path, designStateJson(state));
}

}  // namespace riser::adaptive
