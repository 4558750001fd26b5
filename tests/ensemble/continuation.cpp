// Continuation (docs/ENSEMBLE.md, "Continuation"): a realization that is not developed at run.t_end
// is continued from its end checkpoint in steps, each re-checked on a window of the study's length
// ending at the new end, up to developed.extend_to. The result must be bitwise the realization run
// straight to its final end, in every backend, and a kill anywhere loses no finished segment.
#include <gtest/gtest.h>

#include "Support.hpp"

using namespace ens_test;

namespace {

// The tiny riser fills for its whole run, so the developed check always fails (accumulating):
// every realization is continued to the cap.
json continuedSpec(const std::string& name, double t_end, double cap, double step, int seeds) {
  json spec = tinySpec(name, t_end, {5.0}, seeds, 21);
  spec["developed"]["extend_to"] = cap;
  spec["developed"]["extend_step"] = step;
  return spec;
}

// The realization `r` of index `idx` run straight to `t_end` by `riser run`, into `out`.
std::string runStraight(const std::string& dir, const json& r, double t_end, const std::string& out) {
  json rec = readJson(dir + "/runs/" + r["id"].get<std::string>() + ".json");
  json scene = rec["scene"];
  scene["run"]["t_end"] = t_end;
  std::string sceneFile = out + ".scene.json";
  std::ofstream(sceneFile) << scene.dump();
  auto res = sh(riser() + " run " + q(sceneFile) + " --seed " + std::to_string(rec["seed"].get<std::uint64_t>()) +
                " --out " + q(out) + " --quiet");
  return res.rc == 0 ? "" : res.out;
}

std::string logOf(const std::string& dir, const json& r) {
  std::ifstream in(dir + "/runs/" + r["id"].get<std::string>() + ".log");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

// Pool backend: every realization ends at the cap through the steps 0.1 -> 0.2 -> 0.3 -> 0.35,
// equals the straight run to 0.35 s bitwise, and the index and the record say where its window is.
TEST(Continuation, UndevelopedRunsAreContinuedToTheCapBitwiseAsOneRun) {
  Scratch s("cont");
  std::string spec = writeSpec(s, "c.json", continuedSpec("c", 0.1, 0.35, 0.1, 2));
  auto r = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("res")) + " --jobs 2 --quiet");
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string dir = s.path("res/c");
  json idx = readJson(dir + "/index.json");
  ASSERT_EQ(idx["counts"]["done"], 2) << idx.dump(1);
  for (auto& rz : idx["realizations"]) {
    EXPECT_DOUBLE_EQ(rz["t_end"].get<double>(), 0.35) << rz.dump();
    // The window keeps the study's length (t_end - t_discard = 0.1 s) and ends at the run's end.
    EXPECT_DOUBLE_EQ(rz["t_discard"].get<double>(), 0.25) << rz.dump();
    EXPECT_NE(rz["result_hash"], rz["scene_hash"]);
    json rec = readJson(dir + "/runs/" + rz["id"].get<std::string>() + ".json");
    EXPECT_EQ(rec["extension"]["extend_to"], 0.35) << rec.dump();
    EXPECT_EQ(rec["t_end"], 0.35) << rec.dump();
    std::string log = logOf(dir, rz);
    for (const char* end : {"t_end 0.1 s", "t_end 0.2 s", "t_end 0.3 s", "t_end 0.35 s"})
      EXPECT_NE(log.find(end), std::string::npos) << end << " in\n" << log;
    EXPECT_NE(log.find("starting at step 0"), std::string::npos) << log;
    std::string straight = s.path(rz["id"].get<std::string>() + ".straight.h5");
    ASSERT_EQ(runStraight(dir, rz, 0.35, straight), "");
    EXPECT_EQ(compareDatasets(dir + "/" + rz["path"].get<std::string>(), straight), "");
    // Only the final result stays: no segment, checkpoint or rule file is left beside it.
    for (const char* ext : {".seg.h5", ".seg.h5.ckpt", ".seg.h5.ckpt.next", ".extend.json", ".seg.xmf"})
      EXPECT_FALSE(fs::exists(dir + "/runs/" + rz["id"].get<std::string>() + ext)) << ext;
    EXPECT_TRUE(fs::exists(dir + "/runs/" + rz["id"].get<std::string>() + ".xmf"));
  }
  // The analysis reads the continued files on their own windows and counts them dense.
  auto a = sh(riser() + " analyze " + q(spec) + " --results " + q(s.path("res")));
  ASSERT_EQ(a.rc, 0) << a.out;
  json rep = readJson(dir + "/report/report.json");
  ASSERT_TRUE(rep.is_object()) << a.out;
  int dense = 0;
  for (auto& e : rep["realizations"]) {
    EXPECT_DOUBLE_EQ(e["t_end"].get<double>(), 0.35) << e.dump();
    if (e["outcome"] == "dense") ++dense;
  }
  EXPECT_EQ(dense, 2) << rep["realizations"].dump(1);
  EXPECT_EQ(rep["counts"]["continued"], 2);
  EXPECT_NEAR(rep["counts"]["continued_seconds"].get<double>(), 2 * 0.25, 1e-9);
  // A second run finds everything final and runs nothing.
  auto again = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("res")) + " --jobs 2");
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_EQ(again.out.find("realizations with"), std::string::npos) << again.out;
}

