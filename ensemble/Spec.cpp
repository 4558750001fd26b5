#include "ensemble/Spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/scene/Scene.hpp"
#include "core/util/Errors.hpp"
#include "core/util/Hash.hpp"
#include "core/util/JsonText.hpp"
#include "core/util/TextFile.hpp"

namespace riser::ensemble {

using nlohmann::json;
using nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

// Spec messages show values up to 60 characters (scene messages: 40).
std::string dumpForMessage(const json& v) { return shortDump(v, 60); }

// JSON pointer component escaping (RFC 6901), for messages.
std::string esc(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

void collectLeaves(const json& node, const std::string& prefix, std::vector<std::string>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it.value().is_object()) collectLeaves(it.value(), key, out);
    else out.push_back(key);
  }
}

const json* defaultLeaf(const std::string& dotted) {
  const json& d = defaultSceneJson();
  json::json_pointer p(pointerOf(dotted));
  if (!d.contains(p)) return nullptr;
  const json& v = d.at(p);
  return v.is_object() ? nullptr : &v;
}

// What a value for this scene leaf must look like, as a phrase for messages ("a number").
std::string expectedOf(const json& leaf, bool plural) {
  if (leaf.is_boolean()) return plural ? "booleans" : "true or false";
  if (leaf.is_number_integer()) return plural ? "integers" : "an integer";
  if (leaf.is_number()) return plural ? "numbers" : "a number";
  if (leaf.is_string()) return plural ? "strings" : "a string";
  std::string elem = !leaf.empty() && leaf[0].is_number_integer() ? "integers" : "numbers";
  return plural ? "arrays of " + std::to_string(leaf.size()) + " " + elem
                : "an array of " + std::to_string(leaf.size()) + " " + elem;
}

// An integral number within long long's range (jsonInteger, the scene parser's own test), so
// canonical() can convert it.
bool integral(const json& v) {
  long long n = 0;
  return jsonInteger(v, n);
}

bool matchesLeaf(const json& leaf, const json& v) {
  if (leaf.is_boolean()) return v.is_boolean();
  if (leaf.is_number_integer()) return integral(v);
  if (leaf.is_number()) return v.is_number();
  if (leaf.is_string()) return v.is_string();
  if (leaf.is_array()) {
    if (!v.is_array() || v.size() != leaf.size()) return false;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!matchesLeaf(leaf[i], v[i])) return false;
    return true;
  }
  return false;
}

struct Ctx {
  std::string origin;
  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw SceneError(origin + ": " + (path.empty() ? "/" : path) + ": " + msg);
  }
};

// Checks that `key` names a scene leaf; the error names the spec path and the closest key.
const json& requireSceneKey(const Ctx& c, const std::string& path, const std::string& key) {
  if (const json* leaf = defaultLeaf(key)) return *leaf;
  const json& d = defaultSceneJson();
  json::json_pointer p(pointerOf(key));
  if (!key.empty() && d.contains(p))
    c.fail(path, "'" + key + "' is a group of scene keys, not a value; name one of its members (e.g. '" + key + "." +
                     d.at(p).begin().key() + "')");
  std::string hint = closestKey(key, sceneLeafKeys());
  c.fail(path, "'" + key + "' is not a scene key" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
}

json toJson(const ordered_json& o) { return json::parse(o.dump()); }

std::uint64_t readUnsigned(const Ctx& c, const std::string& path, const ordered_json& v, std::uint64_t lo,
                           std::uint64_t hi) {
  bool ok = v.is_number_unsigned() || (v.is_number_integer() && v.get<long long>() >= 0) ||
            (v.is_number_float() && v.get<double>() >= 0 && integral(toJson(v)) && v.get<double>() < 9.2e18);
  std::uint64_t x = 0;
  if (ok) x = v.is_number_float() ? static_cast<std::uint64_t>(v.get<double>()) : v.get<std::uint64_t>();
  if (!ok || x < lo || x > hi)
    c.fail(path, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                     dumpForMessage(toJson(v)));
  return x;
}

double readNumber(const Ctx& c, const std::string& path, const ordered_json& v, double lo, const std::string& desc) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo)
    c.fail(path, "expected " + desc + ", got " + dumpForMessage(toJson(v)));
  return v.get<double>();
}

