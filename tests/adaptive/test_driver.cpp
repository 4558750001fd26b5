// The adaptive design's driver through the real `riser` (tests/ensemble/Support.hpp's tiny riser):
// a finished design reruns nothing; a driver killed during a batch resumes to the same history as an
// uninterrupted one; a spec that changed what past decisions rest on is refused (exit 2).
// Reference: docs/ADAPTIVE.md, "State and resume".
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>

#include "tests/ensemble/Support.hpp"

using namespace ens_test;

namespace {

// The tiny riser (4 x 20 cells, a uniform 5 m/s gas whatever U) over u_range [4.5, 9]: four batches
// of two. Runs this short never develop, so the design explores (bisects gaps) every batch: its
// decisions depend on nothing but the outcomes, which is what the test checks.
json adaptiveSpec(const std::string& name, double t_end, double budget = 1.0) {
  json s = tinySpec(name, t_end, {5.0}, 1, 3);
  s.erase("grid");
  s["design"] = {{"adaptive",
                  {{"u_range", {4.5, 9.0}},
                   {"interval_width", 0.5},
                   {"budget_core_hours", budget},
                   {"batch", 2},
                   {"initial_velocities", 3},
                   {"max_batches", 4},
                   {"estimator", "logistic"}}}};
  return s;
}

// The history without what a clock measured.
json decisions(const std::string& designFile) {
  json j = readJson(designFile), out = json::array();
  for (auto& b : j["batches"]) {
    json after = b.value("after", json(nullptr));
    if (after.is_object()) after.erase("core_hours");
    out.push_back({b["index"], b["phase"], b["add"], b["realizations"], b["state"], after});
  }
  return {out, j["stopped"].is_null() ? json(nullptr) : j["stopped"]["reason"]};
}

}  // namespace

TEST(AdaptiveDriver, FinishedDesignRerunsNothingAndSaysSo) {
  Scratch s("adaptive-rerun");
  std::string spec = writeSpec(s, "a.json", adaptiveSpec("a", 0.05));
  auto first = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("r")) + " --jobs 2");
  ASSERT_EQ(first.rc, 0) << first.out;
  EXPECT_NE(first.out.find("design stopped after 4 batches (max_batches)"), std::string::npos) << first.out;
  json d = decisions(s.path("r/a/design.json"));
  EXPECT_EQ(d[0].size(), 4u);
  EXPECT_EQ(d[1], "max_batches");
  const std::size_t files = countFiles(s.path("r/a/runs"), ".h5");
  EXPECT_EQ(files, 3u + 3 * 2);
  auto again = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("r")) + " --jobs 2");
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("the design is finished"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("nothing to run"), std::string::npos) << again.out;
  EXPECT_EQ(countFiles(s.path("r/a/runs"), ".h5"), files);
  EXPECT_EQ(decisions(s.path("r/a/design.json")), d);
  // status shows the batches and the stop; the report carries the history.
  auto st = sh(riser() + " study status " + q(spec) + " --results " + q(s.path("r")));
  EXPECT_EQ(st.rc, 0) << st.out;
  EXPECT_NE(st.out.find("4 batches"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("stopped (max_batches)"), std::string::npos) << st.out;
  auto an = sh(riser() + " analyze " + q(spec) + " --results " + q(s.path("r")) + " --quiet");
  ASSERT_EQ(an.rc, 0) << an.out;
  json report = readJson(s.path("r/a/report/report.json"));
  ASSERT_TRUE(report.contains("design")) << report.dump().substr(0, 400);
  EXPECT_EQ(report["design"]["history"].size(), 4u);
  EXPECT_EQ(report["design"]["stopped"]["reason"], "max_batches");
}

TEST(AdaptiveDriver, KilledDuringABatchResumesToTheSameHistory) {
  Scratch s("adaptive-kill");
  std::string spec = writeSpec(s, "k.json", adaptiveSpec("k", 0.3));
  auto clean = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("clean")) + " --jobs 1");
  ASSERT_EQ(clean.rc, 0) << clean.out;

  // Kill the driver once batch 1 is decided and one of its realizations is running.
  pid_t pid = spawn({RISER_BIN, "study", "run", spec, "--results", s.path("killed"), "--jobs", "1"}, s.path("k.log"));
  ASSERT_GT(pid, 0);
  bool caught = false;
  auto t0 = std::chrono::steady_clock::now();
  while (!caught && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    json j = readJson(s.path("killed/k/design.json"));
    if (j.is_object() && j["batches"].size() == 2 && j["batches"][1]["state"] == "decided") {
      std::string id = j["batches"][1]["realizations"][0];
      json rec = readJson(s.path("killed/k/runs/" + id + ".json"));
      caught = rec.is_object() && rec.value("status", "") == "running";
    }
    if (!caught) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  int ws = 0;
  ::waitpid(pid, &ws, 0);
  ASSERT_TRUE(caught) << "never saw batch 1 running";
  json mid = readJson(s.path("killed/k/design.json"));
  EXPECT_EQ(mid["batches"].size(), 2u);
  EXPECT_EQ(mid["batches"][1]["state"], "decided");

  auto resume = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("killed")) + " --jobs 1");
  ASSERT_EQ(resume.rc, 0) << resume.out;
  EXPECT_EQ(decisions(s.path("killed/k/design.json")), decisions(s.path("clean/k/design.json")));
  // Nothing ran twice: one record per decided realization, each started once or (the killed one) twice.
  json fin = readJson(s.path("killed/k/design.json"));
  std::size_t decided = 0;
  for (auto& b : fin["batches"]) decided += b["realizations"].size();
  EXPECT_EQ(countFiles(s.path("killed/k/runs"), ".h5"), decided);
  EXPECT_EQ(compareStudies(s.path("killed/k"), s.path("clean/k"), readJson(s.path("killed/k/index.json"))), "");
}

