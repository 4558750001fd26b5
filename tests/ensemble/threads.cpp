// Threads inside realizations change no result (docs/DETERMINISM.md): a two-realization study of
// the paper's riser (two-way SIMPLE gas, Nanbu, full physics, coarse grid) run with --jobs 2
// --threads 1, with --jobs 1 --threads 2, and through the make front door with THREADS=2, gives
// the same bytes in every dataset of every realization; and a study asking for more cores than
// the machine has says so.
#include <gtest/gtest.h>

#include <thread>

#include "tests/ensemble/Support.hpp"

using namespace ens_test;

namespace {

json riserSpec() {
  return {{"name", "threads"},
          {"scene", "paper"},
          {"set", {{"geometry.cells", {10, 50}}, {"run.t_end", 0.05}, {"output.field_interval", 0.025}}},
          {"grid", {{"gas.superficial_velocity", {5.0}}}},
          {"seeds", {{"count", 2}, {"root", 2026}}},
          {"developed", {{"t_discard", 0.0}, {"z_min", 0.0}, {"z_max", 2.0}}}};
}

std::vector<std::string> runFiles(const std::string& results) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(results + "/threads/runs"))
    if (e.path().extension() == ".h5") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(Threads, JobsAndThreadsGiveTheSameFiles) {
  Scratch s("threads");
  const std::string spec = writeSpec(s, "threads.json", riserSpec());
  const std::string a = s.path("jobs2"), b = s.path("threads2"), c = s.path("make");
  Result ra = sh(riser() + " study run " + q(spec) + " --results " + q(a) + " --jobs 2 --threads 1 --quiet");
  ASSERT_EQ(ra.rc, 0) << ra.out;
  Result rb = sh(riser() + " study run " + q(spec) + " --results " + q(b) + " --jobs 1 --threads 2 --quiet");
  ASSERT_EQ(rb.rc, 0) << rb.out;
  Result mf = sh(riser() + " study makefile " + q(spec) + " --results " + q(c));
  ASSERT_EQ(mf.rc, 0) << mf.out;
  std::string makefile = mf.out.substr(0, mf.out.find('\n'));
  Result rc = sh("make -s -j1 -f " + q(makefile) + " RISER=" + riser() + " THREADS=2 all");
  ASSERT_EQ(rc.rc, 0) << rc.out;
  const auto files = runFiles(a);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(runFiles(b), files);
  EXPECT_EQ(runFiles(c), files);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const auto da = datasetBytes(a + "/threads/runs/" + f);
    ASSERT_GE(da.size(), 20u);
    EXPECT_TRUE(da == datasetBytes(b + "/threads/runs/" + f)) << "--jobs 1 --threads 2 differs";
    EXPECT_TRUE(da == datasetBytes(c + "/threads/runs/" + f)) << "make THREADS=2 differs";
  }
  // The threads went to the realizations: their records carry the command.
  const json rec = readJson(b + "/threads/runs/" + files[0].substr(0, files[0].size() - 3) + ".json");
  ASSERT_TRUE(rec.is_object());
  EXPECT_NE(rec["command"].dump().find("\"--threads\",\"2\""), std::string::npos) << rec["command"].dump();
}

TEST(Threads, MoreJobsTimesThreadsThanCoresIsWarnedAbout) {
  Scratch s("threads-warn");
  const std::string spec = writeSpec(s, "threads.json", tinySpec("threads", 0.002, {5.0}, 1));
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  Result r = sh(riser() + " study run " + q(spec) + " --results " + q(s.path("r")) + " --jobs 1 --threads " +
                std::to_string(cores + 1) + " --quiet");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("exceeds the " + std::to_string(cores) + " cores"), std::string::npos) << r.out;
}
