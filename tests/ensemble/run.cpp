// The local runner through the real CLI: provenance, index, resume, failures (runtime and plan time).
#include <gtest/gtest.h>

#include "Support.hpp"

using namespace ens_test;

TEST(Run, LocalPoolRunsEveryRealizationWritesProvenanceAndResumesWithNothingToDo) {
  Scratch s("run");
  std::string spec = writeSpec(s, "t.json", tinySpec("t", 0.02, {5.0, 8.0}, 2));
  std::string res = s.path("res");
  auto r = sh(riser() + " study run " + q(spec) + " --results " + q(res) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("[t] 4/4 done, 0 failed"), std::string::npos) << r.out;

  json idx = readJson(res + "/t/index.json");
  ASSERT_TRUE(idx.is_object());
  EXPECT_EQ(idx["name"], "t");
  EXPECT_EQ(idx["grid_keys"], json::array({"gas.superficial_velocity"}));
  EXPECT_EQ(idx["developed"]["z_max"], 2.0);
  EXPECT_EQ(idx["counts"]["done"], 4);
  ASSERT_EQ(idx["realizations"].size(), 4u);
  ASSERT_EQ(idx["points"].size(), 2u);
  EXPECT_EQ(readJson(res + "/t/spec.json"), readJson(spec));
  for (auto& rz : idx["realizations"]) {
    EXPECT_EQ(rz["status"], "done");
    std::string id = rz["id"];
    json rec = readJson(res + "/t/runs/" + id + ".json");
    ASSERT_TRUE(rec.is_object()) << id;
    for (const char* k : {"scene", "seed", "program_version", "host", "start", "wall_time", "exit_status", "scene_hash"})
      EXPECT_TRUE(rec.contains(k)) << k;
    EXPECT_EQ(rec["exit_status"], 0);
    EXPECT_EQ(rec["attempt"], 1);
    EXPECT_EQ(rec["seed"], rz["seed"]);
    EXPECT_EQ(rec["scene"]["inlet"]["particles_per_step"], rz["values"]["gas.superficial_velocity"] < 8.0 ? 25 : 50);
    EXPECT_TRUE(fs::exists(res + "/t/runs/" + id + ".h5"));
    EXPECT_FALSE(fs::exists(res + "/t/runs/" + id + ".h5.part"));
    EXPECT_FALSE(fs::exists(res + "/t/runs/" + id + ".scene.json"));
  }
  // The plan lists the same ids and paths.
  auto plan = sh(riser() + " study plan " + q(spec) + " --results " + q(res) + " --json");
  ASSERT_EQ(plan.rc, 0) << plan.out;
  json pj = json::parse(plan.out);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(pj["realizations"][i]["path"], idx["realizations"][i]["path"]);

  // Again: nothing runs, nothing is rewritten.
  auto again = sh(riser() + " study run " + q(spec) + " --results " + q(res) + " --jobs 2");
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_EQ(again.out.find(" of 4 realizations"), std::string::npos) << again.out;
  for (auto& rz : idx["realizations"])
    EXPECT_EQ(readJson(res + "/t/runs/" + rz["id"].get<std::string>() + ".json")["attempt"], 1);

  auto st = sh(riser() + " study status " + q(spec) + " --results " + q(res));
  EXPECT_EQ(st.rc, 0);
  EXPECT_NE(st.out.find("done 4   running 0   failed 0   missing 0"), std::string::npos) << st.out;

  // exec of a done realization does nothing; an unknown id is bad input.
  std::string id0 = idx["realizations"][0]["id"];
  auto ex = sh(riser() + " study exec " + q(spec) + " --results " + q(res) + " --id " + id0);
  EXPECT_EQ(ex.rc, 0);
  EXPECT_NE(ex.out.find("already done"), std::string::npos) << ex.out;
  auto bad = sh(riser() + " study exec " + q(spec) + " --results " + q(res) + " --id 0123456789abcdef");
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.out.find("no such realization"), std::string::npos) << bad.out;

  // A result whose record is gone is not counted: it is missing and rerun.
  fs::remove(res + "/t/runs/" + id0 + ".json");
  st = sh(riser() + " study status " + q(spec) + " --results " + q(res));
  EXPECT_NE(st.out.find("done 3   running 0   failed 0   missing 1"), std::string::npos) << st.out;
  again = sh(riser() + " study run " + q(spec) + " --results " + q(res));
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("running 1 of 4"), std::string::npos) << again.out;
}