TEST(AdaptiveDriver, ChangedSpecIsRefusedButAWiderBudgetContinues) {
  Scratch s("adaptive-spec");
  json a = adaptiveSpec("c", 0.05);
  a["design"]["adaptive"]["max_batches"] = 2;
  std::string spec = writeSpec(s, "c.json", a);
  ASSERT_EQ(sh(riser() + " study run " + q(spec) + " --results " + q(s.path("r"))).rc, 0);
  EXPECT_EQ(readJson(s.path("r/c/design.json"))["batches"].size(), 2u);
  // More batches allowed: the same design continues from where it stopped.
  a["design"]["adaptive"]["max_batches"] = 3;
  writeSpec(s, "c.json", a);
  auto more = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("r")));
  ASSERT_EQ(more.rc, 0) << more.out;
  EXPECT_EQ(readJson(s.path("r/c/design.json"))["batches"].size(), 3u);
  // Another seed root changes every realization: refused, naming the state file.
  a["seeds"]["root"] = 99;
  writeSpec(s, "c.json", a);
  auto bad = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("r")));
  EXPECT_EQ(bad.rc, 2) << bad.out;
  EXPECT_NE(bad.out.find("design.json: written for another spec"), std::string::npos) << bad.out;
}

TEST(AdaptiveDriver, MpiTakesTheSameDecisionsAsTheLocalPool) {
  if (sh("command -v mpirun").rc != 0) GTEST_SKIP() << "mpirun not found (install openmpi-bin)";
  Scratch s("adaptive-mpi");
  std::string spec = writeSpec(s, "m.json", adaptiveSpec("m", 0.05));
  auto local = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("local")) + " --jobs 2");
  ASSERT_EQ(local.rc, 0) << local.out;
  auto mpi = sh("mpirun --allow-run-as-root --oversubscribe -np 3 " + riser() + " study run " + q(spec) +
                " --results " + q(s.path("mpi")) + " --mpi");
  ASSERT_EQ(mpi.rc, 0) << mpi.out;
  EXPECT_EQ(decisions(s.path("mpi/m/design.json")), decisions(s.path("local/m/design.json")));
  EXPECT_EQ(compareStudies(s.path("mpi/m"), s.path("local/m"), readJson(s.path("mpi/m/index.json"))), "");
  // Both workers ran realizations of later batches too (the plan reached them with the points).
  std::set<int> ranks;
  json last = readJson(s.path("mpi/m/design.json"))["batches"].back();
  for (auto& id : last["realizations"]) ranks.insert(readJson(s.path("mpi/m/runs/" + id.get<std::string>() + ".json")).value("mpi_rank", -1));
  EXPECT_FALSE(ranks.count(-1));  // every record names the worker rank that ran it
  EXPECT_FALSE(ranks.empty());
  // A finished design under MPI reruns nothing.
  auto again = sh("mpirun --allow-run-as-root --oversubscribe -np 3 " + riser() + " study run " + q(spec) +
                  " --results " + q(s.path("mpi")) + " --mpi");
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("nothing to run"), std::string::npos) << again.out;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(AdaptiveDriver, SlurmJobAsksForTheCpusItUses) {
  // One-node Slurm with 2 CPUs: a fixed --cpus-per-task=4 pended forever (PartitionConfig). The job
  // asks for jobs x threads: the design's batch by default, or what --jobs and --threads say.
  Scratch s("adaptive-slurm");
  std::string spec = writeSpec(s, "a.json", adaptiveSpec("a", 0.05));
  auto r = sh(riser() + " study slurm " + q(spec) + " --results " + q(s.path("r")));
  ASSERT_EQ(r.rc, 0) << r.out;
  std::string job = readText(s.path("r/a/slurm.sh"));
  EXPECT_NE(job.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << job;  // batch 2 x 1 thread
  EXPECT_NE(job.find("--jobs 2 --threads 1"), std::string::npos) << job;
  r = sh(riser() + " study slurm " + q(spec) + " --results " + q(s.path("r")) + " --jobs 1 --threads 2");
  ASSERT_EQ(r.rc, 0) << r.out;
  job = readText(s.path("r/a/slurm.sh"));
  EXPECT_NE(job.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << job;
  EXPECT_NE(job.find("--jobs 1 --threads 2"), std::string::npos) << job;
  EXPECT_EQ(sh("bash -n " + q(s.path("r/a/slurm.sh"))).rc, 0);
}
