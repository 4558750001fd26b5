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
  EXPECT_NO_THROW((void)json::parse(sa.str()));
}
