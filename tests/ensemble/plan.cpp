// Study spec validation and expansion: ids, seeds, derived rules, error messages. No runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>

#include "core/scene/Scene.hpp"
#include "core/util/Errors.hpp"
#include "core/util/Hash.hpp"
#include "ensemble/Generate.hpp"
#include "ensemble/Spec.hpp"

using namespace riser::ensemble;
using nlohmann::json;
using nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

Plan planOf(const std::string& text, const std::string& origin = "t.json") {
  return expand(parseSpec(ordered_json::parse(text), origin, RISER_SOURCE_DIR "/studies"));
}

std::string errorOf(const std::string& text) {
  try {
    planOf(text);
  } catch (const riser::SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

std::map<std::string, std::string> idsByKey(const Plan& p) {  // "values|seed#" -> id
  std::map<std::string, std::string> m;
  for (auto& r : p.realizations) m[p.points[r.point].values.dump() + "|" + std::to_string(r.seed_index)] = r.id;
  return m;
}

const char* kDemo = R"({"name": "demo", "scene": "paper",
  "set": {"run.t_end": 0.3, "output.field_interval": 0.05},
  "grid": {"gas.superficial_velocity": [5.0, 8.0]},
  "seeds": {"count": 3, "root": 2026},
  "developed": {"t_discard": 0.1, "z_min": 0.5, "z_max": 2.0}})";

}  // namespace

TEST(Plan, DemoSpecExpandsAsWritten) {
  Plan p = planOf(kDemo);
  ASSERT_EQ(p.points.size(), 2u);
  ASSERT_EQ(p.realizations.size(), 6u);
  EXPECT_EQ(p.grid_keys, std::vector<std::string>{"gas.superficial_velocity"});
  EXPECT_EQ(p.points[0].values["gas.superficial_velocity"], 5.0);
  EXPECT_EQ(p.points[1].values["gas.superficial_velocity"], 8.0);
  // Overrides reached the resolved scene.
  EXPECT_EQ(p.points[0].scene["run"]["t_end"], 0.3);
  EXPECT_EQ(p.points[0].scene["output"]["field_interval"], 0.05);
  // Derived rule: N_IN = 25 below 8 m/s, 50 from 8 up.
  EXPECT_EQ(p.points[0].scene["inlet"]["particles_per_step"], 25);
  EXPECT_EQ(p.points[1].scene["inlet"]["particles_per_step"], 50);
  EXPECT_EQ(p.points[1].derived["inlet.particles_per_step"], 50);
  // and alpha follows from Q_p (Eq. 16) in the core: halving per particle when N_IN doubles.
  double a0 = riser::parseScene(p.points[0].scene).alpha(), a1 = riser::parseScene(p.points[1].scene).alpha();
  EXPECT_NEAR(a0, 233.3, 0.1);
  EXPECT_NEAR(a1, a0 / 2, 1e-9);
  // Ids, hashes and seeds follow the documented formulas (docs/DETERMINISM.md).
  for (auto& r : p.realizations) {
    auto& pt = p.points[r.point];
    EXPECT_EQ(pt.scene_hash, riser::sceneHash(pt.scene));
    EXPECT_EQ(pt.point_id, riser::hex16(riser::fnv1a64("riser.point:" + pt.values.dump())));
    EXPECT_EQ(r.seed, riser::hashCombine(2026, riser::fnv1a64(pt.point_id) + r.seed_index) & 0x7fffffffffffffffULL);
    EXPECT_EQ(r.id, riser::hex16(riser::hashCombine(riser::fnv1a64(pt.scene_hash), r.seed)));
    EXPECT_EQ(r.path(), "runs/" + r.id + ".h5");
  }
  std::set<std::string> ids, seeds;
  for (auto& r : p.realizations) ids.insert(r.id), seeds.insert(std::to_string(r.seed));
  EXPECT_EQ(ids.size(), 6u);
  EXPECT_EQ(seeds.size(), 6u);
}

