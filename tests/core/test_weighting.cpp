// Cloud-in-cell weighting (gas.weighting = "cic", docs/MODEL.md §7 "bilinear (cloud-in-cell)
// weighting is a selectable alternative"). References: Birdsall & Langdon §8.8 and Hockney &
// Eastwood §5.2: the weights are in [0, 1] and sum to 1 (charge, here solid volume, conserved),
// bilinear interpolation reproduces linear fields exactly, deposit is the transpose of
// interpolation (momentum exchange equal and opposite), and for uncorrelated particles the
// cell-to-cell noise of the deposited density is lower than with nearest-cell counts.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "core/particles/Weighting.hpp"
#include "core/run/Simulation.hpp"
#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {
constexpr int kNy = 20, kNz = 100;
constexpr double kDy = 0.004, kDz = 0.02;
}  // namespace

// Weights in [0, 1], summing to 1 everywhere, including within half a cell of every boundary.
TEST(CicStencil, WeightsArePartitionOfUnity) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> uy(0.0, kNy * kDy), uz(0.0, kNz * kDz), edge(0.0, 0.5 * kDy);
  for (int n = 0; n < 100000; ++n) {
    double y = uy(gen), z = uz(gen);
    if (n % 4 == 1) y = edge(gen);                // next to the wall y = 0
    if (n % 4 == 2) y = kNy * kDy - edge(gen);    // next to the wall y = W
    if (n % 4 == 3) z = (n % 8 == 3) ? 0.5 * edge(gen) : kNz * kDz - 0.5 * edge(gen);  // inlet / outlet
    particles::CicStencil s = particles::cicStencil(y, z, 1 / kDy, 1 / kDz, kNy, kNz);
    ASSERT_GE(s.c00, 0);
    ASSERT_LE(s.c00 + kNy + 1, kNy * kNz - 1);
    for (double w : {s.w00(), s.w10(), s.w01(), s.w11()}) {
      ASSERT_GE(w, 0.0);
      ASSERT_LE(w, 1.0);
    }
    ASSERT_NEAR(s.w00() + s.w10() + s.w01() + s.w11(), 1.0, 1e-15);
  }
}

// At a cell centre all weight is on that cell (CIC reduces to nearest-cell there).
TEST(CicStencil, CellCentreIsThatCell) {
  for (int k = 0; k < kNz; k += 7)
    for (int j = 0; j < kNy; j += 3) {
      particles::CicStencil s = particles::cicStencil((j + 0.5) * kDy, (k + 0.5) * kDz, 1 / kDy, 1 / kDz, kNy, kNz);
      std::vector<double> f(kNy * kNz, 0.0);
      s.deposit(f.data(), 1.0);
      EXPECT_NEAR(f[k * kNy + j], 1.0, 1e-12) << "cell (" << j << ", " << k << ")";
      EXPECT_NEAR(std::accumulate(f.begin(), f.end(), 0.0), 1.0, 1e-15);
    }
}

// Bilinear interpolation of a linear field a + b y + c z (values at cell centres) is exact
// between the centres; beyond the last centre it is constant (the clamped stencil).
TEST(CicStencil, LinearFieldInterpolatedExactly) {
  std::vector<double> f(kNy * kNz);
  auto lin = [](double y, double z) { return 1.5 + 40.0 * y - 3.0 * z; };
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j) f[k * kNy + j] = lin((j + 0.5) * kDy, (k + 0.5) * kDz);
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> uy(0.5 * kDy, (kNy - 0.5) * kDy), uz(0.5 * kDz, (kNz - 0.5) * kDz);
  for (int n = 0; n < 10000; ++n) {
    double y = uy(gen), z = uz(gen);
    EXPECT_NEAR(particles::cicStencil(y, z, 1 / kDy, 1 / kDz, kNy, kNz).interpolate(f.data()), lin(y, z), 1e-12);
  }
  // Between the wall and the first centre: the first centre's value (no extrapolation).
  const double z = 1.01;
  const double y0 = 0.25 * kDy;
  const double first = lin(0.5 * kDy, z);
  EXPECT_NEAR(particles::cicStencil(y0, z, 1 / kDy, 1 / kDz, kNy, kNz).interpolate(f.data()), first, 1e-12);
}

