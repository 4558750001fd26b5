// Kill test: SIGKILL the local runner partway, run again: everything completes, nothing partial is
// counted, and every dataset equals an uninterrupted study's bitwise.
#include <gtest/gtest.h>


#include "Support.hpp"

using namespace ens_test;

TEST(Kill, KilledRunnerResumesToBitwiseEqualResults) {
  Scratch s("kill");
  // 8 realizations of ~0.3-0.5 s each.
  std::string spec = writeSpec(s, "k.json", tinySpec("k", 0.15, {5.0, 8.0}, 4, 5));
  std::string killed = s.path("killed"), clean = s.path("clean");

  pid_t pid = spawn({RISER_BIN, "study", "run", spec, "--results", killed, "--jobs", "2"}, s.path("killed.log"));
  ASSERT_GT(pid, 0);
  // Wait until some (not all) realizations are done, then kill the runner outright.
  ASSERT_TRUE(killRunnerAfter(pid, killed + "/k/runs", 3));

  auto st = sh(riser() + " study status " + q(spec) + " --results " + q(killed));
  ASSERT_EQ(st.rc, 0) << st.out;
  json idx = json::parse(sh(riser() + " study status " + q(spec) + " --results " + q(killed) + " --json").out);
  int n_done = idx["counts"]["done"], n_missing = idx["counts"]["missing"];
  EXPECT_GE(n_done, 1) << st.out;
  EXPECT_LT(n_done, 8) << "the kill came too late to test anything: " << st.out;
  EXPECT_EQ(n_done + n_missing, 8) << st.out;  // a killed realization is missing, not running or failed
  // Nothing partial counted: every realization counted done has its complete, renamed file.
  for (auto& rz : idx["realizations"])
    if (rz["status"] == "done") {
      EXPECT_TRUE(fs::exists(killed + "/k/" + rz["path"].get<std::string>()));
      EXPECT_FALSE(fs::exists(killed + "/k/" + rz["path"].get<std::string>() + ".part"));
    }
  // No orphan kept running after its runner died.
  // ([-] keeps the pattern from matching the shell that runs pgrep.)
  EXPECT_EQ(sh("pgrep -f -- " + q("[-]-out " + killed)).rc, 1);

  auto resume = sh(riser() + " study run " + q(spec) + " --results " + q(killed) + " --jobs 2");
  ASSERT_EQ(resume.rc, 0) << resume.out;
  EXPECT_NE(resume.out.find("running " + std::to_string(8 - n_done) + " of 8"), std::string::npos) << resume.out;
  EXPECT_EQ(countFiles(killed + "/k/runs", ".part"), 0u);

  auto ref = sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 2");
  ASSERT_EQ(ref.rc, 0) << ref.out;
  json final_idx = readJson(killed + "/k/index.json");
  EXPECT_EQ(final_idx["counts"]["done"], 8);
  EXPECT_EQ(compareStudies(killed + "/k", clean + "/k", final_idx), "");
  // The comparison is not vacuous: the files hold datasets, and different seeds differ.
  auto ds = datasetBytes(killed + "/k/" + final_idx["realizations"][0]["path"].get<std::string>());
  EXPECT_GT(ds.size(), 10u);
  EXPECT_NE(compareDatasets(killed + "/k/" + final_idx["realizations"][0]["path"].get<std::string>(),
                            killed + "/k/" + final_idx["realizations"][1]["path"].get<std::string>()),
            "");
}