TEST(Plan, SameSpecSameIdsWhateverTheKeyOrderOrNumberSpelling) {
  Plan a = planOf(kDemo);
  Plan b = planOf(R"({"developed": {"z_max": 2.0, "t_discard": 0.1, "z_min": 0.5},
    "seeds": {"root": 2026, "count": 3}, "grid": {"gas.superficial_velocity": [5, 8]},
    "set": {"output.field_interval": 0.05, "run.t_end": 0.3}, "scene": "paper", "name": "demo"})");
  ASSERT_EQ(a.realizations.size(), b.realizations.size());
  for (std::size_t i = 0; i < a.realizations.size(); ++i) {
    EXPECT_EQ(a.realizations[i].id, b.realizations[i].id);
    EXPECT_EQ(a.realizations[i].seed, b.realizations[i].seed);
  }
}

TEST(Plan, AddingGridValuesOrSeedsKeepsOldIds) {
  auto before = idsByKey(planOf(kDemo));
  std::string more = kDemo;
  more.replace(more.find("[5.0, 8.0]"), 10, "[4.0, 5.0, 6.5, 8.0, 10.0]");
  more.replace(more.find("\"count\": 3"), 10, "\"count\": 5");
  Plan p = planOf(more);
  EXPECT_EQ(p.realizations.size(), 25u);
  auto after = idsByKey(p);
  for (auto& [key, id] : before) {
    ASSERT_TRUE(after.count(key)) << key;
    EXPECT_EQ(after[key], id) << key;
  }
}

TEST(Plan, PhysicsChangeChangesOnlyAffectedIds) {
  // A second grid dimension; then change the restitution of one of its values only.
  std::string base = R"({"name": "s", "scene": "paper", "set": {"run.t_end": 0.3},
    "points": [{"particles.restitution": 0.94}, {"particles.restitution": 0.5}],
    "grid": {"gas.superficial_velocity": [5.0, 8.0]}, "seeds": {"count": 2, "root": 1}})";
  std::string changed = base;
  changed.replace(changed.find("0.5}"), 3, "0.6");
  auto a = planOf(base), b = planOf(changed);
  ASSERT_EQ(a.realizations.size(), 8u);
  int same = 0, differ = 0;
  for (std::size_t i = 0; i < a.realizations.size(); ++i) {
    bool affected = a.points[a.realizations[i].point].values["particles.restitution"] == 0.5;
    if (affected) {
      EXPECT_NE(a.realizations[i].id, b.realizations[i].id);
      ++differ;
    } else {
      EXPECT_EQ(a.realizations[i].id, b.realizations[i].id);
      ++same;
    }
  }
  EXPECT_EQ(same, 4);
  EXPECT_EQ(differ, 4);
  // A change in `set` (every point's scene) changes every id, and a changed root every seed.
  std::string longer = base;
  longer.replace(longer.find("0.3}"), 3, "0.4");
  auto c = planOf(longer);
  for (std::size_t i = 0; i < a.realizations.size(); ++i) EXPECT_NE(a.realizations[i].id, c.realizations[i].id);
}

TEST(Plan, InletRuleCanBeOverriddenOrSwitchedOff) {
  auto explicitSet = planOf(R"({"name": "s", "scene": "paper", "set": {"inlet.particles_per_step": 40},
    "grid": {"gas.superficial_velocity": [5.0, 9.0]}})");
  for (auto& pt : explicitSet.points) {
    EXPECT_EQ(pt.scene["inlet"]["particles_per_step"], 40);
    EXPECT_TRUE(pt.derived.empty());
  }
  auto off = planOf(R"({"name": "s", "scene": "paper", "rules": {"inlet_count": "off"},
    "grid": {"gas.superficial_velocity": [5.0, 9.0]}})");
  for (auto& pt : off.points) EXPECT_EQ(pt.scene["inlet"]["particles_per_step"], 25);
  auto custom = planOf(R"({"name": "s", "scene": "paper",
    "rules": {"inlet_count": {"threshold": 6.0, "below": 10, "from": 20}},
    "grid": {"gas.superficial_velocity": [5.0, 6.0]}})");
  EXPECT_EQ(custom.points[0].scene["inlet"]["particles_per_step"], 10);
  EXPECT_EQ(custom.points[1].scene["inlet"]["particles_per_step"], 20);
  auto inGrid = planOf(R"({"name": "s", "scene": "paper",
    "grid": {"gas.superficial_velocity": [9.0], "inlet.particles_per_step": [10, 30]}})");
  EXPECT_EQ(inGrid.points[0].scene["inlet"]["particles_per_step"], 10);
  EXPECT_EQ(inGrid.points[1].scene["inlet"]["particles_per_step"], 30);
}

