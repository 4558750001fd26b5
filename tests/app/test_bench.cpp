// `riser bench reference` from anywhere: the default developed-flow checkpoint lives in the
// per-user cache ($XDG_CACHE_HOME/riser, else ~/.cache/riser) under a name keyed by the program
// version and the developing scene's hash. The end-to-end runs use a short transient
// (--develop 0.05 s: 100 steps) so that the test takes about a second; the default 6 s takes about
// a minute of CPU.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/bench.hpp"
#include "core/run/Runner.hpp"
#include "core/scene/Scene.hpp"
#include "core/util/Errors.hpp"
#include "core/util/UserCache.hpp"
#include "tests/common/Shell.hpp"

namespace {

namespace fs = std::filesystem;

using test_support::Result;
using test_support::sh;

std::string q(const std::string& s) { return "'" + s + "'"; }

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) {
    dir = fs::temp_directory_path() / ("riser-bench-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    if (!std::getenv("RISER_KEEP_SCRATCH")) fs::remove_all(dir);
  }
};

// The bench run from `cwd` with a private cache and home (nothing touches the real home).
std::string benchCmd(const fs::path& cwd, const fs::path& cache, const fs::path& home, const std::string& args) {
  return "cd " + q(cwd.string()) + " && env XDG_CACHE_HOME=" + q(cache.string()) + " HOME=" + q(home.string()) + " " +
         q(RISER_BIN) + " bench reference " + args;
}

std::string expectedName(double develop) {
  riser::Scene s = riser::loadScene("paper", {"run.t_end=" + std::to_string(develop), "output.field_interval=0"});
  return riser::app::benchCheckpointName(riser::programVersion(), riser::kCheckpointFormat, riser::sceneHash(s.resolved));
}

}  // namespace

TEST(BenchCache, DirectoryFollowsXdgThenHome) {
  using riser::userCacheDir;
  EXPECT_EQ(userCacheDir("/x/cache", "/home/u"), fs::path("/x/cache/riser"));
  EXPECT_EQ(userCacheDir(nullptr, "/home/u"), fs::path("/home/u/.cache/riser"));
  EXPECT_EQ(userCacheDir("", "/home/u"), fs::path("/home/u/.cache/riser"));
  // The specification says a relative XDG_CACHE_HOME is invalid and is ignored.
  EXPECT_EQ(userCacheDir("relative/cache", "/home/u"), fs::path("/home/u/.cache/riser"));
  EXPECT_THROW(userCacheDir(nullptr, nullptr), riser::SceneError);
  EXPECT_THROW(userCacheDir("relative", ""), riser::SceneError);
}

TEST(BenchCache, FileNameIsKeyedByVersionFormatAndSceneHash) {
  EXPECT_EQ(riser::app::benchCheckpointName("0.1.0", 2, "0123456789abcdef"),
            "bench-reference-0.1.0-ck2-0123456789abcdef.ckpt");
  // Another transient (or any other change of the developing scene) gives another file.
  EXPECT_NE(expectedName(6.0), expectedName(0.05));
  EXPECT_EQ(expectedName(6.0), expectedName(6.0));
}

TEST(BenchCache, ReferenceBenchRunsFromAFreshDirectoryWithTheCheckpointInTheCache) {
  Scratch s("fresh");
  fs::path work = s.dir / "work", cache = s.dir / "cache" / "nested", home = s.dir / "home";
  fs::create_directories(work);
  fs::create_directories(home);
  const fs::path ckpt = cache / "riser" / expectedName(0.05);

  auto first = sh(benchCmd(work, cache, home, "--steps 10 --develop 0.05"));
  ASSERT_EQ(first.rc, 0) << first.out;
  EXPECT_NE(first.out.find("making the developed-flow checkpoint"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("checkpoint: " + ckpt.string() + "\n"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("variant "), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("particle-steps/s: "), std::string::npos) << first.out;
  EXPECT_TRUE(fs::is_regular_file(ckpt));
  // Nothing in the working directory (no build/), nothing in the home; in the cache only the state.
  EXPECT_TRUE(fs::is_empty(work));
  EXPECT_TRUE(fs::is_empty(home));
  std::size_t files = 0;
  for (auto& e : fs::directory_iterator(cache / "riser")) files += (e.path() == ckpt) ? 1 : 100;
  EXPECT_EQ(files, 1u) << "the developing run's series and temporary checkpoint are removed";

  // Again: the cached state is used, not made again.
  auto again = sh(benchCmd(work, cache, home, "--steps 10 --develop 0.05 --variants false"));
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_EQ(again.out.find("making the developed-flow checkpoint"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("checkpoint: " + ckpt.string() + "\n"), std::string::npos) << again.out;

  // Without XDG_CACHE_HOME: ~/.cache/riser.
  auto viaHome = sh("cd " + q(work.string()) + " && env -u XDG_CACHE_HOME HOME=" + q(home.string()) + " " +
                    q(RISER_BIN) + " bench reference --steps 10 --develop 0.05 --variants false");
  ASSERT_EQ(viaHome.rc, 0) << viaHome.out;
  EXPECT_TRUE(fs::is_regular_file(home / ".cache" / "riser" / expectedName(0.05))) << viaHome.out;
  EXPECT_TRUE(fs::is_empty(work));
}

TEST(BenchCache, BadInputNamesTheOptionOrPathAndExits2) {
  Scratch s("bad");
  fs::path work = s.dir / "work", home = s.dir / "home";
  fs::create_directories(work);
  fs::create_directories(home);
  std::ofstream(s.dir / "file") << "x";

  auto r = sh(benchCmd(work, s.dir / "file", home, "--steps 10 --develop 0.05"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find((s.dir / "file" / "riser").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("XDG_CACHE_HOME"), std::string::npos) << r.out;

  r = sh(benchCmd(work, s.dir / "cache", home, "--steps 10 --checkpoint no/such/dir/x.ckpt"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--checkpoint no/such/dir/x.ckpt"), std::string::npos) << r.out;

  r = sh(benchCmd(work, s.dir / "cache", home, "--steps 0"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--steps"), std::string::npos) << r.out;

  r = sh(benchCmd(work, s.dir / "cache", home, "--develop -1"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--develop"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(work));
  EXPECT_FALSE(fs::exists(s.dir / "cache"));
}