TEST(Run, FailingRealizationIsRecordedWithItsErrorAndTheRestFinish) {
  Scratch s("fail");
  json spec = tinySpec("f", 0.02, {5.0}, 2);
  // The second point cannot converge its gas solve and may not skip a single step: a runtime failure.
  spec["set"]["gas.model"] = "simple";
  spec["points"] = json::array({{{"gas.tolerance", 1e-6}, {"gas.max_iterations", 200}, {"gas.max_unconverged_steps", 50}},
                                {{"gas.tolerance", 1e-300}, {"gas.max_iterations", 1}, {"gas.max_unconverged_steps", 0}}});
  std::string path = writeSpec(s, "f.json", spec);
  std::string res = s.path("res");
  auto r = sh(riser() + " study run " + q(path) + " --results " + q(res) + " --jobs 2");
  EXPECT_EQ(r.rc, 1) << r.out;
  json idx = readJson(res + "/f/index.json");
  ASSERT_TRUE(idx.is_object()) << r.out;
  EXPECT_EQ(idx["counts"]["done"], 2) << r.out;
  EXPECT_EQ(idx["counts"]["failed"], 2) << r.out;
  std::vector<std::string> failed;
  for (auto& rz : idx["realizations"]) {
    bool bad_point = rz["values"]["gas.max_unconverged_steps"] == 0;
    EXPECT_EQ(rz["status"], bad_point ? "failed" : "done");
    if (!bad_point) continue;
    failed.push_back(rz["id"]);
    ASSERT_TRUE(rz.contains("error"));
    EXPECT_NE(rz["error"].get<std::string>().find("exit status 1"), std::string::npos) << rz["error"];
    EXPECT_FALSE(fs::exists(res + "/f/runs/" + rz["id"].get<std::string>() + ".h5"));
    json rec = readJson(res + "/f/runs/" + rz["id"].get<std::string>() + ".json");
    EXPECT_EQ(rec["status"], "failed");
    EXPECT_EQ(rec["exit_status"], 1);
    EXPECT_EQ(rec["error"], rz["error"]);
  }
  ASSERT_EQ(failed.size(), 2u);
  // Reported with its error at the end of the run and by status.
  for (auto& id : failed) EXPECT_FALSE(linesWith(r.out, "failed " + id).empty()) << r.out;
  auto st = sh(riser() + " study status " + q(path) + " --results " + q(res));
  EXPECT_NE(st.out.find("done 2   running 0   failed 2   missing 0"), std::string::npos) << st.out;
  EXPECT_EQ(linesWith(st.out, "failed  ").size(), 2u) << st.out;

  // Not retried unless asked; retried with --retry-failed (and still failing, with the old error kept).
  auto again = sh(riser() + " study run " + q(path) + " --results " + q(res));
  EXPECT_EQ(again.rc, 1);
  EXPECT_EQ(readJson(res + "/f/runs/" + failed[0] + ".json")["attempt"], 1);
  auto exec = sh(riser() + " study exec " + q(path) + " --results " + q(res) + " --id " + failed[0]);
  EXPECT_EQ(exec.rc, 1);
  EXPECT_NE(exec.out.find("failed earlier"), std::string::npos) << exec.out;
  auto retry = sh(riser() + " study run " + q(path) + " --results " + q(res) + " --retry-failed");
  EXPECT_EQ(retry.rc, 1);
  EXPECT_NE(retry.out.find("running 2 of 4"), std::string::npos) << retry.out;
  json rec = readJson(res + "/f/runs/" + failed[0] + ".json");
  EXPECT_EQ(rec["attempt"], 2);
  EXPECT_TRUE(rec.contains("previous_error"));
}

TEST(Run, PlanTimeErrorsAreExit2AndRunNothing) {
  Scratch s("badspec");
  std::string res = s.path("res");
  json spec = tinySpec("b", 0.02, {5.0, 8.0}, 2);
  spec["grid"]["particles.restitution"] = {0.9, 1.3};  // out of range for the scene
  std::string path = writeSpec(s, "b.json", spec);
  auto r = sh(riser() + " study run " + q(path) + " --results " + q(res));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("b.json: /grid/particles.restitution/1: expected a number in [0, 1], got 1.3"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(res)) << "nothing may be written for a bad spec";

  spec = tinySpec("b", 0.02, {5.0}, 1);
  spec["grid"]["gas.superficial_velocty"] = {5.0};
  path = writeSpec(s, "b2.json", spec);
  r = sh(riser() + " study plan " + q(path));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("/grid/gas.superficial_velocty: 'gas.superficial_velocty' is not a scene key (did you mean "
                       "'gas.superficial_velocity'?)"),
            std::string::npos)
      << r.out;
  for (const char* sub : {"run", "status", "makefile", "slurm"}) {
    auto x = sh(riser() + " study " + sub + " " + q(path) + " --results " + q(res));
    EXPECT_EQ(x.rc, 2) << sub << ": " << x.out;
  }
  EXPECT_FALSE(fs::exists(res));
  EXPECT_EQ(sh(riser() + " study run").rc, 2);
  EXPECT_EQ(sh(riser() + " study frobnicate x.json").rc, 2);
  EXPECT_EQ(sh(riser() + " study plan " + q(s.path("nonexistent.json"))).rc, 2);
}

TEST(Run, SlurmScriptListsWhatIsNotDone) {
  Scratch s("slurm");
  std::string spec = writeSpec(s, "t.json", tinySpec("t", 0.02, {5.0, 8.0}, 2));
  std::string res = s.path("res");
  auto r = sh(riser() + " study slurm " + q(spec) + " --results " + q(res) + " --max-parallel 10");
  ASSERT_EQ(r.rc, 0) << r.out;
  std::ifstream in(res + "/t/slurm.sh");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("#SBATCH --array=0-3%10"), std::string::npos) << text.str();
  EXPECT_EQ(sh("bash -n " + q(res + "/t/slurm.sh")).rc, 0);
  // One array task, simulated: runs exactly its realization.
  auto task = sh("SLURM_ARRAY_TASK_ID=2 bash " + q(res + "/t/slurm.sh"));
  EXPECT_EQ(task.rc, 0) << task.out;
  json idx = readJson(res + "/t/index.json");
  EXPECT_EQ(idx["counts"]["done"], 1);
  r = sh(riser() + " study slurm " + q(spec) + " --results " + q(res));
  std::ifstream in2(res + "/t/slurm.sh");
  std::stringstream text2;
  text2 << in2.rdbuf();
  EXPECT_NE(text2.str().find("#SBATCH --array=0-2\n"), std::string::npos) << text2.str();
}