TEST(Plan, GridIsACartesianProductTimesExplicitPoints) {
  auto p = planOf(R"({"name": "s", "scene": "paper",
    "grid": {"gas.superficial_velocity": [5.0, 6.0, 7.0], "geometry.width": [0.08, 0.3]},
    "points": [{"particles.restitution": 1.0, "particles.friction": 0.0},
               {"particles.restitution": 0.94, "particles.friction": 0.28}],
    "seeds": {"count": 1}})");
  EXPECT_EQ(p.points.size(), 12u);
  EXPECT_EQ(p.grid_keys, (std::vector<std::string>{"gas.superficial_velocity", "geometry.width",
                                                   "particles.friction", "particles.restitution"}));
  // First key outermost.
  EXPECT_EQ(p.points[0].values["gas.superficial_velocity"], 5.0);
  EXPECT_EQ(p.points[3].values["gas.superficial_velocity"], 5.0);
  EXPECT_EQ(p.points[4].values["gas.superficial_velocity"], 6.0);
  EXPECT_EQ(p.points[2].values["geometry.width"], 0.3);
  EXPECT_EQ(p.points[1].values["particles.friction"], 0.28);
  EXPECT_EQ(p.points[11].scene["geometry"]["width"], 0.3);
}

TEST(Plan, InlineAndFileScenes) {
  auto inl = planOf(R"({"name": "s", "scene": {"geometry": {"width": 0.3}}, "seeds": {"count": 2}})");
  ASSERT_EQ(inl.points.size(), 1u);
  EXPECT_EQ(inl.points[0].scene["geometry"]["width"], 0.3);
  EXPECT_EQ(inl.realizations.size(), 2u);
  // An inline scene that sets N_IN switches the rule off for it.
  auto fixed = planOf(R"({"name": "s", "scene": {"inlet": {"particles_per_step": 30}},
    "grid": {"gas.superficial_velocity": [9.0]}})");
  EXPECT_EQ(fixed.points[0].scene["inlet"]["particles_per_step"], 30);

  fs::path dir = fs::temp_directory_path() / ("riser-ens-plan-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "base.json") << R"({"particles": {"restitution": 0.5}})";
  std::ofstream(dir / "s.json") << R"({"name": "f", "scene": "base.json"})";
  auto file = loadPlan((dir / "s.json").string());
  EXPECT_EQ(file.points[0].scene["particles"]["restitution"], 0.5);
  fs::remove_all(dir);
}