// Deposit is the transpose of interpolation: sum_c g_c (deposit of q at x)_c = q g(x) for any field
// g. This is what makes the gas receive exactly minus the force the particle felt.
TEST(CicStencil, DepositIsTransposeOfInterpolation) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<double> g(kNy * kNz);
  for (auto& v : g) v = u01(gen);
  for (int n = 0; n < 1000; ++n) {
    double y = u01(gen) * kNy * kDy, z = u01(gen) * kNz * kDz, q = u01(gen) - 0.5;
    particles::CicStencil s = particles::cicStencil(y, z, 1 / kDy, 1 / kDz, kNy, kNz);
    std::vector<double> d(kNy * kNz, 0.0);
    s.deposit(d.data(), q);
    double dot = 0;
    for (int c = 0; c < kNy * kNz; ++c) dot += d[c] * g[c];
    EXPECT_NEAR(dot, q * s.interpolate(g.data()), 1e-14);
  }
}

namespace {
// Mean squared difference between y-neighbouring cells of a field, rows k0..nz-1 (a measure of
// cell-to-cell noise).
double roughness(const std::vector<double>& f, int ny, int nz, int k0) {
  double s = 0;
  int n = 0;
  for (int k = k0; k < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j, ++n) s += std::pow(f[k * ny + j + 1] - f[k * ny + j], 2);
  return s / n;
}
}  // namespace

// Through the real step loop: the paper's riser with cloud-in-cell weighting runs 0.4 s with the
// mass balance exact and every SIMPLE step converged; at every step the deposited solid volume
// equals the particles' volume (sum_c (1 - eps_c) dy dz = alpha N V_p, Eq. 20, to round-off);
// and the CIC field's cell-to-cell noise is below the nearest-cell field's of the same particles.
TEST(CicRiser, ConservesSolidVolumeAndRunsConverged) {
  TempDir dir;
  Scene s = scene("paper", {"run.t_end=0.4", "output.field_interval=0.1", "gas.weighting=\"cic\""});
  const double cellVol = s.geometry.dy() * s.geometry.dz(), alpha = s.alpha(), vp = s.particles.volume();
  double worst = 0;
  double roughCic = 0, roughNearest = 0;
  std::int64_t unbalanced = 0;
  RunOptions opt;
  opt.afterStep = [&](Simulation& sim) {
    ASSERT_TRUE(sim.activeTerms().cic);
    const Counters& c = sim.counters();
    if (c.injected != static_cast<std::int64_t>(sim.particles().size()) + c.left_top + c.left_bottom) ++unbalanced;
    if (sim.stepIndex() % 50 != 0) return;
    FieldFrame f;
    sim.fieldFrame(f);
    const double deposited = std::accumulate(f.solid_fraction.begin(), f.solid_fraction.end(), 0.0) * cellVol;
    const double expected = alpha * static_cast<double>(sim.particles().size()) * vp;
    if (expected > 0) worst = std::max(worst, std::abs(deposited / expected - 1));
    if (sim.stepIndex() == 800) {
      std::vector<double> nearest(f.particle_count.size());
      for (std::size_t q = 0; q < nearest.size(); ++q) nearest[q] = alpha * f.particle_count[q] * vp / cellVol;
      // rows above the inlet rows (the inlet's injection layer is resolved by neither)
      roughCic = roughness(f.solid_fraction, s.geometry.ny, s.geometry.nz, 2);
      roughNearest = roughness(nearest, s.geometry.ny, s.geometry.nz, 2);
    }
  };
  auto out = runToFile(dir, "cic.h5", s, 3, opt);
  h5::File h = h5::File::openRead(out);
  std::printf("cic riser 0.4 s: %lld particles, solid volume worst relative error %.2e, neighbour roughness CIC %.3e "
              "vs nearest %.3e (ratio %.3f), %lld unconverged\n",
              static_cast<long long>(h.readInts("/series/particles_in_domain").back()), worst, roughCic, roughNearest,
              roughCic / roughNearest, static_cast<long long>(h.readInts("/series/unconverged_steps").back()));
  EXPECT_EQ(unbalanced, 0);
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(h.readInts("/series/unconverged_steps").back(), 0);
  ASSERT_GT(roughNearest, 0);
  // Independent particles: the expected ratio is about (2/3)^2 per direction of smoothing; the
  // field has real structure too, so only "clearly smoother" is asserted.
  EXPECT_LT(roughCic, 0.7 * roughNearest);
}

// The scene accepts "cic" and still refuses anything else, naming the path.
TEST(CicScene, WeightingChoices) {
  EXPECT_EQ(scene("paper", {"gas.weighting=\"cic\""}).gas.weighting, Weighting::CloudInCell);
  EXPECT_EQ(scene("paper", {}).gas.weighting, Weighting::Nearest);
  try {
    scene("paper", {"gas.weighting=\"bilinear\""});
    ADD_FAILURE() << "accepted gas.weighting = bilinear";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/gas/weighting"), std::string::npos) << e.what();
  }
}
