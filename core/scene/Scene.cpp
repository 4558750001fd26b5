#include "core/scene/Scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "core/util/Errors.hpp"
#include "core/util/JsonText.hpp"
#include "core/util/TextFile.hpp"

namespace riser {

using nlohmann::json;

double ParticleParams::volume() const { return std::numbers::pi * diameter * diameter * diameter / 6.0; }
double ParticleParams::mass() const { return density * volume(); }
double ParticleParams::inertia() const { return mass() * diameter * diameter / 10.0; }

double Scene::alpha() const {
  switch (kind) {
    case SceneKind::Riser:  // Eq. 16: Q_p = alpha m N_IN / (W dt)
      return inlet.solids_mass_flux * geometry.width * numerics.dt /
             (particles.mass() * inlet.particles_per_step);
    case SceneKind::Box:  // phi = alpha N V_p / (W L)
      return box.solid_fraction * geometry.width * geometry.height / (particles.volume() * box.particles);
    case SceneKind::Particle:
      return 1.0;
  }
  return 1.0;
}

long long Scene::stepCount() const {
  // Round to the nearest step so that t_end = k dt reaches exactly k steps despite round-off.
  return static_cast<long long>(std::llround(run.t_end / numerics.dt));
}

std::vector<std::string> builtinSceneNames() { return {"paper", "box", "particle"}; }

json builtinScene(const std::string& name) {
  if (name == "paper") return json::object();  // the defaults are the paper's riser
  if (name == "box")
    return json::parse(R"({"kind": "box", "geometry": {"width": 0.1, "height": 0.1, "cells": [1, 1]},
      "gas": {"model": "off"}, "physics": {"gravity": [0.0, 0.0]},
      "numerics": {"dt": 0.001}, "run": {"t_end": 0.5},
      "output": {"series_interval": 0.005, "field_interval": 0.0}})");
  if (name == "particle")
    return json::parse(R"({"kind": "particle", "gas": {"model": "off"},
      "physics": {"collisions": false}, "numerics": {"dt": 0.0005}, "run": {"t_end": 2.0},
      "output": {"series_interval": 0.0005, "field_interval": 0.0}})");
  std::string list;
  for (auto& n : builtinSceneNames()) list += (list.empty() ? "" : ", ") + n;
  throw SceneError("unknown built-in scene '" + name + "'; valid scenes: " + list);
}

static size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closestKey(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  size_t bestD = std::max<size_t>(3, key.size() / 3) + 1;
  for (auto& c : candidates) {
    size_t d = editDistance(key, c);
    if (d < bestD) bestD = d, best = c;
  }
  return best;
}


// Merge `user` onto `base` (a copy of the defaults), where the defaults define allowed keys.
static void mergeChecked(json& base, const json& user, const std::string& pointer, const std::string& origin) {
  if (!user.is_object())
    throw SceneError(origin, pointer.empty() ? "/" : pointer, "expected an object, got " +
                     jsonTypeName(user));
  for (auto it = user.begin(); it != user.end(); ++it) {
    std::string path = pointer + "/" + it.key();
    if (!base.contains(it.key())) {
      std::vector<std::string> keys;
      for (auto b = base.begin(); b != base.end(); ++b) keys.push_back(b.key());
      std::string hint = closestKey(it.key(), keys);
      std::string all;
      for (auto& k : keys) all += (all.empty() ? "" : ", ") + k;
      throw SceneError(origin, path, "unknown key" +
                       (hint.empty() ? "" : " (did you mean '" + hint + "'?)") + "; allowed here: " + all);
    }
    json& slot = base[it.key()];
    const json& val = it.value();
    if (slot.is_object()) {
      mergeChecked(slot, val, path, origin);
    } else if (slot.is_array()) {
      if (!val.is_array() || val.size() != slot.size())
        throw SceneError(origin, path, "expected an array of " + std::to_string(slot.size()) +
                         " " + (slot[0].is_number_integer() ? "integers" : "numbers") + ", got " + shortDump(val));
      for (size_t i = 0; i < val.size(); ++i) {
        bool wantInt = slot[i].is_number_integer();
        long long n = 0;
        bool ok = wantInt ? jsonInteger(val[i], n) : val[i].is_number();
        if (!ok)
          throw SceneError(origin, path + "/" + std::to_string(i), std::string("expected ") +
                           (wantInt ? "an integer" : "a number") + ", got " + shortDump(val[i]));
        slot[i] = wantInt ? json(n) : json(val[i].get<double>());
      }
    } else if (slot.is_boolean()) {
      if (!val.is_boolean()) throw SceneError(origin, path, "expected true or false, got " + shortDump(val));
      slot = val;
    } else if (slot.is_number_integer()) {
      long long n = 0;
      if (!jsonInteger(val, n)) throw SceneError(origin, path, "expected an integer, got " + shortDump(val));
      slot = n;
    } else if (slot.is_number()) {
      if (!val.is_number()) throw SceneError(origin, path, "expected a number, got " + shortDump(val));
      slot = val.get<double>();
    } else if (slot.is_string()) {
      if (!val.is_string()) throw SceneError(origin, path, "expected a string, got " + shortDump(val));
      slot = val;
    }
  }
}

