// Bad scenes through the CLI: exit status 2, a message naming the JSON path (or the file), and
// nothing written (a scene is validated once, before anything runs).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/util/Errors.hpp"
#include "support_run.hpp"

using namespace riser::test;

namespace {
struct BadScene {
  const char* name;
  const char* json;      // file contents (nullptr: use `sets` on the paper scene)
  const char* sets;      // extra CLI arguments
  const char* expected;  // substring the message must contain
};

const BadScene kBad[] = {
    {"malformed JSON", "{\"geometry\": {\"width\": 0.08,}", "", "malformed JSON"},
    {"truncated file", "{\"geometry\": {\"width\": 0.0", "", "malformed JSON"},
    {"top level not an object", "[1, 2, 3]", "", "expected a JSON object"},
    {"unknown key", "{\"geometry\": {\"widht\": 0.08}}", "", "/geometry/widht: unknown key (did you mean 'width'?)"},
    {"unknown section", "{\"particle_s\": {}}", "", "/particle_s: unknown key"},
    {"wrong type", "{\"particles\": {\"diameter\": \"half a mm\"}}", "", "/particles/diameter: expected a number"},
    {"negative diameter", "{\"particles\": {\"diameter\": -0.0005}}", "", "/particles/diameter: expected a positive number"},
    {"restitution above 1", "{\"particles\": {\"restitution\": 1.3}}", "", "/particles/restitution: expected a number in [0, 1]"},
    {"negative friction", "{\"walls\": {\"friction\": -0.1}}", "", "/walls/friction: expected a number >= 0"},
    {"width smaller than d", "{\"geometry\": {\"width\": 0.0004}}", "", "/geometry/width"},
    {"dt zero", "{\"numerics\": {\"dt\": 0}}", "", "/numerics/dt: expected a positive number"},
    {"dt negative", "{\"numerics\": {\"dt\": -1e-4}}", "", "/numerics/dt"},
    {"cells not integers", "{\"geometry\": {\"cells\": [20.5, 100]}}", "", "/geometry/cells/0: expected an integer"},
    {"cells wrong length", "{\"geometry\": {\"cells\": [20]}}", "", "/geometry/cells: expected an array of 2"},
    {"cells too fine for d", "{\"geometry\": {\"cells\": [400, 100]}}", "", "/geometry/cells"},
    {"N_IN zero", "{\"inlet\": {\"particles_per_step\": 0}}", "", "/inlet/particles_per_step"},
    {"unknown collision scheme", "{\"numerics\": {\"collision_scheme\": \"bird\"}}", "", "\"nanbu\" | \"ntc\""},
    {"boolean expected", "{\"physics\": {\"magnus\": 1}}", "", "/physics/magnus: expected true or false"},
    {"box with gas", "{\"kind\": \"box\"}", "", "/gas/model"},
    {"t_end below dt", "{\"run\": {\"t_end\": 1e-5}}", "", "/run/t_end"},
    {"dt too large for the inlet", "{\"numerics\": {\"dt\": 0.1}}", "", "/numerics/dt"},
    {"bad override", nullptr, "--set particles.restitution=1.5", "/particles/restitution"},
    {"override unknown key", nullptr, "--set gas.velocity=5", "/gas/velocity: unknown key"},
    {"override NaN", nullptr, "--set numerics.dt=nan", "/numerics/dt: expected a number"},
    {"missing file", nullptr, "", "cannot open file"},
};
}  // namespace

TEST(SceneValidation, BadScenesExit2NamingThePath) {
  TempDir dir;
  int n = 0;
  for (const auto& b : kBad) {
    std::string scenePath;
    if (b.json) {
      scenePath = dir.file("bad" + std::to_string(n) + ".json");
      std::ofstream(scenePath) << b.json;
    } else {
      scenePath = std::string(b.sets).empty() ? dir.file("does-not-exist.json") : "paper";
    }
    std::string out = dir.file("out" + std::to_string(n) + ".h5");
    std::string err;
    int rc = runCli("run " + scenePath + " --seed 1 --out " + out + " " + b.sets, &err);
    EXPECT_EQ(rc, 2) << b.name << ": " << err;
    EXPECT_NE(err.find(b.expected), std::string::npos) << b.name << ": message was: " << err;
    EXPECT_FALSE(std::filesystem::exists(out)) << b.name;
    EXPECT_FALSE(std::filesystem::exists(out + ".part")) << b.name;
    // `riser validate` agrees.
    EXPECT_EQ(runCli("validate " + scenePath + " " + b.sets), 2) << b.name;
    ++n;
  }
  EXPECT_GE(n, 15);
}

TEST(SceneValidation, BuiltinScenesAreValid) {
  for (const char* name : {"paper", "box", "particle"}) EXPECT_EQ(runCli(std::string("validate ") + name), 0) << name;
  std::string err;
  EXPECT_EQ(runCli("scene nosuch", &err), 2);
  EXPECT_NE(err.find("valid scenes: paper, box, particle"), std::string::npos) << err;
}

