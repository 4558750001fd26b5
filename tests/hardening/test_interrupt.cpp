// Interrupted work: SIGINT/SIGTERM during `riser run` write a checkpoint and exit with
// 128+signal leaving only FILE.h5.part; resuming gives the uninterrupted datasets bitwise;
// SIGKILL leaves nothing that counts as finished. Studies: killing the make backend (the whole
// process group) or one `riser run` child of the local pool, then re-running, completes
// everything with nothing lost or duplicated and results bitwise equal to an uninterrupted study.
// (tests/ensemble/kill.cpp covers SIGKILL of the local pool runner itself.)
#include <gtest/gtest.h>

#include <dirent.h>

#include "Hardening.hpp"

using namespace hard_test;

namespace {

// The paper's riser on a coarse grid: a few seconds of work (t_end = 2 s would take ~25 s on
// this machine under load; 0.6 s keeps the same code paths).
const std::vector<std::string> kScene = {"paper", "--seed", "5", "--set", "run.t_end=0.6", "--set", "geometry.cells=[10,50]",
                                         "--quiet"};
constexpr std::int64_t kSteps = 1200;  // 0.6 s / 5e-4 s

std::vector<std::string> runArgv(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {RISER_BIN, "run"};
  a.insert(a.end(), kScene.begin(), kScene.end());
  a.push_back("--out");
  a.push_back(out);
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

std::int64_t h5IntAttribute(const std::string& path, const char* name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return -1;
  std::int64_t v = -1;
  if (H5Aexists(f, name) > 0) {
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_INT64, &v);
    H5Aclose(a);
  }
  H5Fclose(f);
  return v;
}

//! One uninterrupted run, shared by the tests of this file (and its wall time, to aim signals).
struct Reference {
  Scratch scratch{"hard-int-ref"};
  std::string file = scratch.path("ref.h5");
  double seconds = 0;
  bool ok = false;
  Reference() {
    auto t0 = std::chrono::steady_clock::now();
    ok = runWithLimits(runArgv(file), scratch.path("ref.log")) == 0;
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};
Reference& reference() {
  static Reference r;
  return r;
}

//! Starts the run, waits until it is well under way (its .part exists and about half of the
//! reference's wall time has passed), sends `sig`, and returns the wait status.
int interruptRun(const std::string& out, int sig, const std::vector<std::string>& extra, const std::string& log) {
  pid_t pid = spawn(runArgv(out, extra), log);
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(waitFor([&] { return fs::exists(out + ".part"); }, 60)) << "the run never created " << out << ".part";
  double aim = std::max(0.3, 0.5 * reference().seconds);
  waitFor([&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= aim; }, aim + 1);
  ::kill(pid, sig);
  int ws = 0;
  ::waitpid(pid, &ws, 0);
  return ws;
}

void expectEqualToReference(const std::string& file) {
  auto mine = datasetBytes(file), ref = datasetBytes(reference().file);
  for (const char* must : {"/series/time", "/series/injected", "/series/kinetic_energy", "/fields/solid_fraction",
                           "/fields/time", "/particles/final/y", "/particles/final/wz"}) {
    EXPECT_TRUE(ref.count(must)) << "reference lacks " << must;
    EXPECT_TRUE(mine.count(must)) << file << " lacks " << must;
  }
  EXPECT_GT(ref["/particles/final/y"].size(), 1000u) << "too few particles for the comparison to mean much";
  EXPECT_EQ(compareDatasets(file, reference().file), "");
}

void interruptAndResume(int sig) {
  ASSERT_TRUE(reference().ok) << readFile(reference().scratch.path("ref.log"));
  Scratch s("hard-int-" + std::to_string(sig));
  std::string out = s.path("x.h5"), ckpt = out + ".ckpt";
  int ws = interruptRun(out, sig, {}, s.path("run.log"));
  std::string log = readFile(s.path("run.log"));
  ASSERT_TRUE(WIFEXITED(ws)) << "killed by signal " << (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0) << ": " << log;
  ASSERT_EQ(WEXITSTATUS(ws), 128 + sig) << "the run finished before the signal, or failed: " << log;
  EXPECT_NE(log.find("checkpoint written to " + ckpt), std::string::npos) << log;
  EXPECT_NE(log.find("riser run --resume " + ckpt), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out)) << "an interrupted run must not leave FILE.h5";
  ASSERT_TRUE(fs::exists(out + ".part"));
  EXPECT_EQ(h5Status(out + ".part"), "interrupted");
  ASSERT_TRUE(fs::exists(ckpt));
  EXPECT_FALSE(fs::exists(ckpt + ".tmp"));
  std::int64_t step = h5IntAttribute(ckpt, "step");
  EXPECT_GT(step, 0);
  EXPECT_LT(step, kSteps) << "the checkpoint is at the end: nothing left to resume";

