// Checkpoint and resume: run to T, checkpoint, resume to 2T equals an uninterrupted 2T
// run bitwise, for every dataset (docs/VERIFICATION.md "Whole riser: Resume").
#include <gtest/gtest.h>

#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "support_compare.hpp"
#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {
void checkResume(const std::vector<std::string>& sets, double half) {
  TempDir dir;
  char buf[64];
  std::snprintf(buf, sizeof buf, "run.t_end=%.17g", half);
  std::vector<std::string> first = sets, full = sets;
  first.push_back(buf);
  std::snprintf(buf, sizeof buf, "run.t_end=%.17g", 2 * half);
  full.push_back(buf);
  std::string fullOut = runToFile(dir, "full.h5", scene("paper", full), 77);
  RunOptions opt;
  opt.checkpoint = dir.file("half.ckpt");
  opt.checkpointAtEnd = true;
  runToFile(dir, "half.h5", scene("paper", first), 77, opt);
  ASSERT_TRUE(std::filesystem::exists(opt.checkpoint));
  RunOptions ropt;
  ropt.out = dir.file("resumed.h5");
  ropt.progress = false;
  ropt.handleSignals = false;
  RunResult r = resumeRun(opt.checkpoint, {buf}, ropt);
  ASSERT_EQ(r.status, RunResult::Status::Complete) << r.message;
  int n = expectSameDatasets(fullOut, ropt.out);
  EXPECT_GE(n, 25);
}
}  // namespace

// The paper's riser (two-way SIMPLE gas, Nanbu, full physics) on a coarse grid: 0.4 s + 0.4 s.
TEST(Checkpoint, ResumeEqualsUninterruptedRiser) {
  checkResume({"geometry.cells=[10,50]", "output.field_interval=0.05", "output.series_interval=0.0125"}, 0.4);
}

// A checkpoint interval that does not divide the run, NTC, series sampled off the step grid.
TEST(Checkpoint, ResumeEqualsUninterruptedNtc) {
  checkResume({"geometry.cells=[10,50]", "numerics.collision_scheme=\"ntc\"", "output.field_interval=0.03",
               "output.series_interval=0.007", "output.checkpoint_interval=0.11"},
              0.25);
}

// Resuming past the end is refused with a message naming the key to raise.
TEST(Checkpoint, ResumeAtEndIsRefused) {
  TempDir dir;
  RunOptions opt;
  opt.checkpoint = dir.file("c.ckpt");
  opt.checkpointAtEnd = true;
  runToFile(dir, "a.h5", scene("paper", {"geometry.cells=[10,50]", "run.t_end=0.01"}), 1, opt);
  RunOptions ropt;
  ropt.out = dir.file("b.h5");
  try {
    resumeRun(opt.checkpoint, {}, ropt);
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("run.t_end"), std::string::npos) << e.what();
  }
}

// Counters are stored by name with a format version (core/run/Runner.cpp, kCounterFields): an older
// or foreign checkpoint is refused with a message that names what differs, never misread.
TEST(Checkpoint, OtherFormatsAndMissingCountersAreRefusedByName) {
  TempDir dir;
  RunOptions opt;
  opt.checkpoint = dir.file("c.ckpt");
  opt.checkpointAtEnd = true;
  runToFile(dir, "a.h5", scene("paper", {"geometry.cells=[10,50]", "run.t_end=0.01"}), 1, opt);
  auto refusal = [&](const std::string& path) {
    try {
      simulationFromCheckpoint(path, {});
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal(opt.checkpoint), "");  // this program's own checkpoint restores
  {
    h5::File f = h5::File::openReadWrite(opt.checkpoint);
    EXPECT_EQ(f.readIntAttribute("/", "checkpoint_format"), kCheckpointFormat);
    for (const char* k : {"injected", "left_bottom", "collisions", "worst_simple_residual"})
      EXPECT_TRUE(f.exists(std::string("/state/counters/") + k)) << k;
    f.writeAttribute("/", "checkpoint_format", static_cast<std::int64_t>(7));
  }
  std::string e = refusal(opt.checkpoint);
  EXPECT_NE(e.find("checkpoint format 7"), std::string::npos) << e;
  EXPECT_NE(e.find("reads format " + std::to_string(kCheckpointFormat)), std::string::npos) << e;

  // A checkpoint without one of the counters (a foreign or hand-made file) names the counter.
  runToFile(dir, "x.h5", scene("paper", {"geometry.cells=[10,50]", "run.t_end=0.01"}), 1, [&] {
    RunOptions o;
    o.checkpoint = dir.file("e.ckpt");
    o.checkpointAtEnd = true;
    return o;
  }());
  {
    hid_t f = H5Fopen(dir.file("e.ckpt").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_GE(H5Ldelete(f, "/state/counters/wall_collisions", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  e = refusal(dir.file("e.ckpt"));
  EXPECT_NE(e.find("no counter 'wall_collisions'"), std::string::npos) << e;
}

// A realization killed (SIGKILL: nothing of the process runs after it) while writing its
// checkpoint leaves the writer's temporary file, <out>.h5.ckpt.tmp, beside the last good
// checkpoint. The next run of the realization removes it, whether it resumes from the checkpoint
// or starts again from the scene; a complete run leaves neither name behind.
TEST(Checkpoint, KilledWhileWritingTheCheckpointLeavesNoTemporaryFile) {
  TempDir dir;
  const Scene sc = scene("paper", {"geometry.cells=[10,50]", "run.t_end=0.02", "output.checkpoint_interval=0.005",
                                   "output.field_interval=0.005"});
  const std::string out = dir.file("r.h5"), ckpt = out + ".ckpt", tmp = checkpointTempPath(ckpt);
  auto killedRun = [&] {
    std::fflush(nullptr);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      RunOptions opt;
      opt.out = out;
      opt.progress = false;
      opt.handleSignals = false;
      // After the checkpoints of steps 10 and 20, at step 25 (between them: nothing due), the
      // process starts its next checkpoint file and is killed before it is complete.
      opt.afterStep = [&](Simulation& s) {
        if (s.stepIndex() != 25) return;
        {
          h5::File f = h5::File::create(tmp);
          f.writeAttribute("/", "kind", std::string("riser-checkpoint"));
          f.flush();
        }
        ::raise(SIGKILL);
      };
      runScene(sc, 5, opt);
      _exit(0);  // not reached
    }
    int ws = 0;
    ASSERT_EQ(waitpid(pid, &ws, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(ws) && WTERMSIG(ws) == SIGKILL) << "the child was not killed";
    ASSERT_TRUE(std::filesystem::exists(tmp)) << "the kill left no temporary file: the test reproduces nothing";
    ASSERT_TRUE(std::filesystem::exists(ckpt));
  };
  RunOptions opt;
  opt.out = out;
  opt.progress = false;
  opt.handleSignals = false;

  // Resumed from the last good checkpoint: complete, and the temporary file is gone.
  killedRun();
  if (HasFatalFailure()) return;
  RunResult r = resumeRun(ckpt, {}, opt);
  ASSERT_EQ(r.status, RunResult::Status::Complete) << r.message;
  EXPECT_FALSE(std::filesystem::exists(tmp));
  EXPECT_TRUE(std::filesystem::exists(out));

  // Started again from the scene (what a study does with a realization it did not finish).
  std::filesystem::remove(out);
  killedRun();
  if (HasFatalFailure()) return;
  r = runScene(sc, 5, opt);
  ASSERT_EQ(r.status, RunResult::Status::Complete) << r.message;
  EXPECT_FALSE(std::filesystem::exists(tmp));
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
  EXPECT_TRUE(std::filesystem::exists(out));
}
