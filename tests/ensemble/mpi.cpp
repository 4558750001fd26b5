// MPI backend: a manager rank and two workers complete a 12-realization study bitwise equal to
// the local runner's; a killed MPI job resumes to the same results.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "Support.hpp"

using namespace ens_test;

namespace {
std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(Mpi, ThreeRanksEqualTheLocalRunnerBitwise) {
  if (sh("command -v mpirun").rc != 0) GTEST_SKIP() << "mpirun not found (install openmpi-bin)";
  Scratch s("mpi");
  std::string spec = writeSpec(s, "p.json", tinySpec("p", 0.02, {5.0, 6.0, 8.0}, 4, 99));
  std::string mpi = s.path("mpi"), local = s.path("local");
  auto r = sh("mpirun --allow-run-as-root --oversubscribe -np 3 " + riser() + " study run " + q(spec) + " --results " +
              q(mpi) + " --mpi");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("on 2 MPI workers"), std::string::npos) << r.out;
  json idx = readJson(mpi + "/p/index.json");
  ASSERT_TRUE(idx.is_object()) << r.out;
  EXPECT_EQ(idx["realizations"].size(), 12u);
  EXPECT_EQ(idx["counts"]["done"], 12) << r.out;
  // Both workers took part (dynamic hand-out; each record names the rank that ran it).
  std::set<int> ranks;
  for (auto& rz : idx["realizations"]) {
    json rec = readJson(mpi + "/p/runs/" + rz["id"].get<std::string>() + ".json");
    EXPECT_EQ(rec["status"], "done");
    ranks.insert(rec.value("mpi_rank", -1));
  }
  EXPECT_EQ(ranks, (std::set<int>{1, 2}));

  auto loc = sh(riser() + " study run " + q(spec) + " --results " + q(local) + " --jobs 2");
  ASSERT_EQ(loc.rc, 0) << loc.out;
  EXPECT_EQ(compareStudies(mpi + "/p", local + "/p", idx), "");

  // Rerunning under MPI finds nothing to do.
  auto again = sh("mpirun --allow-run-as-root --oversubscribe -np 3 " + riser() + " study run " + q(spec) +
                  " --results " + q(mpi) + " --mpi");
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("running 0 of 12"), std::string::npos) << again.out;
}

TEST(Mpi, BadSpecIsExit2OnEveryRankAndPrintedOnce) {
  if (sh("command -v mpirun").rc != 0) GTEST_SKIP() << "mpirun not found (install openmpi-bin)";
  Scratch s("mpibad");
  json spec = tinySpec("pb", 0.02, {5.0}, 1);
  spec["grid"]["particles.restitution"] = {1.5};
  std::string path = writeSpec(s, "pb.json", spec);
  auto r = sh("mpirun --allow-run-as-root --oversubscribe -np 2 " + riser() + " study run " + q(path) + " --results " +
              q(s.path("res")) + " --mpi");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_EQ(linesWith(r.out, "/grid/particles.restitution/0: expected a number in [0, 1]").size(), 1u) << r.out;
  EXPECT_FALSE(fs::exists(s.path("res")));
}