void requireObject(const Ctx& c, const std::string& path, const ordered_json& v) {
  if (!v.is_object()) c.fail(path, "expected an object, got " + jsonTypeName(v));
}

void checkKeys(const Ctx& c, const std::string& path, const ordered_json& obj, const std::vector<std::string>& allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
    std::string hint = closestKey(it.key(), allowed), all;
    for (auto& k : allowed)
      if (k[0] != '$') all += (all.empty() ? "" : ", ") + k;
    c.fail(path + "/" + esc(it.key()), "unknown key" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
                                           "; allowed here: " + all);
  }
}

// Canonical form of a value for a leaf: what resolveScene would store (integers as integers,
// other numbers as doubles), so that 5 and 5.0 are one grid point.
json canonical(const json& leaf, const json& v) {
  if (leaf.is_number_integer()) {
    long long n = 0;
    jsonInteger(v, n);  // matchesLeaf has accepted v
    return json(n);
  }
  if (leaf.is_number_float()) return json(v.get<double>());
  if (leaf.is_array()) {
    json out = json::array();
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(canonical(leaf[i], v[i]));
    return out;
  }
  return v;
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

namespace {

// `design`: {"adaptive": {...}} (docs/ADAPTIVE.md). Checked at load like every key; the scenes at
// both ends of u_range are resolved by expand(), so an out-of-range velocity is found before a run.
void parseDesign(const Ctx& c, const ordered_json& doc, StudySpec& s) {
  const auto& d = doc["design"];
  requireObject(c, "/design", d);
  checkKeys(c, "/design", d, {"adaptive"});
  if (!d.contains("adaptive")) c.fail("/design/adaptive", "missing; expected the adaptive design's settings");
  const auto& a = d["adaptive"];
  const std::string P = "/design/adaptive";
  requireObject(c, P, a);
  checkKeys(c, P, a, {"target", "estimator", "u_range", "interval_width", "budget_core_hours", "batch",
                      "initial_velocities", "resolution", "max_batches"});
  AdaptiveDesign& x = s.design;
  x.enabled = true;
  if (a.contains("target")) {
    if (!a["target"].is_string() || a["target"].get<std::string>() != "critical_velocity")
      c.fail(P + "/target", "expected \"critical_velocity\", got " + dumpForMessage(toJson(a["target"])));
  }
  if (a.contains("estimator")) {
    const auto& e = a["estimator"];
    if (!e.is_string() || (e.get<std::string>() != "level" && e.get<std::string>() != "logistic"))
      c.fail(P + "/estimator", std::string("expected \"level\" (U_L) or \"logistic\" (U_50), got ") +
                                   dumpForMessage(toJson(e)) +
                                   (e == "onset" ? " (the onset breakpoint is descriptive: it has no interval to stop on)"
                                                 : ""));
    x.estimator = e.get<std::string>();
  }
  for (const char* k : {"u_range", "interval_width", "budget_core_hours"})
    if (!a.contains(k)) c.fail(P + "/" + k, "missing; expected " + std::string(k == std::string("u_range") ? "[U_lo, U_hi] in m/s" : "a number > 0"));
  const auto& r = a["u_range"];
  if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number() ||
      !std::isfinite(r[0].get<double>()) || !std::isfinite(r[1].get<double>()) || r[0].get<double>() <= 0 ||
      r[1].get<double>() <= r[0].get<double>())
    c.fail(P + "/u_range", "expected [U_lo, U_hi] with 0 < U_lo < U_hi [m/s], got " + dumpForMessage(toJson(r)));
  x.u_lo = r[0].get<double>();
  x.u_hi = r[1].get<double>();
  auto positive = [&](const char* k, double& out, const std::string& unit) {
    out = readNumber(c, P + "/" + k, a[k], 0.0, "a number > 0 " + unit);
    if (out <= 0) c.fail(P + "/" + k, "expected a number > 0 " + unit + ", got " + dumpForMessage(toJson(a[k])));
  };
  positive("interval_width", x.interval_width, "[m/s]");
  if (x.interval_width >= x.u_hi - x.u_lo)
    c.fail(P + "/interval_width", "expected less than the width of /design/adaptive/u_range (" +
                                      json(x.u_hi - x.u_lo).dump() + " m/s), got " + json(x.interval_width).dump());
  positive("budget_core_hours", x.budget_core_hours, "[core-hours]");
  if (a.contains("batch")) x.batch = static_cast<int>(readUnsigned(c, P + "/batch", a["batch"], 1, 10000));
  if (a.contains("initial_velocities"))
    x.initial_velocities = static_cast<int>(readUnsigned(c, P + "/initial_velocities", a["initial_velocities"], 3, 1000));
  if (a.contains("resolution")) {
    positive("resolution", x.resolution, "[m/s]");
    if (x.resolution > 0.5 * x.interval_width)
      c.fail(P + "/resolution", "expected at most half of /design/adaptive/interval_width (" +
                                    json(0.5 * x.interval_width).dump() + " m/s), got " + json(x.resolution).dump());
  }
  if (a.contains("max_batches")) x.max_batches = static_cast<int>(readUnsigned(c, P + "/max_batches", a["max_batches"], 1, 100000));
  if (doc.contains("grid") || doc.contains("points"))
    c.fail(doc.contains("grid") ? "/grid" : "/points",
           "not allowed with /design/adaptive: the design chooses the velocities (one design per spec; "
           "fixed keys go in /set)");
  if (s.analysis.contains("velocity_key")) {
    if (!s.analysis["velocity_key"].is_string()) c.fail("/analysis/velocity_key", "expected a scene key (a string)");
    x.velocity_key = s.analysis["velocity_key"].get<std::string>();
  }
  requireSceneKey(c, s.analysis.contains("velocity_key") ? "/analysis/velocity_key" : P, x.velocity_key);
  for (auto& [k, v] : s.set)
    if (k == x.velocity_key)
      c.fail("/set/" + esc(k), "the adaptive design chooses '" + k + "'; remove it from /set");
}

}  // namespace