json resolveScene(const json& user, const std::string& origin) {
  json base = defaultSceneJson();
  mergeChecked(base, user, "", origin);
  return base;
}

void applyOverride(json& doc, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set " + assignment + ": expected key.path=value");
  std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  json value;
  try {
    value = json::parse(text);
  } catch (const json::exception&) {
    value = text;  // a bare word such as ntc is a string
  }
  json* node = &doc;
  std::string pointer;
  std::stringstream ss(key);
  std::string part;
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].empty()) throw SceneError("--set " + assignment + ": empty component in key '" + key + "'");
    pointer += "/" + parts[i];
    if (node->is_null()) *node = json::object();
    if (!node->is_object()) throw SceneError("--set " + assignment + ": " + pointer + " is not an object");
    if (i + 1 == parts.size())
      (*node)[parts[i]] = value;
    else
      node = &(*node)[parts[i]];
  }
}

namespace {

// The string choices of every enumerated scene key, each with its JSON pointer. visitSceneFields
// names each once: the parser reads them (Reader::choice), the writer writes them, and
// sceneChoices() collects them from the same walk for the JSON Schema, so there is no second list.
template <class E, std::size_t N>
struct EnumKey {
  const char* pointer;
  std::array<std::pair<const char*, E>, N> names;
};
constexpr EnumKey<SceneKind, 3> kKindKey{
    "/kind", {{{"riser", SceneKind::Riser}, {"box", SceneKind::Box}, {"particle", SceneKind::Particle}}}};
constexpr EnumKey<GasModel, 3> kGasModelKey{
    "/gas/model", {{{"simple", GasModel::Simple}, {"uniform", GasModel::Uniform}, {"off", GasModel::Off}}}};
constexpr EnumKey<Coupling, 2> kCouplingKey{"/gas/coupling",
                                            {{{"two_way", Coupling::TwoWay}, {"one_way", Coupling::OneWay}}}};
constexpr EnumKey<Weighting, 2> kWeightingKey{"/gas/weighting",
                                              {{{"nearest", Weighting::Nearest}, {"cic", Weighting::CloudInCell}}}};
constexpr EnumKey<DragCoupling, 2> kDragCouplingKey{
    "/gas/drag_coupling", {{{"implicit", DragCoupling::Implicit}, {"explicit", DragCoupling::Explicit}}}};
constexpr EnumKey<MomentumSolver, 2> kMomentumSolverKey{
    "/gas/momentum_solver", {{{"jacobi", MomentumSolver::Jacobi}, {"gauss_seidel", MomentumSolver::GaussSeidel}}}};
constexpr EnumKey<DragLaw, 2> kDragKey{"/physics/drag",
                                       {{{"morsi_alexander", DragLaw::MorsiAlexander}, {"off", DragLaw::Off}}}};
constexpr EnumKey<CollisionScheme, 2> kCollisionSchemeKey{
    "/numerics/collision_scheme", {{{"nanbu", CollisionScheme::Nanbu}, {"ntc", CollisionScheme::Ntc}}}};
constexpr EnumKey<Integrator, 5> kIntegratorKey{"/numerics/integrator",
                                                {{{"euler", Integrator::Euler},
                                                  {"semi_implicit", Integrator::SemiImplicit},
                                                  {"rk2", Integrator::Rk2},
                                                  {"exponential", Integrator::Exponential},
                                                  {"cvode", Integrator::Cvode}}}};

//! An allowed range of a number, and how an error message says it.
struct Range {
  double lo, hi;
  bool loOpen, hiOpen;
  const char* desc;
};
constexpr Range kPositive{0.0, HUGE_VAL, true, true, "a positive number"};
constexpr Range kNonNegative{0.0, HUGE_VAL, false, true, "a number >= 0"};
constexpr Range kUnit{0.0, 1.0, false, false, "a number in [0, 1]"};
constexpr Range kAnyNumber{-HUGE_VAL, HUGE_VAL, false, false, "a finite number"};

//! Every key of a scene document, once: its JSON pointer, the Scene member it sets, its range or
//! choices. The reader (parseScene) and the writer (sceneJson, hence the default document, the
//! schema and `riser scene paper`) both walk this list, so a key, its default (the member's
//! initialiser in Scene.hpp) and its validation are each written in one place. S is Scene or
//! const Scene.
template <class S, class V>
void visitSceneFields(S& s, V& v) {
  v.choice(kKindKey, s.kind);

  v.number("/geometry/width", s.geometry.width, kPositive);
  v.number("/geometry/height", s.geometry.height, kPositive);
  v.integer("/geometry/cells/0", s.geometry.ny, 1, 4096);
  v.integer("/geometry/cells/1", s.geometry.nz, 1, 65536);

  auto& g = s.gas;
  v.choice(kGasModelKey, g.model);
  v.number("/gas/superficial_velocity", g.superficial_velocity, {0.0, 1000.0, false, false, "a number in [0, 1000] m/s"});
  v.number("/gas/density", g.density, kPositive);
  v.number("/gas/kinematic_viscosity", g.kinematic_viscosity, kPositive);
  for (int i = 0; i < 2; ++i)
    v.number("/gas/uniform_velocity/" + std::to_string(i), g.uniform_velocity[i],
             {-1000, 1000, false, false, "a number in [-1000, 1000] m/s"});
  v.choice(kCouplingKey, g.coupling);
  v.choice(kWeightingKey, g.weighting);
  v.choice(kDragCouplingKey, g.drag_coupling);
  v.number("/gas/eps_min", g.eps_min, {0.0, 1.0, true, true, "a number in (0, 1)"});
  v.number("/gas/tolerance", g.tolerance, {0.0, 1.0, true, true, "a number in (0, 1)"});
  v.integer("/gas/max_iterations", g.max_iterations, 1, 100000);
  v.integer("/gas/max_unconverged_steps", g.max_unconverged_steps, 0, 1LL << 40);
  v.number("/gas/relax_velocity", g.relax_velocity, {0.0, 1.0, true, false, "a number in (0, 1]"});
  v.number("/gas/relax_pressure", g.relax_pressure, {0.0, 1.0, true, false, "a number in (0, 1]"});
  v.choice(kMomentumSolverKey, g.momentum_solver);

  auto& p = s.particles;
  v.number("/particles/diameter", p.diameter, kPositive);
  v.number("/particles/density", p.density, kPositive);
  v.number("/particles/restitution", p.restitution, kUnit);
  v.number("/particles/friction", p.friction, kNonNegative);

  v.number("/walls/restitution", s.walls.restitution, kUnit);
  v.number("/walls/friction", s.walls.friction, kNonNegative);

  auto& in = s.inlet;
  v.number("/inlet/solids_mass_flux", in.solids_mass_flux, kPositive);
  v.integer("/inlet/particles_per_step", in.particles_per_step, 1, 10000000);
  v.number("/inlet/mean_velocity", in.mean_velocity, {0.0, 1000.0, true, false, "a positive number (upward) in m/s"});
  v.number("/inlet/fluctuation", in.fluctuation, kNonNegative);

  auto& ph = s.physics;
  for (int i = 0; i < 2; ++i)
    v.number("/physics/gravity/" + std::to_string(i), ph.gravity[i], {-1000, 1000, false, false, "a number in [-1000, 1000]"});
  v.choice(kDragKey, ph.drag);
  v.boolean("/physics/magnus", ph.magnus);
  v.boolean("/physics/saffman", ph.saffman);
  v.boolean("/physics/torque", ph.torque);
  v.boolean("/physics/collisions", ph.collisions);

  auto& nu = s.numerics;
  v.number("/numerics/dt", nu.dt, kPositive);
  v.choice(kCollisionSchemeKey, nu.collision_scheme);
  v.boolean("/numerics/subcycling", nu.subcycling);
  v.integer("/numerics/max_subcycles", nu.max_subcycles, 1, 1 << 20);
  v.choice(kIntegratorKey, nu.integrator);
  v.number("/numerics/rtol", nu.rtol, {0.0, 1e-2, true, false, "a number in (0, 1e-2]"});

  v.number("/run/t_end", s.run.t_end, kPositive);
  auto& o = s.output;
  v.number("/output/series_interval", o.series_interval, kNonNegative);
  v.number("/output/field_interval", o.field_interval, kNonNegative);
  v.number("/output/checkpoint_interval", o.checkpoint_interval, kNonNegative);
  v.boolean("/output/final_particles", o.final_particles);

  v.integer("/box/particles", s.box.particles, 1, 100000000);
  v.number("/box/solid_fraction", s.box.solid_fraction, {0.0, 0.5, true, false, "a number in (0, 0.5]"});
  v.number("/box/temperature", s.box.temperature, kPositive);
  for (int i = 0; i < 2; ++i) v.number("/particle/position/" + std::to_string(i), s.particle.position[i], kAnyNumber);
  for (int i = 0; i < 3; ++i) {
    v.number("/particle/velocity/" + std::to_string(i), s.particle.velocity[i],
             {-1e4, 1e4, false, false, "a number in [-1e4, 1e4] m/s"});
    v.number("/particle/spin/" + std::to_string(i), s.particle.spin[i],
             {-1e7, 1e7, false, false, "a number in [-1e7, 1e7] rad/s"});
  }
}

// Typed, range-checked reads of a resolved document into a Scene; messages name the JSON pointer.
struct Reader {
  const json& doc;
  const json& at(const std::string& ptr) const { return doc.at(json::json_pointer(ptr)); }
  [[noreturn]] void bad(const std::string& ptr, const std::string& expected, const json& got) const {
    throw SceneError("scene", ptr, "expected " + expected + ", got " + shortDump(got));
  }
  void number(const std::string& ptr, double& out, const Range& r) const {
    const json& v = at(ptr);
    const double x = v.get<double>();
    const bool ok = std::isfinite(x) && (r.loOpen ? x > r.lo : x >= r.lo) && (r.hiOpen ? x < r.hi : x <= r.hi);
    if (!ok) bad(ptr, r.desc, v);
    out = x;
  }
  template <class I>
  void integer(const std::string& ptr, I& out, long long lo, long long hi) const {
    const json& v = at(ptr);
    const long long x = v.get<long long>();
    if (x < lo || x > hi) bad(ptr, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
    out = static_cast<I>(x);
  }
  void boolean(const std::string& ptr, bool& out) const { out = at(ptr).get<bool>(); }
  template <typename E, std::size_t N>
  void choice(const EnumKey<E, N>& key, E& out) const {
    const json& v = at(key.pointer);
    std::string s = v.get<std::string>();
    std::string list;
    for (auto& [name, e] : key.names) {
      if (s == name) return void(out = e);
      list += std::string(list.empty() ? "" : " | ") + "\"" + name + "\"";
    }
    bad(key.pointer, "one of " + list, v);
  }
};

// The document of a Scene's values: every key of visitSceneFields, integers as JSON integers.
struct Writer {
  json doc = json::object();
  void number(const std::string& ptr, double x, const Range&) { doc[json::json_pointer(ptr)] = x; }
  template <class I>
  void integer(const std::string& ptr, I x, long long, long long) {
    doc[json::json_pointer(ptr)] = static_cast<long long>(x);
  }
  void boolean(const std::string& ptr, bool x) { doc[json::json_pointer(ptr)] = x; }
  template <typename E, std::size_t N>
  void choice(const EnumKey<E, N>& key, E x) {
    for (auto& [name, e] : key.names)
      if (e == x) return void(doc[json::json_pointer(key.pointer)] = name);
    throw Error(std::string("scene: ") + key.pointer + ": a value without a name (internal)");
  }
};

// The accepted names of every enumerated key, collected from the one walk of visitSceneFields.
struct ChoiceCollector {
  std::map<std::string, std::vector<std::string>> names;
  void number(const std::string&, double, const Range&) {}
  template <class I>
  void integer(const std::string&, I, long long, long long) {}
  void boolean(const std::string&, bool) {}
  template <typename E, std::size_t N>
  void choice(const EnumKey<E, N>& key, E) {
    for (const auto& [name, e] : key.names) names[key.pointer].push_back(name);
  }
};

// The allowed range of every numeric key, from the same walk.
struct RangeCollector {
  std::map<std::string, SceneNumberRange> ranges;
  void number(const std::string& ptr, double, const Range& r) {
    ranges[ptr] = {r.lo, r.hi, r.loOpen, r.hiOpen, false, r.desc};
  }
  template <class I>
  void integer(const std::string& ptr, I, long long lo, long long hi) {
    ranges[ptr] = {static_cast<double>(lo), static_cast<double>(hi), false, false, true, "an integer"};
  }
  void boolean(const std::string&, bool) {}
  template <typename E, std::size_t N>
  void choice(const EnumKey<E, N>&, E) {}
};
}  // namespace

std::optional<SceneNumberRange> sceneNumberRange(const std::string& pointer) {
  static const std::map<std::string, SceneNumberRange> all = [] {
    RangeCollector c;
    const Scene s{};
    visitSceneFields(s, c);
    return std::move(c.ranges);
  }();
  auto it = all.find(pointer);
  if (it == all.end()) return std::nullopt;
  return it->second;
}

bool SceneNumberRange::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (integer && x != std::floor(x)) return false;
  return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
}

