//! parseSpec and loadSpec: the spec document, one function per top-level key, each checking its
//! own value; parseSpec only dispatches, in a fixed order, so that of several errors the same one
//! is always reported first.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/scene/Scene.hpp"
#include "core/util/JsonText.hpp"
#include "core/util/TextFile.hpp"
#include "ensemble/SpecCheck.hpp"

namespace riser::ensemble {

using namespace speccheck;
namespace fs = std::filesystem;

namespace {

// name: used as a directory name.
std::string parseName(const Ctx& c, const ordered_json& name) {
  if (auto problem = studyNameProblem(toJson(name))) c.fail("/name", *problem);
  return name.get<std::string>();
}

// scene: built-in name, a path (relative to the spec's directory), or an inline document.
void parseBaseScene(const Ctx& c, const ordered_json& sc, const std::string& base_dir, StudySpec& s) {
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
}

// set: dotted key -> value.
void parseSet(const Ctx& c, const ordered_json& set, StudySpec& s) {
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
void parseGrid(const Ctx& c, const ordered_json& grid, StudySpec& s) {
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
  }
}

bool isGridKey(const StudySpec& s, const std::string& key) {
  return std::any_of(s.grid.begin(), s.grid.end(), [&](const auto& kv) { return kv.first == key; });
}

// points: an explicit list, combined with the grid as a product; every point names the same keys.
void parsePoints(const Ctx& c, const ordered_json& pts, StudySpec& s) {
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
      if (isGridKey(s, it.key())) c.fail(path, "'" + it.key() + "' is also a grid key; use one or the other");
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
void parseRules(const Ctx& c, const ordered_json& rules, StudySpec& s) {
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

void parseSeeds(const Ctx& c, const ordered_json& seeds, StudySpec& s) {
  requireObject(c, "/seeds", seeds);
  checkKeys(c, "/seeds", seeds, {"count", "root"});
  if (!seeds.contains("count")) c.fail("/seeds/count", "missing; expected the number of seeds per grid point");
  s.seed_count = static_cast<int>(readUnsigned(c, "/seeds/count", seeds["count"], 1, 1000000));
  if (seeds.contains("root"))
    s.seed_root = readUnsigned(c, "/seeds/root", seeds["root"], 0, 0x7fffffffffffffffULL);
}

// developed region
void parseDeveloped(const Ctx& c, const ordered_json& dv, StudySpec& s) {
  requireObject(c, "/developed", dv);
  checkKeys(c, "/developed", dv, {"t_discard", "z_min", "z_max", "extend_to", "extend_step"});
  if (dv.contains("t_discard")) s.developed.t_discard = readNumber(c, "/developed/t_discard", dv["t_discard"], 0.0, "a number >= 0 [s]");
  if (dv.contains("z_min")) s.developed.z_min = readNumber(c, "/developed/z_min", dv["z_min"], 0.0, "a number >= 0 [m]");
  if (dv.contains("z_max")) {
    s.developed.z_max = readNumber(c, "/developed/z_max", dv["z_max"], 0.0, "a number > /developed/z_min [m]");
    if (s.developed.z_max <= s.developed.z_min)
      c.fail("/developed/z_max", "expected a number > /developed/z_min (" + std::to_string(s.developed.z_min) +
                                     "), got " + dumpForMessage(toJson(dv["z_max"])));
    s.developed_z_max_given = true;
  }
  if (dv.contains("extend_to"))
    s.developed.extend_to = readNumber(c, "/developed/extend_to", dv["extend_to"], 0.0, "a number >= run.t_end [s]");
  if (dv.contains("extend_step")) {
    s.developed.extend_step = readNumber(c, "/developed/extend_step", dv["extend_step"], 0.0, "a number > 0 [s]");
    if (!(s.developed.extend_step > 0))
      c.fail("/developed/extend_step", "expected a number > 0 [s], got " + dumpForMessage(toJson(dv["extend_step"])));
  }
}

// analysis: passed through to index.json; the analysis checks its keys.
json parseAnalysis(const Ctx& c, const ordered_json& analysis) {
  requireObject(c, "/analysis", analysis);
  return toJson(analysis);
}

// Size of the plan, before anything is expanded or allocated: the product grid x points x
// seeds is multiplied in that order and the factor that takes it past a bound is named.
void checkPlanSize(const Ctx& c, const StudySpec& s) {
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
    factors += (factors.empty() ? "" : " x ") + std::to_string(s.points.size()) +
               (s.uncertain.enabled ? " input samples" : " explicit points");
    if (n > kMaxPoints)
      c.fail(s.uncertain.enabled ? "/uncertain/samples" : "/points", bounds + ", got " + factors + " = " + num(n) + " points");
  }
  std::uint64_t total = times(n, static_cast<std::uint64_t>(s.seed_count));
  if (total > kMaxRealizations)
    c.fail("/seeds/count", bounds + ", got " + num(n) + " points x " + std::to_string(s.seed_count) + " seeds = " +
                               num(total) + " realizations");
}

}  // namespace

std::optional<std::string> studyNameProblem(const json& name) {
  bool ok = name.is_string() && !name.get<std::string>().empty() && name.get<std::string>()[0] != '.';
  if (ok)
    for (char ch : name.get<std::string>())
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.')) ok = false;
  if (ok) return std::nullopt;
  return "expected a non-empty string of letters, digits, '_', '-', '.', got " + dumpForMessage(name);
}

StudySpec parseSpec(const ordered_json& doc, const std::string& origin, const std::string& base_dir) {
  Ctx c{origin};
  StudySpec s;
  s.origin = origin;
  s.base_dir = base_dir;
  s.raw = doc;
  if (!doc.is_object()) c.fail("", "expected a JSON object at the top level, got " + jsonTypeName(doc));
  checkKeys(c, "", doc, {"$schema", "name", "description", "scene", "set", "grid", "points", "rules", "seeds",
                         "developed", "analysis", "design", "uncertain"});
  if (!doc.contains("name")) c.fail("/name", "missing; expected the study name (letters, digits, '_', '-', '.')");
  s.name = parseName(c, doc["name"]);
  if (!doc.contains("scene")) c.fail("/scene", "missing; expected a built-in scene name, a path or an inline scene object");
  parseBaseScene(c, doc["scene"], base_dir, s);
  if (doc.contains("set")) parseSet(c, doc["set"], s);
  if (doc.contains("grid")) parseGrid(c, doc["grid"], s);
  if (doc.contains("points")) parsePoints(c, doc["points"], s);
  if (doc.contains("rules")) parseRules(c, doc["rules"], s);
  if (doc.contains("seeds")) parseSeeds(c, doc["seeds"], s);
  if (doc.contains("developed")) parseDeveloped(c, doc["developed"], s);
  if (doc.contains("analysis")) s.analysis = parseAnalysis(c, doc["analysis"]);
  // After /set and /analysis, which the design checks against; a design chooses the velocities,
  // so a /grid or /points beside it is refused (named: the grid if both are given).
  if (doc.contains("design"))
    parseDesign(c, doc["design"], doc.contains("grid") ? "/grid" : doc.contains("points") ? "/points" : "", s);
  // After /grid, /set, /seeds and /design, which it is checked against.
  if (doc.contains("uncertain")) {
    parseUncertain(c, doc["uncertain"], s);
    drawUncertainSamples(s);
  }
  checkPlanSize(c, s);
  return s;
}

StudySpec loadSpec(const std::string& path) {
  // A regular file of at most 16 MiB: /dev/zero, a FIFO or a huge file is refused (exit 2).
  std::string text = readTextFile(path, "study spec");
  // Malformed text, an out-of-range number and a key given twice are refused naming the file (exit 2).
  ordered_json doc = parseUserJson<ordered_json>(text, path);
  fs::path dir = fs::path(path).parent_path();
  return parseSpec(doc, path, dir.empty() ? "." : dir.string());
}

}  // namespace riser::ensemble