// A realization developed at run.t_end is final there: the loosened check passes the tiny riser.
TEST(Continuation, DevelopedAtTheProtocolEndIsNotContinued) {
  Scratch s("cont-dev");
  json spec = continuedSpec("d", 0.1, 0.3, 0.1, 1);
  spec["analysis"] = {{"developed_check",
                       {{"min_particles_per_cell", 0.0}, {"stationarity_z", 1e9}, {"max_accumulation", 1.0},
                        {"max_bottom_outflow", 1.0}}}};
  std::string path = writeSpec(s, "d.json", spec);
  auto r = sh(riser() + " study run " + q(path) + " --results " + q(s.path("res")) + " --quiet");
  ASSERT_EQ(r.rc, 0) << r.out;
  json idx = readJson(s.path("res/d/index.json"));
  ASSERT_EQ(idx["counts"]["done"], 1) << idx.dump(1);
  auto& rz = idx["realizations"][0];
  EXPECT_DOUBLE_EQ(rz["t_end"].get<double>(), 0.1);
  EXPECT_FALSE(rz.contains("t_discard")) << rz.dump();
  EXPECT_NE(logOf(s.path("res/d"), rz).find("t_end 0.1 s, window from 0.0 s: developed"), std::string::npos)
      << logOf(s.path("res/d"), rz);
}

// SIGKILL to the runner while realizations are being continued: the next run continues each from
// its last complete segment (its log says so, nothing before it runs again), and the results equal
// an uninterrupted study's bitwise.
TEST(Continuation, KilledDuringAContinuationResumesFromTheLastSegment) {
  Scratch s("cont-kill");
  std::string spec = writeSpec(s, "k.json", continuedSpec("k", 0.15, 0.75, 0.15, 2));
  const std::string killed = s.path("killed"), runs = killed + "/k/runs";
  pid_t pid = spawn({RISER_BIN, "study", "run", spec, "--results", killed, "--jobs", "2"}, s.path("killed.log"));
  ASSERT_GT(pid, 0);
  // Until the first segment's end checkpoint is there, then kill outright.
  const auto t0 = std::chrono::steady_clock::now();
  while (countFiles(runs, ".seg.h5.ckpt") == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int ws = 0;
  ::waitpid(pid, &ws, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(WIFSIGNALED(ws));
  json mid = json::parse(sh(riser() + " study status " + q(spec) + " --results " + q(killed) + " --json").out);
  ASSERT_LT(mid["counts"]["done"].get<int>(), 2) << "the kill came too late to test anything";
  std::set<std::string> resumable;
  for (auto& e : fs::directory_iterator(runs)) {
    std::string f = e.path().filename().string();
    if (f.size() > 13 && f.substr(f.size() - 12) == ".seg.h5.ckpt") resumable.insert(f.substr(0, 16));
  }
  ASSERT_FALSE(resumable.empty());

  auto resume = sh(riser() + " study run " + q(spec) + " --results " + q(killed) + " --jobs 2 --quiet");
  ASSERT_EQ(resume.rc, 0) << resume.out;
  json idx = readJson(killed + "/k/index.json");
  ASSERT_EQ(idx["counts"]["done"], 2);
  for (auto& rz : idx["realizations"]) {
    if (!resumable.count(rz["id"].get<std::string>())) continue;
    std::string log = logOf(killed + "/k", rz);
    EXPECT_NE(log.find("from its end checkpoint"), std::string::npos) << log;
    EXPECT_EQ(log.find("starting at step 0"), std::string::npos) << log;
  }
  auto ref = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("clean")) + " --jobs 2 --quiet");
  ASSERT_EQ(ref.rc, 0) << ref.out;
  EXPECT_EQ(compareStudies(killed + "/k", s.path("clean/k"), idx), "");
}

