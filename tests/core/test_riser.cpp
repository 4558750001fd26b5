// The riser through the real run driver: exact mass balance at every step, determinism
// (docs/VERIFICATION.md "Whole riser").
#include <gtest/gtest.h>

#include "support_compare.hpp"
#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

// Reference: docs/MODEL.md §6, injected = in domain + out top + out bottom, exactly, every step,
// over 1 s of the paper's riser (two-way coupled SIMPLE gas).
TEST(Riser, MassBalanceExactEveryStep) {
  TempDir dir;
  Scene s = scene("paper", {"run.t_end=1.0", "output.field_interval=0.1"});
  std::int64_t checked = 0, bad = 0;
  RunOptions opt;
  opt.afterStep = [&](Simulation& sim) {
    const Counters& c = sim.counters();
    ++checked;
    if (c.injected != static_cast<std::int64_t>(sim.particles().size()) + c.left_top + c.left_bottom) ++bad;
  };
  auto out = runToFile(dir, "r.h5", s, 5, opt);
  EXPECT_EQ(checked, 2000);
  EXPECT_EQ(bad, 0);
  h5::File f = h5::File::openRead(out);
  auto inj = f.readInts("/series/injected");
  EXPECT_EQ(inj.back(), 25 * 2000);
  EXPECT_EQ(f.readStringAttribute("/", "status"), "complete");
  std::printf("riser 1 s: %lld particles in domain, %lld left bottom, %lld collisions, %lld floored cell-steps\n",
              static_cast<long long>(f.readInts("/series/particles_in_domain").back()),
              static_cast<long long>(f.readInts("/series/left_bottom").back()),
              static_cast<long long>(f.readInts("/series/collisions").back()),
              static_cast<long long>(f.readInts("/series/floored_cells").back()));
}

namespace {
//! Datasets that depend on the seed's draws (collisions, velocities and positions) in the small
//! riser below; the particle count does not differ (the inlet's count is fixed, none left yet).
std::vector<std::string> seedDependentDatasets() {
  return {"/series/collisions", "/series/temperature_translational", "/series/kinetic_energy",
          "/particles/final/y", "/particles/final/vz", "/particles/final/wx"};
}
Scene smallRiser() {
  return scene("paper", {"run.t_end=0.25", "geometry.cells=[10,50]", "output.field_interval=0.05"});
}
}  // namespace

// Same (scene, seed) -> bitwise-identical datasets (every series, the final particles, every
// field frame); a different seed changes each seed-dependent dataset.
TEST(Riser, DeterministicPerSeed) {
  TempDir dir;
  Scene s = smallRiser();
  auto a = runToFile(dir, "a.h5", s, 42), b = runToFile(dir, "b.h5", s, 42), c = runToFile(dir, "c.h5", s, 43);
  EXPECT_EQ(expectSameDatasets(a, b), 32);  // 5 + 12 series, 8 particle arrays, 7 fields
  h5::File fa = h5::File::openRead(a), fc = h5::File::openRead(c);
  for (const auto& name : seedDependentDatasets()) {
    const auto va = fa.readDoubles(name), vc = fc.readDoubles(name);
    ASSERT_FALSE(va.empty()) << name;
    EXPECT_NE(va, vc) << name << " does not depend on the seed";
  }
  EXPECT_EQ(fa.readStringAttribute("/", "scene_hash"), sceneHash(s.resolved));
}
