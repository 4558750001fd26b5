//! A spec's expansion into points and realizations (the spec is read by SpecParse.cpp and
//! SpecAdaptive.cpp), and the derivation of ids and seeds (docs/DETERMINISM.md).
#include "ensemble/Spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>

#include "core/scene/Scene.hpp"
#include "core/util/Errors.hpp"
#include "core/util/Hash.hpp"
#include "ensemble/SpecCheck.hpp"

namespace riser::ensemble {

using nlohmann::json;
using speccheck::esc;

namespace {

void collectLeaves(const json& node, const std::string& prefix, std::vector<std::string>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it.value().is_object()) collectLeaves(it.value(), key, out);
    else out.push_back(key);
  }
}

void assign(json& user, const std::string& dotted, const json& value) {
  json::json_pointer p(pointerOf(dotted));
  user[p] = value;  // creates the intermediate objects
}

}  // namespace

std::string pointerOf(const std::string& dotted) {
  std::string p;
  std::stringstream ss(dotted);
  std::string part;
  while (std::getline(ss, part, '.')) {
    p.push_back('/');
    p += esc(part);
  }
  return p;
}

const std::vector<std::string>& sceneLeafKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    collectLeaves(defaultSceneJson(), "", k);
    return k;
  }();
  return keys;
}

std::string describeValues(const json& values) {
  std::string s;
  for (auto it = values.begin(); it != values.end(); ++it) s += (s.empty() ? "" : ", ") + it.key() + "=" + it.value().dump();
  return s.empty() ? "(base scene)" : s;
}

std::string pointId(const json& values) { return hex16(fnv1a64("riser.point:" + values.dump())); }

std::uint64_t realizationSeed(std::uint64_t root, const std::string& point_id, int seed_index) {
  return hashCombine(root, fnv1a64(point_id) + static_cast<std::uint64_t>(seed_index)) & 0x7fffffffffffffffULL;
}

std::string realizationId(const std::string& scene_hash, std::uint64_t seed) {
  return hex16(hashCombine(fnv1a64(scene_hash), seed));
}

const Realization* Plan::find(const std::string& id) const {
  for (auto& r : realizations)
    if (r.id == id) return &r;
  return nullptr;
}

Extension Plan::extension(const Point& p) const {
  Extension e;
  e.t_end = p.scene.at("run").at("t_end").get<double>();
  e.t_discard = developed.t_discard;
  e.cap = developed.extend_to >= 0 ? developed.extend_to : kDefaultExtendFactor * e.t_end;
  e.step = developed.extend_step > 0 ? developed.extend_step : e.t_end - e.t_discard;
  return e;
}

namespace {
// Continuation ends and window starts on the nanosecond, so 0.2 + 0.1 is written 0.3.
double toNanosecond(double t) { return std::round(t * 1e9) / 1e9; }
}  // namespace

double Extension::next(double t) const {
  const double k = std::floor((t - t_end) / step + 0.5) + 1;
  const double to = toNanosecond(t_end + k * step);
  return to < cap - 1e-9 ? to : cap;
}

double Extension::windowStart(double t_run_end) const { return toNanosecond(t_discard + (t_run_end - t_end)); }

json Extension::toJson() const {
  return {{"t_end", t_end}, {"extend_to", cap}, {"extend_step", step}, {"t_discard", t_discard}};
}

Extension Extension::fromJson(const json& j, const std::string& origin) {
  Extension e;
  auto num = [&](const char* key) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number())
      throw SceneError(origin + ": /" + key + ": expected a number [s]");
    return j[key].get<double>();
  };
  e.t_end = num("t_end");
  e.cap = num("extend_to");
  e.step = num("extend_step");
  e.t_discard = num("t_discard");
  if (!(e.t_end > 0) || e.cap < e.t_end || !(e.step > 0) || !(e.t_discard >= 0) || e.t_discard >= e.t_end)
    throw SceneError(origin + ": expected 0 <= t_discard < t_end <= extend_to and extend_step > 0, got " + j.dump());
  return e;
}