// Every string key of the default scene is an enumeration with its names in sceneChoices() (the
// parser's table, which the JSON Schema reads), and the parser accepts exactly those names: a new
// enumerated key added to the parser but not to the table would fail here.
TEST(SceneValidation, EveryEnumeratedKeyHasItsNamesInTheOneTable) {
  std::vector<std::string> pointers;
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& n, const std::string& p) {
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (it.value().is_object()) walk(it.value(), p + "/" + it.key());
      else if (it.value().is_string()) pointers.push_back(p + "/" + it.key());
    }
  };
  walk(riser::defaultSceneJson(), "");
  ASSERT_GE(pointers.size(), 9u);
  for (const auto& ptr : pointers) {
    SCOPED_TRACE(ptr);
    auto names = riser::sceneChoices(ptr);
    ASSERT_FALSE(names.empty()) << "a string key without a table of names";
    for (const auto& name : names) {
      nlohmann::json doc = riser::defaultSceneJson();
      doc[nlohmann::json::json_pointer(ptr)] = name;
      // The name is accepted; a check across keys (the box has no gas phase) may still refuse the
      // document, but never by the list of names.
      try {
        riser::parseScene(doc);
      } catch (const riser::SceneError& e) {
        EXPECT_EQ(std::string(e.what()).find(ptr + ": expected one of"), std::string::npos) << name << ": " << e.what();
      }
    }
    nlohmann::json doc = riser::defaultSceneJson();
    doc[nlohmann::json::json_pointer(ptr)] = "not a choice";
    std::string msg;
    try {
      riser::parseScene(doc);
    } catch (const riser::SceneError& e) {
      msg = e.what();
    }
    std::string list;
    for (const auto& name : names) list += (list.empty() ? "" : " | ") + ("\"" + name + "\"");
    EXPECT_NE(msg.find(ptr + ": expected one of " + list), std::string::npos) << msg;
  }
}

// The default document is the Scene's member initialisers written out (one definition of every
// default), and writing a parsed document gives it back key for key: a key read by the parser
// but not written (or written under another pointer or type) fails here, for every built-in scene
// and for a document with every number moved off its default.
TEST(SceneValidation, ParserAndWriterWalkTheSameKeys) {
  EXPECT_EQ(riser::sceneJson(riser::Scene{}).dump(), riser::defaultSceneJson().dump());
  for (const auto& name : riser::builtinSceneNames()) {
    SCOPED_TRACE(name);
    const nlohmann::json resolved = riser::resolveScene(riser::builtinScene(name), name);
    EXPECT_EQ(riser::sceneJson(riser::parseScene(resolved)).dump(), resolved.dump());
  }
  nlohmann::json moved = riser::defaultSceneJson();
  moved["gas"]["relax_velocity"] = 0.7;
  moved["inlet"]["particles_per_step"] = 50;
  moved["numerics"]["integrator"] = "rk2";
  moved["physics"]["magnus"] = false;
  moved["geometry"]["cells"] = {10, 50};
  moved["particle"]["spin"][2] = 3.5;
  EXPECT_EQ(riser::sceneJson(riser::parseScene(moved)).dump(), moved.dump());
}

// The range a study may draw a key from is the parser's own: for numeric keys, the ends of
// sceneNumberRange are accepted or refused by parseScene exactly as the range says.
TEST(SceneValidation, NumberRangesAreTheParsersOwn) {
  auto r = riser::sceneNumberRange("/particles/restitution");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->lo, 0.0);
  EXPECT_EQ(r->hi, 1.0);
  EXPECT_TRUE(r->contains(1.0));
  EXPECT_FALSE(r->contains(1.0000001));
  auto f = riser::sceneNumberRange("/particles/diameter");
  ASSERT_TRUE(f);
  EXPECT_FALSE(f->contains(0.0));  // a positive number
  EXPECT_TRUE(f->contains(1e-4));
  auto n = riser::sceneNumberRange("/inlet/particles_per_step");
  ASSERT_TRUE(n && n->integer);
  EXPECT_FALSE(n->contains(2.5));
  EXPECT_FALSE(riser::sceneNumberRange("/gas/model"));
  EXPECT_FALSE(riser::sceneNumberRange("/particles/no_such_key"));
  for (const char* ptr : {"/particles/restitution", "/walls/friction", "/particles/diameter", "/gas/eps_min",
                          "/numerics/rtol"}) {
    SCOPED_TRACE(ptr);
    auto range = riser::sceneNumberRange(ptr);
    ASSERT_TRUE(range);
    for (double x : {range->lo, range->hi, range->lo - 1e-3, range->hi + 1e-3}) {
      if (!std::isfinite(x)) continue;
      nlohmann::json doc = riser::defaultSceneJson();
      doc[nlohmann::json::json_pointer(ptr)] = x;
      bool accepted = true;
      try {
        riser::parseScene(doc);
      } catch (const riser::SceneError&) {
        accepted = false;
      }
      EXPECT_EQ(accepted, range->contains(x)) << x;
    }
  }
}
