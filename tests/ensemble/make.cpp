// The make backend through the front door (Makefile.studies.inc): make runs only what is missing.
#include <gtest/gtest.h>

#include "Support.hpp"

using namespace ens_test;

namespace {
// A stand-in for the top-level Makefile.studies: the variables it defines, then the include.
std::string frontDoor(const Scratch& s) {
  std::string p = s.path("Makefile.studies");
  std::ofstream(p) << "BUILD_DIR=build\nRISER=" << RISER_BIN << "\ninclude " << RISER_SOURCE_DIR
                   << "/Makefile.studies.inc\n";
  return p;
}

std::set<std::string> execIds(const std::string& out) {
  std::set<std::string> ids;
  for (auto& line : linesWith(out, " study exec ")) {
    auto p = line.find("--id ");
    if (p != std::string::npos) ids.insert(line.substr(p + 5, 16));
  }
  return ids;
}
}  // namespace

TEST(Make, FreshRunsAllSecondRunsNothingDeletedOneRunsExactlyThatOne) {
  Scratch s("make");
  std::string spec = writeSpec(s, "m.json", tinySpec("m", 0.02, {5.0, 8.0}, 3));
  std::string mk = "cd " + q(s.dir.string()) + " && make -f " + q(frontDoor(s)) + " study STUDY=" + q(spec) +
                   " RESULTS=" + q(s.path("res")) + " -j2";
  auto first = sh(mk);
  ASSERT_EQ(first.rc, 0) << first.out;
  EXPECT_EQ(execIds(first.out).size(), 6u) << first.out;
  EXPECT_TRUE(fs::exists(s.path("res/m/Makefile.generated")));
  json idx = readJson(s.path("res/m/index.json"));
  ASSERT_TRUE(idx.is_object());
  EXPECT_EQ(idx["counts"]["done"], 6) << idx.dump(1);

  auto second = sh(mk);
  ASSERT_EQ(second.rc, 0) << second.out;
  EXPECT_EQ(execIds(second.out).size(), 0u) << second.out;

  std::string victim = idx["realizations"][4]["id"];
  fs::remove(s.path("res/m/runs/" + victim + ".h5"));
  auto third = sh(mk);
  ASSERT_EQ(third.rc, 0) << third.out;
  EXPECT_EQ(execIds(third.out), std::set<std::string>{victim}) << third.out;

  // A result file without a record of success is not trusted by make either.
  std::string other = idx["realizations"][1]["id"];
  fs::remove(s.path("res/m/runs/" + other + ".json"));
  auto fourth = sh(mk);
  ASSERT_EQ(fourth.rc, 0) << fourth.out;
  EXPECT_EQ(execIds(fourth.out), std::set<std::string>{other}) << fourth.out;

  auto st = sh("make -f " + q(frontDoor(s)) + " study-status STUDY=" + q(spec) + " RESULTS=" + q(s.path("res")));
  EXPECT_EQ(st.rc, 0) << st.out;
  EXPECT_NE(st.out.find("done 6   running 0   failed 0   missing 0"), std::string::npos) << st.out;
}

TEST(Make, AFailingRealizationFailsMakeAfterTheOthersRan) {
  Scratch s("makefail");
  json spec = tinySpec("mf", 0.02, {5.0}, 2);
  spec["set"]["gas.model"] = "simple";
  spec["points"] = json::array({{{"gas.tolerance", 1e-6}, {"gas.max_iterations", 200}, {"gas.max_unconverged_steps", 50}},
                                {{"gas.tolerance", 1e-300}, {"gas.max_iterations", 1}, {"gas.max_unconverged_steps", 0}}});
  std::string path = writeSpec(s, "mf.json", spec);
  std::string mk = "cd " + q(s.dir.string()) + " && make -f " + q(frontDoor(s)) + " study STUDY=" + q(path) +
                   " RESULTS=" + q(s.path("res")) + " -j2";
  auto r = sh(mk);
  EXPECT_NE(r.rc, 0) << r.out;
  json idx = readJson(s.path("res/mf/index.json"));
  ASSERT_TRUE(idx.is_object()) << r.out;
  EXPECT_EQ(idx["counts"]["done"], 2) << r.out;
  EXPECT_EQ(idx["counts"]["failed"], 2) << r.out;
  // Without RETRY nothing is rerun; with RETRY=1 the failed ones are.
  auto again = sh(mk);
  EXPECT_NE(again.rc, 0);
  EXPECT_NE(again.out.find("failed earlier"), std::string::npos) << again.out;
  auto retry = sh(mk + " RETRY=1");
  EXPECT_NE(retry.rc, 0);
  EXPECT_EQ(execIds(retry.out).size(), 2u) << retry.out;
  const json index = readJson(s.path("res/mf/index.json"));  // keep it alive for the loop (ASan)
  for (auto& rz : index["realizations"])
    if (rz["status"] == "failed") {
      EXPECT_EQ(readJson(s.path("res/mf/runs/" + rz["id"].get<std::string>() + ".json"))["attempt"], 2);
    }
}