TEST(Plan, ErrorsNameThePathAndWhatWasExpected) {
  EXPECT_EQ(errorOf(R"({"name": "demo", "scene": "paper", "grid": {"gas.superficial_velocity": 5.0}})"),
            "t.json: /grid/gas.superficial_velocity: expected a non-empty array of numbers, got 5.0");
  EXPECT_EQ(errorOf(R"({"name": "demo", "scene": "paper", "grid": {"gas.superficial_velocity": []}})"),
            "t.json: /grid/gas.superficial_velocity: expected a non-empty array of numbers, got []");
  EXPECT_EQ(errorOf(R"({"name": "demo", "scene": "paper", "grid": {"gas.superficial_velocity": [5.0, "fast"]}})"),
            "t.json: /grid/gas.superficial_velocity/1: expected a number, got \"fast\"");
  // A grid key that is not a scene key, with the closest one suggested.
  EXPECT_EQ(errorOf(R"({"name": "demo", "scene": "paper", "grid": {"gas.superficial_velocty": [5.0]}})"),
            "t.json: /grid/gas.superficial_velocty: 'gas.superficial_velocty' is not a scene key "
            "(did you mean 'gas.superficial_velocity'?)");
  EXPECT_NE(errorOf(R"({"name": "d", "scene": "paper", "set": {"particles.restituton": 0.9}})")
                .find("/set/particles.restituton: 'particles.restituton' is not a scene key (did you mean 'particles.restitution'?)"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"name": "d", "scene": "paper", "set": {"run": 0.3}})").find("/set/run: 'run' is a group"),
            std::string::npos);
  // Range errors found by the scene checks are mapped back to the spec path that set the value.
  EXPECT_EQ(errorOf(R"({"name": "d", "scene": "paper", "grid": {"particles.restitution": [0.9, 1.3]}})"),
            "t.json: /grid/particles.restitution/1: expected a number in [0, 1], got 1.3 "
            "(scene /particles/restitution; point particles.restitution=1.3)");
  EXPECT_NE(errorOf(R"({"name": "d", "scene": "paper", "set": {"geometry.cells": [20, 10000]}})")
                .find("t.json: /set/geometry.cells: cells of "),
            std::string::npos);
  // A check across fields that no assignment of the spec names: the point and the scene path.
  EXPECT_NE(errorOf(R"({"name": "d", "scene": "paper", "grid": {"particles.diameter": [0.0005, 0.09]}})")
                .find("t.json: point particles.diameter=0.09: /geometry/width: expected a width larger than"),
            std::string::npos)
      << errorOf(R"({"name": "d", "scene": "paper", "grid": {"particles.diameter": [0.0005, 0.09]}})");
  // Top-level keys, seeds, developed region, names.
  EXPECT_EQ(errorOf(R"({"name": "d", "scene": "paper", "seed": {"count": 2}})"),
            "t.json: /seed: unknown key (did you mean 'seeds'?); allowed here: name, description, scene, set, grid, "
            "points, rules, seeds, developed, analysis, design, uncertain");
  EXPECT_EQ(errorOf(R"({"name": "d", "scene": "paper", "seeds": {"count": 0}})"),
            "t.json: /seeds/count: expected an integer in [1, 1000000], got 0");
  EXPECT_EQ(errorOf(R"({"name": "d", "scene": "paper", "set": {"run.t_end": 0.3}, "developed": {"t_discard": 0.5}})"),
            "t.json: /developed/t_discard: expected less than run.t_end (0.3 s at point (base scene)), got 0.5");
  EXPECT_NE(errorOf(R"({"name": "a/b", "scene": "paper"})").find("t.json: /name: expected"), std::string::npos);
  EXPECT_NE(errorOf(R"({"name": "d", "scene": "nonexistent_scene"})").find("t.json: /scene: 'nonexistent_scene' is neither a built-in scene (paper, box, particle) nor a file"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"name": "d", "scene": {"gas": {"modle": "simple"}}})").find("t.json: /scene: inline: /gas/modle: unknown key (did you mean 'model'?)"),
            std::string::npos);
  EXPECT_EQ(errorOf(R"({"name": "d", "scene": "paper", "grid": {"gas.superficial_velocity": [5.0, 5]}})"),
            "t.json: /grid/gas.superficial_velocity/1: duplicate value 5.0");
  EXPECT_NE(errorOf(R"({"name": "d", "scene": "paper", "points": [{"particles.friction": 0.1}, {"particles.restitution": 0.5}]})")
                .find("/points/1: expected the same keys as /points/0"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"name": "d", "scene": "paper", "grid": {"gas.superficial_velocity": [5.0]},
                        "points": [{"gas.superficial_velocity": 6.0}]})").find("also a grid key"),
            std::string::npos);
}