  std::string resumed = s.path("resumed.h5");
  int rc = runWithLimits({RISER_BIN, "run", "--resume", ckpt, "--out", resumed, "--quiet"}, s.path("resume.log"));
  ASSERT_EQ(rc, 0) << readFile(s.path("resume.log"));
  EXPECT_EQ(h5Status(resumed), "complete");
  EXPECT_EQ(h5IntAttribute(resumed, "steps"), kSteps);
  expectEqualToReference(resumed);
}

}  // namespace

TEST(Interrupt, SigintWritesCheckpointAndResumesBitwise) { interruptAndResume(SIGINT); }

TEST(Interrupt, SigtermWritesCheckpointAndResumesBitwise) { interruptAndResume(SIGTERM); }

TEST(Interrupt, SigkillLeavesNothingFinishedAndThePeriodicCheckpointResumes) {
  ASSERT_TRUE(reference().ok);
  Scratch s("hard-int-kill");
  std::string out = s.path("x.h5"), ckpt = out + ".ckpt";
  // Periodic checkpoints every 0.05 s (does not change the physics: compared with the reference).
  int ws = interruptRun(out, SIGKILL, {"--set", "output.checkpoint_interval=0.05"}, s.path("run.log"));
  ASSERT_TRUE(WIFSIGNALED(ws) && WTERMSIG(ws) == SIGKILL) << readFile(s.path("run.log"));
  EXPECT_FALSE(fs::exists(out)) << "a killed run must not leave FILE.h5";
  EXPECT_FALSE(fs::exists(out + ".failed"));
  if (fs::exists(out + ".part")) {
    EXPECT_NE(h5Status(out + ".part"), "complete");
  }
  ASSERT_TRUE(fs::exists(ckpt)) << "no periodic checkpoint before the kill";
  std::int64_t step = h5IntAttribute(ckpt, "step");
  EXPECT_GT(step, 0);
  EXPECT_LT(step, kSteps);
  EXPECT_EQ(step % 100, 0) << "a periodic checkpoint is at a multiple of 0.05 s / dt";
  std::string resumed = s.path("resumed.h5");
  int rc = runWithLimits({RISER_BIN, "run", "--resume", ckpt, "--out", resumed, "--quiet"}, s.path("resume.log"));
  ASSERT_EQ(rc, 0) << readFile(s.path("resume.log"));
  expectEqualToReference(resumed);
}

// ---- studies -------------------------------------------------------------------------------

namespace {

//! Pids of live processes whose command line contains every one of `needles`.
std::vector<pid_t> processesWith(const std::vector<std::string>& needles) {
  std::vector<pid_t> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    char* end = nullptr;
    long pid = std::strtol(e->d_name, &end, 10);
    if (*end || pid <= 0 || pid == ::getpid()) continue;
    std::string cmd = readFile("/proc/" + std::string(e->d_name) + "/cmdline");
    std::string stat = readFile("/proc/" + std::string(e->d_name) + "/stat");
    auto close = stat.rfind(')');
    if (close != std::string::npos && close + 2 < stat.size() && stat[close + 2] == 'Z') continue;
    for (auto& c : cmd)
      if (c == '\0') c = ' ';
    bool all = !cmd.empty();
    for (auto& n : needles) all = all && cmd.find(n) != std::string::npos;
    if (all) out.push_back(static_cast<pid_t>(pid));
  }
  ::closedir(d);
  return out;
}