std::vector<std::string> sceneChoices(const std::string& pointer) {
  static const std::map<std::string, std::vector<std::string>> all = [] {
    ChoiceCollector c;
    const Scene s{};
    visitSceneFields(s, c);
    return std::move(c.names);
  }();
  auto it = all.find(pointer);
  return it == all.end() ? std::vector<std::string>{} : it->second;
}

json sceneJson(const Scene& s) {
  Writer w;
  visitSceneFields(s, w);
  return std::move(w.doc);
}

const json& defaultSceneJson() {
  static const json d = sceneJson(Scene{});
  return d;
}

Scene parseScene(const json& doc) {
  Reader r{doc};
  Scene s;
  s.resolved = doc;
  visitSceneFields(s, r);
  auto& g = s.gas;
  auto& p = s.particles;
  auto& in = s.inlet;
  auto& ph = s.physics;
  auto& nu = s.numerics;

  // Checks across fields, before anything runs.
  const auto& geo = s.geometry;
  if (geo.width <= p.diameter)
    throw SceneError("scene", "/geometry/width", "expected a width larger than /particles/diameter (" +
                     shortDump(doc["particles"]["diameter"]) + " m), got " + shortDump(doc["geometry"]["width"]));
  if (geo.dy() < p.diameter || geo.dz() < p.diameter)
    throw SceneError("scene", "/geometry/cells", "cells of " + std::to_string(geo.dy()) + " x " + std::to_string(geo.dz()) +
                     " m are smaller than a particle diameter; expected fewer cells");
  if (s.run.t_end < nu.dt)
    throw SceneError("scene", "/run/t_end", "expected at least one step (>= /numerics/dt = " +
                     shortDump(doc["numerics"]["dt"]) + "), got " + shortDump(doc["run"]["t_end"]));
  // stepCount() rounds t_end / dt to long long: bound it so the count is exact and representable
  // (t_end = 1e300 used to read as -2^63 steps and "complete" at once; fuzz finding).
  if (!(s.run.t_end / nu.dt <= 1e12))
    throw SceneError("scene", "/run/t_end", "expected at most 1e12 steps of /numerics/dt (" + shortDump(doc["numerics"]["dt"]) +
                     " s), got " + shortDump(doc["run"]["t_end"]));
  if (s.kind == SceneKind::Riser) {
    // A particle must not cross more than one collision cell per step on average at the inlet
    // velocity; a larger dt is refused here rather than silently wrong.
    if (in.mean_velocity * nu.dt > geo.dz())
    {
      char buf[160];
      std::snprintf(buf, sizeof buf, "expected dt <= dz / V_i = %.6g s, got %.6g s", geo.dz() / in.mean_velocity, nu.dt);
      throw SceneError("scene", "/numerics/dt", "inlet particles would cross more than one cell per step (V_i dt > dz); " +
                       std::string(buf));
    }
  }
  if (s.kind == SceneKind::Box && std::sqrt(s.box.temperature / p.mass()) > 1e4)
    throw SceneError("scene", "/box/temperature", "expected a temperature with sqrt(T/m) <= 1e4 m/s, got " +
                     shortDump(doc["box"]["temperature"]) + " J");
  if (s.kind == SceneKind::Box) {
    if (g.model != GasModel::Off)
      throw SceneError("scene", "/gas/model", "the periodic box has no gas phase; expected \"off\", got " + shortDump(doc["gas"]["model"]));
    if (ph.gravity[0] != 0.0 || ph.gravity[1] != 0.0)
      throw SceneError("scene", "/physics/gravity", "the periodic box has no gravity; expected [0, 0], got " +
                       shortDump(doc["physics"]["gravity"]));
    ph.walls = false;
  }
  if (s.kind == SceneKind::Particle) {
    if (g.model == GasModel::Simple)
      throw SceneError("scene", "/gas/model", "a single particle cannot drive the gas solve; expected \"off\" or \"uniform\"");
    double y = s.particle.position[0], z = s.particle.position[1];
    if (!(y >= p.diameter / 2 && y <= geo.width - p.diameter / 2))
      throw SceneError("scene", "/particle/position/0", "expected y in [d/2, W - d/2], got " + shortDump(doc["particle"]["position"][0]));
    if (!(z >= 0 && z <= geo.height))
      throw SceneError("scene", "/particle/position/1", "expected z in [0, L], got " + shortDump(doc["particle"]["position"][1]));
  }
  return s;
}

