// index.json parsed once into a StudyIndex (analysis/StudyIndex.hpp): what the analysis reads, and
// errors that name the file and the JSON path.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "analysis/StudyIndex.hpp"
#include "core/util/Errors.hpp"
#include "support_synthetic.hpp"

using namespace riser::analysis;
using nlohmann::json;

namespace {

json sampleIndex() {
  return {{"name", "demo"},
          {"program_version", "1.2.3"},
          {"grid_keys", {"gas.superficial_velocity"}},
          {"developed", {{"t_discard", 0.5}}},
          {"points", {{{"point_id", "p0"}, {"scene_hash", "abc"}, {"values", {{"gas.superficial_velocity", 5.0}}}}}},
          {"realizations",
           {{{"id", "r0"}, {"point_id", "p0"}, {"path", "runs/r0.h5"}, {"status", "done"}, {"scene_hash", "abc"},
             {"seed_index", 1}, {"seed", 42}, {"values", {{"gas.superficial_velocity", 5.0}}}},
            {{"id", "r1"}, {"point_id", "p0"}, {"path", "runs/r1.h5"}, {"status", "failed"}, {"scene_hash", "abc"},
             {"error", "diverged"}}}}};
}

std::string errorOf(const json& index) {
  try {
    parseStudyIndex(index, "results/demo/index.json");
  } catch (const riser::SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StudyIndex, ParsesWhatTheAnalysisReads) {
  const StudyIndex s = parseStudyIndex(sampleIndex(), "results/demo/index.json");
  ASSERT_TRUE(s.name);
  EXPECT_EQ(*s.name, "demo");
  EXPECT_EQ(s.program_version, "1.2.3");
  EXPECT_EQ(s.grid_keys, std::vector<std::string>{"gas.superficial_velocity"});
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_EQ(s.points[0].point_id, "p0");
  EXPECT_EQ(s.points[0].scene_hash, "abc");
  ASSERT_EQ(s.realizations.size(), 2u);
  EXPECT_EQ(s.realizations[0].seed, 42);
  EXPECT_EQ(s.realizations[0].seed_index, 1);
  EXPECT_EQ(s.realizations[1].status, "failed");
  EXPECT_EQ(s.realizations[1].toJson()["error"], "diverged");
  EXPECT_FALSE(s.realizations[0].toJson().contains("error"));
  EXPECT_EQ(s.developed["t_discard"], 0.5);
  EXPECT_TRUE(s.analysis.is_null());

  json bare = sampleIndex();
  bare.erase("name");
  bare.erase("program_version");
  EXPECT_FALSE(parseStudyIndex(bare, "x").name);
  EXPECT_EQ(parseStudyIndex(bare, "x").program_version, "");
}

TEST(StudyIndex, ErrorsNameTheFileAndPath) {
  json i = sampleIndex();
  i["grid_keys"] = "gas.superficial_velocity";
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /grid_keys: expected an array of strings");
  i = sampleIndex();
  i.erase("realizations");
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /realizations: missing or not an array");
  i = sampleIndex();
  i["realizations"][1]["status"] = "lost";
  EXPECT_EQ(errorOf(i),
            "results/demo/index.json: /realizations/1/status: unknown status 'lost' (valid: done, failed, missing, running)");
  i = sampleIndex();
  i["realizations"][0]["seed"] = "42";
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /realizations/0/seed: expected an integer");
  i = sampleIndex();
  i["points"][0].erase("point_id");
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /points/0/point_id: missing");
  // A name that is not a string is json's own type error, as before the index was typed.
  i = sampleIndex();
  i["name"] = 3;
  EXPECT_THROW(parseStudyIndex(i, "x"), nlohmann::json::type_error);
}

TEST(StudyIndex, ReadsAFile) {
  synth::TempDir tmp;
  const auto path = (tmp.path / "index.json").string();
  std::ofstream(path) << sampleIndex().dump();
  EXPECT_EQ(readStudyIndex(path).realizations.size(), 2u);
  std::ofstream(path) << "{not json";
  try {
    readStudyIndex(path);
    FAIL();
  } catch (const riser::SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": not valid JSON: ", 0), 0u) << e.what();
  }
  std::ofstream(path) << "[]";
  EXPECT_THROW(readStudyIndex(path), riser::SceneError);
}