// The MPI job killed outright (SIGKILL to mpirun's process group, as a batch system does at its
// time limit): the ranks lose their daemon and exit, their `riser run` children die with them
// (PR_SET_PDEATHSIG), and no realization is left counted that is not complete. A second mpirun
// runs exactly the missing ones; nothing is run twice or left duplicated, and every dataset is
// bitwise equal to an uninterrupted study's.
TEST(Mpi, KilledMpiJobResumesToBitwiseEqualResults) {
  if (sh("command -v mpirun").rc != 0) GTEST_SKIP() << "mpirun not found (install openmpi-bin)";
  Scratch s("mpikill");
  std::string spec = writeSpec(s, "mk.json", tinySpec("mk", 0.1, {5.0, 6.0, 8.0}, 4, 17));
  std::string killed = s.path("killed"), clean = s.path("clean");
  const std::string runs = killed + "/mk/runs";

  // mpirun in its own process group (the ranks get their own groups from mpirun).
  std::string log = s.path("killed.log");
  pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    std::FILE* f = std::freopen(log.c_str(), "w", stderr);
    (void)f;
    dup2(2, 1);
    std::vector<std::string> args = {"mpirun", "--allow-run-as-root", "--oversubscribe", "-np", "3", RISER_BIN,
                                     "study",  "run", spec, "--results", killed, "--mpi"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  setpgid(pid, pid);  // also from the parent, so the group exists before the kill whatever the race
  auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60) && countFiles(runs, ".h5") < 3)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(::kill(-pid, SIGKILL), 0);
  int ws = 0;
  ::waitpid(pid, &ws, 0);
  ASSERT_TRUE(WIFSIGNALED(ws)) << readFile(log);
  // No rank and no `riser run` of this study survives the job ([-] keeps pgrep from matching
  // the shell that runs it).
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {
    gone = sh("pgrep -f -- " + q("[-]-results " + killed)).rc == 1 && sh("pgrep -f -- " + q("[-]-out " + runs)).rc == 1;
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(gone) << sh("ps -eo pid,ppid,pgid,stat,args | grep " + q(killed) + " | grep -v grep").out;

  json idx = json::parse(sh(riser() + " study status " + q(spec) + " --results " + q(killed) + " --json 2>/dev/null").out);
  int n_done = idx["counts"]["done"], n_missing = idx["counts"]["missing"];
  EXPECT_GE(n_done, 1) << idx["counts"].dump();
  EXPECT_LT(n_done, 12) << "the kill came too late to test anything: " << readFile(log);
  EXPECT_EQ(n_done + n_missing, 12) << idx["counts"].dump();  // killed ones are missing, not running or failed
  std::printf("MPI job killed with %d of 12 realizations done\n", n_done);
  std::map<std::string, std::string> doneBefore;                // id -> bytes of its result
  for (auto& rz : idx["realizations"]) {
    std::string id = rz["id"];
    if (rz["status"] == "done") {
      doneBefore[id] = readFile(runs + "/" + id + ".h5");
      EXPECT_FALSE(fs::exists(runs + "/" + id + ".h5.part")) << id;
    }
  }

  auto mpirun = "mpirun --allow-run-as-root --oversubscribe -np 3 " + riser() + " study run " + q(spec) + " --results " +
                q(killed) + " --mpi";
  auto resume = sh(mpirun);
  ASSERT_EQ(resume.rc, 0) << resume.out;
  EXPECT_NE(resume.out.find("running " + std::to_string(12 - n_done) + " of 12"), std::string::npos) << resume.out;

  // Nothing duplicated: one result per realization and nothing else; what was done before the
  // kill was not run again (same bytes, attempt 1); the others ran once more after it.
  json final_idx = readJson(killed + "/mk/index.json");
  ASSERT_TRUE(final_idx.is_object()) << resume.out;
  EXPECT_EQ(final_idx["counts"]["done"], 12) << resume.out;
  EXPECT_EQ(countFiles(runs, ".h5"), 12u);
  for (const char* junk : {".part", ".failed", ".rejected", ".scene.json"}) EXPECT_EQ(countFiles(runs, junk), 0u) << junk;
  for (auto& rz : final_idx["realizations"]) {
    std::string id = rz["id"];
    json rec = readJson(runs + "/" + id + ".json");
    EXPECT_EQ(rec["status"], "done") << id;
    if (doneBefore.count(id)) {
      EXPECT_EQ(readFile(runs + "/" + id + ".h5"), doneBefore[id]) << id << " was rerun";
      EXPECT_EQ(rec["attempt"], 1) << id;
    } else {
      EXPECT_GE(rec.value("mpi_rank", -1), 1) << id;
    }
  }
  auto again = sh(mpirun);
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("running 0 of 12"), std::string::npos) << again.out;

  auto ref = sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 2");
  ASSERT_EQ(ref.rc, 0) << ref.out;
  EXPECT_EQ(compareStudies(killed + "/mk", clean + "/mk", final_idx), "");
  // Not vacuous: the files hold datasets, and two seeds differ.
  std::string a = killed + "/mk/" + final_idx["realizations"][0]["path"].get<std::string>();
  std::string b = killed + "/mk/" + final_idx["realizations"][1]["path"].get<std::string>();
  EXPECT_GT(datasetBytes(a).size(), 10u);
  EXPECT_NE(compareDatasets(a, b), "");
}