json parseJsonText(const std::string& text, const std::string& origin) {
  return parseUserJson<json>(text, origin);
}

json readJsonFile(const std::string& path) {
  // A regular file of at most 16 MiB: /dev/zero, a FIFO or a huge file is refused (exit 2).
  return parseJsonText(readTextFile(path, "scene"), path);
}

Scene loadScene(const std::string& fileOrName, const std::vector<std::string>& overrides) {
  json user;
  std::string origin = fileOrName;
  auto names = builtinSceneNames();
  if (std::find(names.begin(), names.end(), fileOrName) != names.end())
    user = builtinScene(fileOrName);
  else
    user = readJsonFile(fileOrName);
  if (!user.is_object()) throw SceneError(origin + ": expected a JSON object at the top level");
  json resolved = resolveScene(user, origin);
  for (auto& o : overrides) {
    json patch = json::object();
    applyOverride(patch, o);
    mergeChecked(resolved, patch, "", "--set " + o);
  }
  return parseScene(resolved);
}

}  // namespace riser

#include "core/util/Hash.hpp"
namespace riser {
std::string sceneHash(const nlohmann::json& resolved) { return hex16(fnv1a64(resolved.dump())); }

// json(double).dump() keeps a decimal point (10.0, not 10), so the value parses back as the
// same double, never as an integer: the resumed scene dumps, and hashes, as sceneRunTo's.
std::string runToOverride(double t_end) { return "run.t_end=" + json(t_end).dump(); }

json sceneRunTo(const json& resolved, double t_end) {
  json doc = resolved;
  applyOverride(doc, runToOverride(t_end));
  return resolveScene(doc, "scene");
}
}  // namespace riser