// A study run before continuations (extend_to = run.t_end), then asked to continue: the results it
// has are handed to the children, which continue them (no checkpoint: from step 0 straight to the
// next end); the make backend gives the pool's results bitwise.
TEST(Continuation, EarlierResultsAreContinuedAndMakeEqualsThePool) {
  Scratch s("cont-make");
  json spec = continuedSpec("m", 0.1, 0.1, 0.1, 2);
  std::string path = writeSpec(s, "m.json", spec);
  auto first = sh(riser() + " study run " + q(path) + " --results " + q(s.path("make")) + " --jobs 2 --quiet");
  ASSERT_EQ(first.rc, 0) << first.out;
  json idx0 = readJson(s.path("make/m/index.json"));
  EXPECT_DOUBLE_EQ(idx0["realizations"][0]["t_end"].get<double>(), 0.1);

  spec["developed"]["extend_to"] = 0.2;
  writeSpec(s, "m.json", spec);
  std::string mk = s.path("Makefile.studies");
  std::ofstream(mk) << "BUILD_DIR=build\nRISER=" << RISER_BIN << "\ninclude " << RISER_SOURCE_DIR
                    << "/Makefile.studies.inc\n";
  auto viaMake = sh("cd " + q(s.dir.string()) + " && make -f " + q(mk) + " study STUDY=" + q(path) +
                    " RESULTS=" + q(s.path("make")) + " -j2");
  ASSERT_EQ(viaMake.rc, 0) << viaMake.out;
  json idx = readJson(s.path("make/m/index.json"));
  ASSERT_EQ(idx["counts"]["done"], 2) << idx.dump(1);
  for (auto& rz : idx["realizations"]) {
    EXPECT_DOUBLE_EQ(rz["t_end"].get<double>(), 0.2) << rz.dump();
    EXPECT_NE(logOf(s.path("make/m"), rz).find("without its end checkpoint"), std::string::npos)
        << logOf(s.path("make/m"), rz);
  }
  auto pool = sh(riser() + " study run " + q(path) + " --results " + q(s.path("pool")) + " --jobs 2 --quiet");
  ASSERT_EQ(pool.rc, 0) << pool.out;
  EXPECT_EQ(compareStudies(s.path("make/m"), s.path("pool/m"), idx), "");
}

// A cap below the protocol's end is refused by name before anything runs.
TEST(Continuation, CapBelowTheRunsEndIsRefused) {
  Scratch s("cont-bad");
  std::string path = writeSpec(s, "b.json", continuedSpec("b", 0.1, 0.05, 0.1, 1));
  auto r = sh(riser() + " study run " + q(path) + " --results " + q(s.path("res")));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("/developed/extend_to: expected at least run.t_end"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(s.path("res/b/runs")));
}

// The MPI backend continues as the pool does (its ranks run realizations through the same launch).
TEST(Continuation, MpiEqualsThePoolBitwise) {
  if (sh("command -v mpirun").rc != 0) GTEST_SKIP() << "mpirun not found (install openmpi-bin)";
  Scratch s("cont-mpi");
  std::string spec = writeSpec(s, "p.json", continuedSpec("p", 0.1, 0.2, 0.1, 2));
  auto m = sh("mpirun --allow-run-as-root --oversubscribe -np 2 " + riser() + " study run " + q(spec) + " --results " +
              q(s.path("mpi")) + " --mpi --quiet");
  ASSERT_EQ(m.rc, 0) << m.out;
  auto p = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("pool")) + " --jobs 2 --quiet");
  ASSERT_EQ(p.rc, 0) << p.out;
  json idx = readJson(s.path("mpi/p/index.json"));
  ASSERT_EQ(idx["counts"]["done"], 2) << idx.dump(1);
  for (auto& rz : idx["realizations"]) EXPECT_DOUBLE_EQ(rz["t_end"].get<double>(), 0.2);
  EXPECT_EQ(compareStudies(s.path("mpi/p"), s.path("pool/p"), idx), "");
}
