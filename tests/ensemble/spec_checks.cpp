// What `riser study` checks before anything runs: the spec's `analysis` block in full (the
// analysis's own parser, which every continuation applies), and the study schema it prints.
#include <gtest/gtest.h>

#include "Support.hpp"

using namespace ens_test;

// A typo in the analysis block is found by plan and run, exit 2, naming the key, nothing written.
TEST(SpecChecks, AnalysisTypoIsRefusedBeforeAnythingRuns) {
  Scratch s("spec-analysis");
  json spec = tinySpec("a", 0.02, {5.0}, 1);
  spec["analysis"] = {{"confidnce", 0.9}};
  std::string path = writeSpec(s, "a.json", spec);
  for (const char* cmd : {"plan", "run", "makefile"}) {
    auto r = sh(riser() + " study " + cmd + " " + q(path) + " --results " + q(s.path("res")));
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("confidnce"), std::string::npos) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("/analysis"), std::string::npos) << cmd << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(s.path("res")));
  // The same block spelt right runs.
  spec["analysis"] = {{"confidence", 0.9}};
  writeSpec(s, "a.json", spec);
  EXPECT_EQ(sh(riser() + " study plan " + q(path) + " --results " + q(s.path("res"))).rc, 0);
}

// `riser study schema study` prints the committed schema/study.schema.json byte for byte.
TEST(SpecChecks, StudySchemaIsTheCommittedOne) {
  Scratch s("spec-schema");
  auto r = sh(riser() + " study schema study > " + q(s.path("printed.json")));
  ASSERT_EQ(r.rc, 0) << r.out;
  std::ifstream a(s.path("printed.json")), b(RISER_SOURCE_DIR "/schema/study.schema.json");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_FALSE(sb.str().empty());
  EXPECT_EQ(sa.str(), sb.str());
  json parsed;
  EXPECT_NO_THROW(parsed = json::parse(sa.str()));
  EXPECT_TRUE(parsed.is_object());
}

// A normal input the spec does not bound is truncated to its key's valid range (e_p in [0, 1]):
// said by plan with the share of mass cut, carried in index.json; a stated range is not warned.
TEST(SpecChecks, UnstatedTruncationIsWarned) {
  Scratch s("spec-trunc");
  json spec = {{"name", "tr"},
               {"scene", "paper"},
               {"set", {{"run.t_end", 0.05}}},
               {"grid", {{"gas.superficial_velocity", {5.5}}}},
               {"uncertain",
                {{"inputs", {{"particles.restitution", {{"distribution", "normal"}, {"mean", 0.95}, {"sd", 0.05}}}}},
                 {"design", "sobol"},
                 {"samples", 4},
                 {"seed", 3}}},
               {"seeds", {{"count", 1}, {"root", 5}}}};
  std::string path = writeSpec(s, "tr.json", spec);
  auto r = sh(riser() + " study plan " + q(path) + " --results " + q(s.path("res")));
  ASSERT_EQ(r.rc, 0) << r.out;
  // P(e > 1) for N(0.95, 0.05) is 1 - Phi(1) = 15.9 %.
  EXPECT_NE(r.out.find("warning: /uncertain/inputs/particles.restitution: the normal distribution has 15.9 % of its mass"),
            std::string::npos)
      << r.out;
  ASSERT_EQ(sh(riser() + " study makefile " + q(path) + " --results " + q(s.path("res")) + " > /dev/null 2>&1").rc, 0);
  json idx = readJson(s.path("res/tr/index.json"));
  ASSERT_TRUE(idx.contains("warnings")) << idx.dump(1).substr(0, 400);
  EXPECT_NE(idx["warnings"][0].get<std::string>().find("truncated"), std::string::npos);

  spec["uncertain"]["inputs"]["particles.restitution"]["range"] = {0.85, 1.0};
  writeSpec(s, "tr.json", spec);
  auto stated = sh(riser() + " study plan " + q(path) + " --results " + q(s.path("res2")));
  ASSERT_EQ(stated.rc, 0) << stated.out;
  EXPECT_EQ(stated.out.find("warning"), std::string::npos) << stated.out;
}
