// MPI backend: a manager rank and two workers complete a 12-realization study bitwise equal to
// the local runner's.
#include <gtest/gtest.h>

#include "Support.hpp"

using namespace ens_test;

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
