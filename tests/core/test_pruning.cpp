// "Skip what a scene doesn't need": each pruning rule gives results bitwise equal to
// the full path where the skipped term is exactly zero.
#include <gtest/gtest.h>

#include "support_compare.hpp"
#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {
ActiveTerms allOn(const Scene& s) {
  ActiveTerms t = decideActiveTerms(s);
  if (t.fluid) t.spin = t.magnus = t.torque = true;
  return t;
}

void expectPrunedEqualsFull(const Scene& s, ActiveTerms full, const char* rule) {
  TempDir dir;
  RunOptions fullOpt;
  fullOpt.beforeStart = [&](Simulation& sim) { sim.setActiveTerms(full); };
  auto a = runToFile(dir, "pruned.h5", s, 9);
  auto b = runToFile(dir, "full.h5", s, 9, fullOpt);
  SCOPED_TRACE(rule);
  expectSameDatasets(a, b);
}
}  // namespace

// e_p = 1, mu = 0 everywhere and no vorticity (uniform gas): the spin stays exactly zero, so
// rotation, Magnus and torque are skipped.
TEST(Pruning, NoSpinSourceSkipsRotation) {
  Scene s = scene("paper", {"gas.model=\"uniform\"", "gas.uniform_velocity=[0,5]", "particles.restitution=1",
                            "particles.friction=0", "walls.friction=0", "run.t_end=0.3", "geometry.cells=[10,50]",
                            "output.field_interval=0.1"});
  ActiveTerms pruned = decideActiveTerms(s);
  ASSERT_FALSE(pruned.spin);
  expectPrunedEqualsFull(s, allOn(s), "no spin source");
}

// A uniform gas: no field lookup, no gradients (Saffman and vorticity are exactly zero).
TEST(Pruning, UniformGasSkipsFieldLookup) {
  Scene s = scene("paper", {"gas.model=\"uniform\"", "gas.uniform_velocity=[0,5]", "run.t_end=0.3",
                            "geometry.cells=[10,50]", "output.field_interval=0.1"});
  ActiveTerms pruned = decideActiveTerms(s);
  ASSERT_FALSE(pruned.field);
  ASSERT_FALSE(pruned.saffman);
  ActiveTerms full = pruned;
  full.field = true;
  full.saffman = true;
  expectPrunedEqualsFull(s, full, "uniform gas");
}

// No field output requested: the run itself is unchanged.
TEST(Pruning, NoFieldOutputChangesNothing) {
  TempDir dir;
  Scene with = scene("paper", {"run.t_end=0.2", "geometry.cells=[10,50]", "output.field_interval=0.05"});
  Scene without = scene("paper", {"run.t_end=0.2", "geometry.cells=[10,50]", "output.field_interval=0"});
  ASSERT_FALSE(decideActiveTerms(without).fieldOutput);
  auto a = runToFile(dir, "with.h5", with, 3), b = runToFile(dir, "without.h5", without, 3);
  h5::File fb = h5::File::openRead(b);
  EXPECT_FALSE(fb.exists("/fields"));
  h5::File fa = h5::File::openRead(a);
  for (auto& k : intSeries()) EXPECT_EQ(fa.readInts("/series/" + k), fb.readInts("/series/" + k)) << k;
  EXPECT_EQ(fa.readDoubles("/particles/final/vz"), fb.readDoubles("/particles/final/vz"));
}

// What is skipped is recorded in the output.
TEST(Pruning, SkippedTermsRecorded) {
  TempDir dir;
  Scene s = scene("box", {"run.t_end=0.01", "box.particles=100"});
  auto out = runToFile(dir, "box.h5", s, 1);
  h5::File f = h5::File::openRead(out);
  std::string skipped = f.readStringAttribute("/", "skipped");
  EXPECT_NE(skipped.find("fluid forces"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("gas solve"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("walls"), std::string::npos) << skipped;
}