namespace {

// Maps a parseScene message ("scene: /a/b: expected ...") to the spec path that set /a/b.
[[noreturn]] void rethrowForPoint(const StudySpec& s, const SceneError& e, const std::vector<Assignment>& assigned,
                                  const std::vector<std::string>& assigned_paths, const json& values) {
  const std::string& ptr = e.pointer();
  const std::string msg = e.detail();
  for (std::size_t i = assigned.size(); i-- > 0;)  // the last assignment of a key wins
    if (!ptr.empty() && pointerOf(assigned[i].first) == ptr)
      throw SceneError(s.origin + ": " + assigned_paths[i] + ": " + msg + " (scene " + ptr + "; point " +
                       describeValues(values) + ")");
  throw SceneError(s.origin + ": point " + describeValues(values) + ": " + (ptr.empty() ? "" : ptr + ": ") + msg);
}

}  // namespace

Plan expand(const StudySpec& s) {
  // An adaptive spec's velocities come from its design; expanding it checks both ends of u_range.
  if (s.design.enabled) return expandAt(s, {{s.design.u_lo, s.seed_count}, {s.design.u_hi, s.seed_count}});
  Plan plan;
  plan.spec = s;
  for (auto& [k, v] : s.grid) plan.grid_keys.push_back(k);
  for (auto& k : s.point_keys) plan.grid_keys.push_back(k);

  // The base scene must resolve on its own (so errors in it are named as such).
  json base;
  try {
    base = resolveScene(s.scene_user, s.scene_origin);
  } catch (const SceneError& e) {
    throw SceneError(s.origin + ": /scene: " + e.what());
  }

  bool rule_applies = s.inlet_rule.enabled && base.at("kind") == "riser" &&
                      !s.scene_user.contains(json::json_pointer("/inlet/particles_per_step"));
  for (auto& [k, v] : s.set) rule_applies = rule_applies && k != "inlet.particles_per_step";
  for (auto& k : plan.grid_keys) rule_applies = rule_applies && k != "inlet.particles_per_step";

  // Cartesian product (first grid key outermost), times the explicit points.
  std::vector<std::size_t> idx(s.grid.size(), 0);
  std::size_t n_explicit = s.points.empty() ? 1 : s.points.size();
  std::set<std::string> seen;
  for (bool more = true; more;) {
    for (std::size_t e = 0; e < n_explicit; ++e) {
      std::vector<Assignment> assigned = s.set;
      std::vector<std::string> paths;
      for (auto& [k, v] : s.set) paths.push_back("/set/" + esc(k));
      for (std::size_t g = 0; g < s.grid.size(); ++g) {
        assigned.emplace_back(s.grid[g].first, s.grid[g].second[idx[g]]);
        paths.push_back("/grid/" + esc(s.grid[g].first) + "/" + std::to_string(idx[g]));
      }
      if (!s.points.empty())
        for (auto& [k, v] : s.points[e]) {
          assigned.emplace_back(k, v);
          paths.push_back(s.uncertain.enabled ? "/uncertain/inputs/" + esc(k) + " (input sample " + std::to_string(e) + ")"
                                              : "/points/" + std::to_string(e) + "/" + esc(k));
        }
      json user = s.scene_user;
      for (auto& [k, v] : assigned) assign(user, k, v);

      Point pt;
      pt.values = json::object();
      pt.derived = json::object();
      json resolved;
      try {
        resolved = resolveScene(user, s.origin);
        for (auto& k : plan.grid_keys) pt.values[k] = resolved.at(json::json_pointer(pointerOf(k)));
        if (rule_applies) {
          double u = resolved.at("gas").at("superficial_velocity").get<double>();
          int n_in = u < s.inlet_rule.threshold ? s.inlet_rule.below : s.inlet_rule.from;
          resolved["inlet"]["particles_per_step"] = n_in;
          pt.derived["inlet.particles_per_step"] = n_in;
        }
        parseScene(resolved);
      } catch (const SceneError& e) {
        rethrowForPoint(s, e, assigned, paths, pt.values);
      }
      pt.scene = resolved;
      if (e < s.point_samples.size()) pt.sample = s.point_samples[e];
      pt.scene_hash = sceneHash(resolved);
      pt.point_id = pointId(pt.values);
      if (!seen.insert(pt.point_id).second)
        throw SceneError(s.origin + ": point " + describeValues(pt.values) + " appears twice");
      plan.points.push_back(std::move(pt));
    }
    // next grid index (last key fastest)
    more = false;
    for (std::size_t g = s.grid.size(); g-- > 0;) {
      if (++idx[g] < s.grid[g].second.size()) {
        more = true;
        break;
      }
      idx[g] = 0;
    }
  }

  // Developed region: must lie inside every point's run and channel.
  plan.developed = s.developed;
  double min_height = HUGE_VAL;
  for (auto& p : plan.points) {
    double t_end = p.scene["run"]["t_end"].get<double>();
    double h = p.scene["geometry"]["height"].get<double>();
    min_height = std::min(min_height, h);
    if (s.developed.t_discard >= t_end)
      throw SceneError(s.origin + ": /developed/t_discard: expected less than run.t_end (" + json(t_end).dump() +
                       " s at point " + describeValues(p.values) + "), got " + json(s.developed.t_discard).dump());
    if (s.developed.extend_to >= 0 && s.developed.extend_to < t_end)
      throw SceneError(s.origin + ": /developed/extend_to: expected at least run.t_end (" + json(t_end).dump() +
                       " s at point " + describeValues(p.values) + "), got " + json(s.developed.extend_to).dump());
    if (s.developed_z_max_given && s.developed.z_max > h)
      throw SceneError(s.origin + ": /developed/z_max: expected at most geometry.height (" + json(h).dump() +
                       " m at point " + describeValues(p.values) + "), got " + json(s.developed.z_max).dump());
    if (s.developed.z_min >= h)
      throw SceneError(s.origin + ": /developed/z_min: expected less than geometry.height (" + json(h).dump() +
                       " m), got " + json(s.developed.z_min).dump());
  }
  if (!s.developed_z_max_given) plan.developed.z_max = min_height;

  for (std::size_t p = 0; p < plan.points.size(); ++p)
    for (int k = 0; k < s.seed_count; ++k) {
      Realization r;
      r.point = p;
      r.seed_index = k;
      r.seed = realizationSeed(s.seed_root, plan.points[p].point_id, k);
      r.id = realizationId(plan.points[p].scene_hash, r.seed);
      plan.realizations.push_back(r);
    }
  return plan;
}

Plan expandAt(const StudySpec& spec, const std::vector<DesignPoint>& at) {
  StudySpec g = spec;
  g.design.enabled = false;
  std::vector<json> us;
  int seeds = 1;
  for (auto& p : at) {
    us.emplace_back(p.u);
    seeds = std::max(seeds, p.seeds);
  }
  g.grid = {{spec.design.velocity_key, us}};
  g.seed_count = seeds;
  Plan plan;
  try {
    plan = expand(g);
  } catch (const SceneError& e) {
    // expand() names the grid entry; an adaptive spec has none: name the design's range instead.
    std::string msg = e.what();
    const std::string grid = "/grid/" + esc(spec.design.velocity_key) + "/";
    auto p = msg.find(grid);
    if (p != std::string::npos) {
      auto end = msg.find(':', p);
      msg.replace(p, end - p, "/design/adaptive/u_range (a velocity the design may choose)");
    }
    throw SceneError(msg);
  }
  plan.spec = spec;
  std::vector<Realization> kept;
  for (auto& r : plan.realizations)
    if (r.seed_index < at[r.point].seeds) kept.push_back(r);
  plan.realizations = std::move(kept);
  return plan;
}

}  // namespace riser::ensemble