// The estimand's names are the spec's, in the spec and wherever the struct is written as JSON.
TEST(Plan, EstimatorNamesRoundTrip) {
  for (auto e : {Estimator::Level, Estimator::Logistic, Estimator::Onset}) {
    EXPECT_EQ(riser::layout::estimatorFromName(toString(e)), e);
    std::string quoted = "\"";  // appended: GCC 12's -Wrestrict misfires on "\"" + std::string&&
    quoted += toString(e);
    quoted += "\"";
    EXPECT_EQ(json(e).dump(), quoted);
    EXPECT_EQ(ordered_json(e).dump(), json(e).dump());
  }
  EXPECT_EQ(std::string(toString(Estimator::Level)), "level");
  EXPECT_EQ(std::string(toString(Estimator::Logistic)), "logistic");
  EXPECT_FALSE(riser::layout::estimatorFromName("median"));
}

// The rule is public so that every reader of a spec's name (`riser analyze` too) applies this one.
TEST(Plan, StudyNameRuleIsTheSpecsRule) {
  for (const char* ok : {"demo", "fig4_U-5.5", "a.b", "A1"}) EXPECT_FALSE(studyNameProblem(json(ok))) << ok;
  EXPECT_EQ(studyNameProblem(json("a/b")).value_or(""),
            "expected a non-empty string of letters, digits, '_', '-', '.', got \"a/b\"");
  for (const json& bad : {json(""), json("."), json(".."), json(".hidden"), json("a b"), json(3), json(nullptr)})
    EXPECT_TRUE(studyNameProblem(bad)) << bad.dump();
  EXPECT_EQ(errorOf(R"({"name": "a/b", "scene": "paper"})"), "t.json: /name: " + *studyNameProblem(json("a/b")));
}

TEST(Plan, ShippedStudiesAllExpand) {
  std::map<std::string, std::size_t> expected = {
      {"demo.json", 8},      {"tiny.json", 4},          {"fig4_velocity.json", 78},  {"fig5_wide.json", 8},
      {"fig6_restitution_friction.json", 60}, {"regime_map.json", 84}, {"convergence_uc.json", 40},
      {"nin50_sweep.json", 8},
      {"adaptive_threshold.json", 12}};  // an adaptive spec expands to both ends of its u_range x seeds.count
  std::size_t seen = 0;
  for (auto& e : fs::directory_iterator(RISER_SOURCE_DIR "/studies")) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    Plan p;
    ASSERT_NO_THROW(p = loadPlan(e.path().string()));
    auto it = expected.find(e.path().filename().string());
    if (it != expected.end()) {
      EXPECT_EQ(p.realizations.size(), it->second);
      ++seen;
    }
  }
  EXPECT_EQ(seen, expected.size());
  Plan fig4 = loadPlan(RISER_SOURCE_DIR "/studies/fig4_velocity.json");
  std::vector<double> u;
  for (auto& pt : fig4.points) {
    u.push_back(pt.values["gas.superficial_velocity"].get<double>());
    EXPECT_EQ(pt.scene["inlet"]["particles_per_step"], u.back() < 8.0 ? 25 : 50);
  }
  EXPECT_EQ(u, (std::vector<double>{4.0, 4.5, 4.75, 5.0, 5.25, 5.5, 5.75, 6.0, 6.25, 6.5, 7.0, 8.0, 10.0}));
}

TEST(Plan, CommittedSceneSchemaMatchesTheDefaults) {
  std::ifstream in(RISER_SOURCE_DIR "/schema/scene.schema.json");
  ASSERT_TRUE(in) << "schema/scene.schema.json missing";
  json committed = json::parse(in);
  EXPECT_EQ(committed, sceneSchema()) << "regenerate with: riser study schema scene > schema/scene.schema.json";
  // The string choices come from the core's parser: the default of each is among them.
  EXPECT_EQ(sceneSchema()["properties"]["gas"]["properties"]["model"]["enum"], json({"simple", "uniform", "off"}));
  EXPECT_EQ(sceneSchema()["properties"]["kind"]["enum"], json({"riser", "box", "particle"}));
  // Every scene leaf key is described.
  for (auto& k : sceneLeafKeys()) {
    json node = committed;
    std::stringstream ss(k);
    std::string part;
    while (std::getline(ss, part, '.')) node = node["properties"][part];
    EXPECT_TRUE(node.contains("type")) << k;
  }
}