StudySpec parseSpec(const ordered_json& doc, const std::string& origin, const std::string& base_dir) {
  Ctx c{origin};
  StudySpec s;
  s.origin = origin;
  s.base_dir = base_dir;
  s.raw = doc;
  if (!doc.is_object()) c.fail("", "expected a JSON object at the top level, got " + jsonTypeName(doc));
  checkKeys(c, "", doc, {"$schema", "name", "description", "scene", "set", "grid", "points", "rules", "seeds",
                         "developed", "analysis", "design"});

  // name: used as a directory name.
  if (!doc.contains("name")) c.fail("/name", "missing; expected the study name (letters, digits, '_', '-', '.')");
  const auto& name = doc["name"];
  bool nameOk = name.is_string() && !name.get<std::string>().empty() && name.get<std::string>()[0] != '.';
  if (nameOk)
    for (char ch : name.get<std::string>())
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.')) nameOk = false;
  if (!nameOk) c.fail("/name", "expected a non-empty string of letters, digits, '_', '-', '.', got " + dumpForMessage(toJson(name)));
  s.name = name.get<std::string>();

  // scene: built-in name, a path (relative to the spec's directory), or an inline document.
  if (!doc.contains("scene")) c.fail("/scene", "missing; expected a built-in scene name, a path or an inline scene object");
  const auto& sc = doc["scene"];
  if (sc.is_object()) {
    s.scene_user = toJson(sc);
    s.scene_origin = "inline";
  } else if (sc.is_string()) {
    std::string v = sc.get<std::string>();
    auto names = builtinSceneNames();
    if (std::find(names.begin(), names.end(), v) != names.end()) {
      s.scene_user = builtinScene(v);
      s.scene_origin = v;
    } else {
      fs::path p = v;
      if (p.is_relative()) p = fs::path(base_dir) / p;
      if (!fs::exists(p)) {
        std::string list;
        for (auto& n : names) list += (list.empty() ? "" : ", ") + n;
        c.fail("/scene", "'" + v + "' is neither a built-in scene (" + list + ") nor a file (looked for " + p.string() + ")");
      }
      try {
        s.scene_user = readJsonFile(p.string());
      } catch (const SceneError& e) {
        c.fail("/scene", e.what());
      }
      if (!s.scene_user.is_object()) c.fail("/scene", p.string() + ": expected a JSON object");
      s.scene_origin = p.string();
    }
  } else {
    c.fail("/scene", "expected a built-in scene name, a path or an inline scene object, got " + jsonTypeName(sc));
  }

  // set: dotted key -> value.
  if (doc.contains("set")) {
    const auto& set = doc["set"];
    requireObject(c, "/set", set);
    for (auto it = set.begin(); it != set.end(); ++it) {
      std::string path = "/set/" + esc(it.key());
      const json& leaf = requireSceneKey(c, path, it.key());
      json v = toJson(it.value());
      if (!matchesLeaf(leaf, v)) c.fail(path, "expected " + expectedOf(leaf, false) + ", got " + dumpForMessage(v));
      s.set.emplace_back(it.key(), canonical(leaf, v));
    }
  }

  // grid: cartesian product, keys in file order.
  std::set<std::string> gridKeys;
  if (doc.contains("grid")) {
    const auto& grid = doc["grid"];
    requireObject(c, "/grid", grid);
    for (auto it = grid.begin(); it != grid.end(); ++it) {
      std::string path = "/grid/" + esc(it.key());
      const json& leaf = requireSceneKey(c, path, it.key());
      if (!it.value().is_array() || it.value().empty())
        c.fail(path, "expected a non-empty array of " + expectedOf(leaf, true) + ", got " + dumpForMessage(toJson(it.value())));
      if (it.value().size() > kMaxPoints)  // before the duplicate check, which is quadratic
        c.fail(path, "expected at most " + std::to_string(kMaxPoints) + " values (points in one study), got " +
                         std::to_string(it.value().size()));
      std::vector<json> vals;
      for (std::size_t i = 0; i < it.value().size(); ++i) {
        json v = toJson(it.value()[i]);
        if (!matchesLeaf(leaf, v))
          c.fail(path + "/" + std::to_string(i), "expected " + expectedOf(leaf, false) + ", got " + dumpForMessage(v));
        v = canonical(leaf, v);
        if (std::find(vals.begin(), vals.end(), v) != vals.end())
          c.fail(path + "/" + std::to_string(i), "duplicate value " + v.dump());
        vals.push_back(v);
      }
      s.grid.emplace_back(it.key(), std::move(vals));
      gridKeys.insert(it.key());
    }
  }

  // points: an explicit list, combined with the grid as a product; every point names the same keys.
  if (doc.contains("points")) {
    const auto& pts = doc["points"];
    if (!pts.is_array() || pts.empty())
      c.fail("/points", "expected a non-empty array of objects (scene key -> value), got " + dumpForMessage(toJson(pts)));
    if (pts.size() > kMaxPoints)
      c.fail("/points", "expected at most " + std::to_string(kMaxPoints) + " points in one study, got " +
                            std::to_string(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) {
      std::string ppath = "/points/" + std::to_string(i);
      requireObject(c, ppath, pts[i]);
      if (pts[i].empty()) c.fail(ppath, "expected at least one scene key");
      std::vector<Assignment> point;
      std::vector<std::string> keys;
      for (auto it = pts[i].begin(); it != pts[i].end(); ++it) {
        std::string path = ppath + "/" + esc(it.key());
        const json& leaf = requireSceneKey(c, path, it.key());
        if (gridKeys.count(it.key())) c.fail(path, "'" + it.key() + "' is also a grid key; use one or the other");
        json v = toJson(it.value());
        if (!matchesLeaf(leaf, v)) c.fail(path, "expected " + expectedOf(leaf, false) + ", got " + dumpForMessage(v));
        point.emplace_back(it.key(), canonical(leaf, v));
        keys.push_back(it.key());
      }
      std::sort(keys.begin(), keys.end());
      if (i == 0) {
        s.point_keys = keys;
      } else if (keys != s.point_keys) {
        std::string want;
        for (auto& k : s.point_keys) want += (want.empty() ? "" : ", ") + k;
        c.fail(ppath, "expected the same keys as /points/0 (" + want + ")");
      }
      s.points.push_back(std::move(point));
    }
  }

  // rules: derived values.
  if (doc.contains("rules")) {
    const auto& rules = doc["rules"];
    requireObject(c, "/rules", rules);
    checkKeys(c, "/rules", rules, {"inlet_count"});
    if (rules.contains("inlet_count")) {
      const auto& r = rules["inlet_count"];
      if (r.is_string() && r.get<std::string>() == "paper") {
        s.inlet_rule = InletCountRule{};
      } else if (r.is_string() && r.get<std::string>() == "off") {
        s.inlet_rule.enabled = false;
      } else if (r.is_object()) {
        checkKeys(c, "/rules/inlet_count", r, {"threshold", "below", "from"});
        for (const char* k : {"threshold", "below", "from"})
          if (!r.contains(k)) c.fail(std::string("/rules/inlet_count/") + k, "missing");
        s.inlet_rule.threshold = readNumber(c, "/rules/inlet_count/threshold", r["threshold"], 0.0, "a number >= 0 [m/s]");
        s.inlet_rule.below = static_cast<int>(readUnsigned(c, "/rules/inlet_count/below", r["below"], 1, 10000000));
        s.inlet_rule.from = static_cast<int>(readUnsigned(c, "/rules/inlet_count/from", r["from"], 1, 10000000));
      } else {
        c.fail("/rules/inlet_count",
               "expected \"paper\", \"off\" or {\"threshold\": U, \"below\": n, \"from\": n}, got " + dumpForMessage(toJson(r)));
      }
    }
  }

  // seeds
  if (doc.contains("seeds")) {
    const auto& seeds = doc["seeds"];
    requireObject(c, "/seeds", seeds);
    checkKeys(c, "/seeds", seeds, {"count", "root"});
    if (!seeds.contains("count")) c.fail("/seeds/count", "missing; expected the number of seeds per grid point");
    s.seed_count = static_cast<int>(readUnsigned(c, "/seeds/count", seeds["count"], 1, 1000000));
    if (seeds.contains("root"))
      s.seed_root = readUnsigned(c, "/seeds/root", seeds["root"], 0, 0x7fffffffffffffffULL);
  }

  // developed region
  if (doc.contains("developed")) {
    const auto& dv = doc["developed"];
    requireObject(c, "/developed", dv);
    checkKeys(c, "/developed", dv, {"t_discard", "z_min", "z_max"});
    if (dv.contains("t_discard")) s.developed.t_discard = readNumber(c, "/developed/t_discard", dv["t_discard"], 0.0, "a number >= 0 [s]");
    if (dv.contains("z_min")) s.developed.z_min = readNumber(c, "/developed/z_min", dv["z_min"], 0.0, "a number >= 0 [m]");
    if (dv.contains("z_max")) {
      s.developed.z_max = readNumber(c, "/developed/z_max", dv["z_max"], 0.0, "a number > /developed/z_min [m]");
      if (s.developed.z_max <= s.developed.z_min)
        c.fail("/developed/z_max", "expected a number > /developed/z_min (" + std::to_string(s.developed.z_min) +
                                       "), got " + dumpForMessage(toJson(dv["z_max"])));
      s.developed_z_max_given = true;
    }
  }

  if (doc.contains("analysis")) {
    requireObject(c, "/analysis", doc["analysis"]);
    s.analysis = toJson(doc["analysis"]);
  }

  if (doc.contains("design")) parseDesign(c, doc, s);

  // Size of the plan, before anything is expanded or allocated: the product grid x points x
  // seeds is multiplied in that order and the factor that takes it past a bound is named.
  {
    auto times = [](std::uint64_t a, std::uint64_t b) {  // saturating
      return b != 0 && a > UINT64_MAX / b ? UINT64_MAX : a * b;
    };
    auto num = [](std::uint64_t n) { return n == UINT64_MAX ? std::string("more than 1.8e19") : std::to_string(n); };
    const std::string bounds = "expected at most " + std::to_string(kMaxPoints) + " points and " +
                               std::to_string(kMaxRealizations) +
                               " realizations in one study (docs/ENSEMBLE.md; split it into several studies)";
    std::uint64_t n = 1;
    std::string factors;
    for (auto& [k, v] : s.grid) {
      n = times(n, v.size());
      factors += (factors.empty() ? "" : " x ") + std::to_string(v.size());
    }
    if (n > kMaxPoints) c.fail("/grid", bounds + ", got " + factors + " grid values = " + num(n) + " points");
    if (!s.grid.empty()) factors += " grid values";
    if (!s.points.empty()) {
      n = times(n, s.points.size());
      factors += (factors.empty() ? "" : " x ") + std::to_string(s.points.size()) + " explicit points";
      if (n > kMaxPoints) c.fail("/points", bounds + ", got " + factors + " = " + num(n) + " points");
    }
    std::uint64_t total = times(n, static_cast<std::uint64_t>(s.seed_count));
    if (total > kMaxRealizations)
      c.fail("/seeds/count", bounds + ", got " + num(n) + " points x " + std::to_string(s.seed_count) + " seeds = " +
                                 num(total) + " realizations");
  }
  return s;
}

StudySpec loadSpec(const std::string& path) {
  // A regular file of at most 16 MiB: /dev/zero, a FIFO or a huge file is refused (exit 2).
  std::string text = readTextFile(path, "study spec");
  ordered_json doc;
  try {
    doc = ordered_json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    auto p = what.find("parse error");
    throw SceneError(path + ": malformed JSON: " + (p == std::string::npos ? what : what.substr(p)));
  } catch (const nlohmann::json::out_of_range& e) {  // a number literal beyond double range, e.g. 1e999
    std::string what = e.what();
    auto p = what.find("number overflow");
    throw SceneError(path + ": malformed JSON: " + (p == std::string::npos ? what : what.substr(p)) +
                     "; expected a finite number");
  }
  fs::path dir = fs::path(path).parent_path();
  return parseSpec(doc, path, dir.empty() ? "." : dir.string());
}

namespace {

// Maps a parseScene message ("scene: /a/b: expected ...") to the spec path that set /a/b.
[[noreturn]] void rethrowForPoint(const StudySpec& s, const SceneError& e, const std::vector<Assignment>& assigned,
                                  const std::vector<std::string>& assigned_paths, const json& values) {
  std::string msg = e.what();
  std::string ptr;
  if (msg.rfind("scene: /", 0) == 0) {
    auto end = msg.find(": ", 7);
    if (end != std::string::npos) ptr = msg.substr(7, end - 7), msg = msg.substr(end + 2);
  }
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
          paths.push_back("/points/" + std::to_string(e) + "/" + esc(k));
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