json studyStatus(const std::string& spec, const std::string& results) {
  auto r = sh(riser() + " study status " + q(spec) + " --results " + q(results) + " --json 2>/dev/null");
  try {
    return json::parse(r.out);
  } catch (...) {
    ADD_FAILURE() << r.out;
    return json::object();
  }
}

//! Nothing lost, nothing duplicated: every planned realization done exactly once, one .h5 each,
//! no partial files, attempt counts as expected.
void expectCompleteAndUnique(const std::string& spec, const std::string& results, const std::string& name, int n) {
  json st = studyStatus(spec, results);
  EXPECT_EQ(st["counts"]["done"], n) << st["counts"].dump();
  std::set<std::string> ids;
  for (auto& r : st["realizations"]) ids.insert(r["id"].get<std::string>());
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(n));
  std::string runs = results + "/" + name + "/runs";
  EXPECT_EQ(countFiles(runs, ".h5"), static_cast<std::size_t>(n));
  EXPECT_EQ(countFiles(runs, ".part"), 0u);
  EXPECT_EQ(countFiles(runs, ".h5.failed"), 0u);
  for (auto& id : ids) EXPECT_TRUE(fs::exists(runs + "/" + id + ".h5")) << id;
}

}  // namespace

TEST(Interrupt, KilledMakeBackendResumesWithNothingLostOrDuplicated) {
  Scratch s("hard-make-kill");
  std::string spec = writeSpec(s, "mk.json", tinySpec("mk", 0.15, {5.0, 8.0}, 4, 9));
  std::string front = s.path("Makefile.studies");
  std::ofstream(front) << "BUILD_DIR=build\nRISER=" << RISER_BIN << "\ninclude " << RISER_SOURCE_DIR
                       << "/Makefile.studies.inc\n";
  std::string killed = s.path("killed"), clean = s.path("clean");
  std::string makeCmd = "make --no-print-directory -f " + q(front) + " study STUDY=" + q(spec) + " RESULTS=";

  // make in its own process group, as a terminal job would be; kill the whole group (make, its
  // sub-make, every `riser study exec` and their `riser run` children) at once.
  pid_t pid = fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    std::FILE* f = std::freopen(s.path("make.log").c_str(), "w", stdout);
    (void)f;
    dup2(1, 2);
    execl("/bin/sh", "sh", "-c", (makeCmd + q(killed) + " -j2").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ::setpgid(pid, pid);
  bool some = waitFor([&] { return countFiles(killed + "/mk/runs", ".h5") >= 2; }, 120);
  ::kill(-pid, SIGKILL);
  int ws = 0;
  ::waitpid(pid, &ws, 0);
  ASSERT_TRUE(some) << readFile(s.path("make.log"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(processesWith({"--out " + killed}).empty()) << "a riser run outlived the killed make";

  json st = studyStatus(spec, killed);
  int done = st["counts"]["done"], missing = st["counts"]["missing"];
  EXPECT_LT(done, 8) << "the kill came too late to test anything";
  EXPECT_EQ(done + missing, 8) << st["counts"].dump();  // killed ones read as missing, not running or failed
  for (auto& r : st["realizations"])
    if (r["status"] == "done") {
      EXPECT_EQ(h5Status(killed + "/mk/" + r["path"].get<std::string>()), "complete");
    }

  auto again = sh("cd " + q(s.dir.string()) + " && " + makeCmd + q(killed) + " -j2");
  ASSERT_EQ(again.rc, 0) << again.out;
  // Exactly the missing ones ran again.
  EXPECT_EQ(linesWith(again.out, " study exec ").size(), static_cast<std::size_t>(8 - done)) << again.out;
  expectCompleteAndUnique(spec, killed, "mk", 8);
  auto ref = sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 2");
  ASSERT_EQ(ref.rc, 0) << ref.out;
  EXPECT_EQ(compareStudies(killed + "/mk", clean + "/mk", readJson(killed + "/mk/index.json")), "");
  // A third make runs nothing.
  auto third = sh("cd " + q(s.dir.string()) + " && " + makeCmd + q(killed) + " -j2");
  EXPECT_EQ(third.rc, 0) << third.out;
  EXPECT_EQ(linesWith(third.out, " study exec ").size(), 0u) << third.out;
}

TEST(Interrupt, KilledRunChildIsRecordedFailedAndRetriedToBitwiseEqualResults) {
  Scratch s("hard-child-kill");
  // Longer realizations (0.3 s of simulated time) so that one is surely caught running.
  std::string spec = writeSpec(s, "ch.json", tinySpec("ch", 0.3, {5.0}, 4, 13));
  std::string killed = s.path("killed"), clean = s.path("clean");
  pid_t runner = spawn({RISER_BIN, "study", "run", spec, "--results", killed, "--jobs", "2"}, s.path("runner.log"));
  std::vector<pid_t> child;
  bool found = waitFor([&] { return !(child = processesWith({" run ", "--out " + killed + "/ch/runs/"})).empty(); }, 60, 2);
  ASSERT_TRUE(found) << "no riser run child seen";
  std::string victimCmd = readFile("/proc/" + std::to_string(child[0]) + "/cmdline");
  ::kill(child[0], SIGKILL);
  int ws = 0;
  ::waitpid(runner, &ws, 0);
  std::string log = readFile(s.path("runner.log"));
  ASSERT_TRUE(WIFEXITED(ws)) << log;
  EXPECT_EQ(WEXITSTATUS(ws), 1) << "a realization failed: exit 1; " << log;

  json st = studyStatus(spec, killed);
  EXPECT_EQ(st["counts"]["failed"], 1) << st.dump();
  EXPECT_EQ(st["counts"]["done"], 3) << st.dump();
  std::string failedId;
  for (auto& r : st["realizations"])
    if (r["status"] == "failed") {
      failedId = r["id"];
      EXPECT_NE(victimCmd.find(failedId), std::string::npos) << "the killed child ran " << failedId;
      std::string err = r.value("error", "");
      EXPECT_TRUE(err.find("signal 9") != std::string::npos || err.find("SIGKILL") != std::string::npos ||
                  err.find("Killed") != std::string::npos || err.find("137") != std::string::npos)
          << "the error should say it was killed: " << err;
    }
  ASSERT_FALSE(failedId.empty());
  EXPECT_FALSE(fs::exists(killed + "/ch/runs/" + failedId + ".h5"));

  // Without --retry-failed nothing runs and the failure stays reported; with it, it completes.
  auto plain = sh(riser() + " study run " + q(spec) + " --results " + q(killed) + " --jobs 2");
  EXPECT_EQ(plain.rc, 1) << plain.out;
  EXPECT_NE(plain.out.find(failedId), std::string::npos) << plain.out;
  auto retry = sh(riser() + " study run " + q(spec) + " --results " + q(killed) + " --jobs 2 --retry-failed");
  ASSERT_EQ(retry.rc, 0) << retry.out;
  EXPECT_NE(retry.out.find("running 1 of 4"), std::string::npos) << retry.out;
  expectCompleteAndUnique(spec, killed, "ch", 4);
  json rec = readJson(killed + "/ch/runs/" + failedId + ".json");
  EXPECT_EQ(rec["attempt"], 2) << rec.dump();
  EXPECT_TRUE(rec.contains("previous_error")) << rec.dump();

  auto ref = sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 2");
  ASSERT_EQ(ref.rc, 0) << ref.out;
  EXPECT_EQ(compareStudies(killed + "/ch", clean + "/ch", readJson(killed + "/ch/index.json")), "");
}
