// Single-particle scenes through the real run driver (docs/VERIFICATION.md "Particle forces" and
// "Impacts"): terminal velocity, spin decay (Stokes and Dennis branches), bounce heights, slip.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {
Scene stillAir(std::vector<std::string> sets) {
  std::vector<std::string> base = {"gas.model=\"uniform\"", "gas.uniform_velocity=[0,0]", "geometry.height=100",
                                   "geometry.cells=[1,1]"};
  base.insert(base.end(), sets.begin(), sets.end());
  return scene("particle", base);
}
}  // namespace

// Reference: docs/MODEL.md §2, terminal velocity 3.832 m/s (+-0.2 %) from the Morsi-Alexander curve;
// the paper's 3.7 m/s is not the reference.
TEST(SingleParticle, TerminalVelocityInStillAir) {
  TempDir dir;
  Scene s = stillAir({"particle.position=[0.04,95]", "run.t_end=5"});
  auto out = runToFile(dir, "t.h5", s, 1);
  h5::File f = h5::File::openRead(out);
  double vz = f.readDoubles("/particles/final/vz").at(0);
  std::printf("terminal velocity: %.5f m/s\n", -vz);
  EXPECT_NEAR(-vz, 3.832, 0.002 * 3.832);
}

// Reference: docs/VERIFICATION.md, terminal slip in an upward stream (uniform gas, one-way): slip = v_t.
TEST(SingleParticle, TerminalSlipInUpwardStream) {
  TempDir dir;
  Scene s = stillAir({"gas.uniform_velocity=[0,10]", "particle.position=[0.04,1]", "run.t_end=5"});
  auto out = runToFile(dir, "s.h5", s, 1);
  h5::File f = h5::File::openRead(out);
  double vz = f.readDoubles("/particles/final/vz").at(0);
  EXPECT_NEAR(10.0 - vz, 3.832, 0.002 * 3.832);
}

// Reference: Stokes spin-down w = w0 exp(-t/tau_r), tau_r = rho_p d^2/(60 mu) = 0.598 s (Re_R < 7.9).
TEST(SingleParticle, SpinDecayStokes) {
  TempDir dir;
  Scene s = stillAir({"physics.gravity=[0,0]", "particle.spin=[1000,0,0]", "run.t_end=1", "numerics.dt=1e-4"});
  auto out = runToFile(dir, "w.h5", s, 1);
  h5::File f = h5::File::openRead(out);
  double w = f.readDoubles("/particles/final/wx").at(0);
  double mu = 1.205 * 1.515e-5, tau = 2620 * 25e-8 / (60 * mu);
  EXPECT_NEAR(tau, 0.598, 0.001);
  double exact = 1000 * std::exp(-1.0 / tau);
  std::printf("Stokes spin decay: %.6f vs %.6f (rel %.2e)\n", w, exact, w / exact - 1);
  EXPECT_NEAR(w, exact, 2e-4 * exact);  // explicit Euler at dt = 1e-4: error ~ t dt / (2 tau^2) = 1.4e-4
}

// Reference: docs/VERIFICATION.md upper branch, dw/dt = -k1 w^1.5 - k2 w with the exact solution
// 1/sqrt(w(t)) = (1/sqrt(w0) + k1/k2) exp(k2 t/2) - k1/k2; within 0.5 %.
TEST(SingleParticle, SpinDecayDennisBranch) {
  TempDir dir;
  const double w0 = 2e5, T = 0.05;
  Scene s = stillAir({"physics.gravity=[0,0]", "particle.spin=[200000,0,0]", "run.t_end=0.05", "numerics.dt=1e-5"});
  auto out = runToFile(dir, "wd.h5", s, 1);
  h5::File f = h5::File::openRead(out);
  double w = f.readDoubles("/particles/final/wx").at(0);
  const double rho = 1.205, rhop = 2620, nu = 1.515e-5, d = 5e-4, pi = 3.141592653589793;
  double c = 15 * rho / (16 * pi * rhop);
  double k1 = c * 6.45 * 2 * std::sqrt(nu) / d, k2 = c * 32.1 * 4 * nu / (d * d);
  double inv = (1 / std::sqrt(w0) + k1 / k2) * std::exp(k2 * T / 2) - k1 / k2;
  double exact = 1 / (inv * inv);
  ASSERT_GT(exact * d * d / (4 * nu), 7.94);  // still on the upper branch at the end
  std::printf("Dennis spin decay: %.3f vs %.3f (rel %.2e)\n", w, exact, w / exact - 1);
  EXPECT_NEAR(w, exact, 0.005 * exact);
}

// Reference: docs/VERIFICATION.md bouncing sequence h_k = h_0 e^(2k) (free flight with gravity toward
// the wall y = 0, no gas), 1e-9 relative per bounce. Apex heights from the state after each
// rebound: h = (y - d/2) + v_y^2 / (2 g), exact under constant gravity.
TEST(SingleParticle, BounceHeights) {
  TempDir dir;
  const double h0 = 0.03, d = 5e-4, g = 9.81, e = 0.94;
  Scene s = scene("particle", {"physics.gravity=[-9.81,0]", "particle.position=[0.03025,1]", "run.t_end=1.2",
                               "geometry.cells=[1,1]"});
  std::vector<double> apex;
  double prevVy = 0;
  RunOptions opt;
  opt.afterStep = [&](Simulation& sim) {
    const auto& p = sim.particles();
    if (p.size() != 1) return;
    double vy = p.vy[0];
    if (prevVy < 0 && vy > 0) apex.push_back((p.y[0] - d / 2) + vy * vy / (2 * g));
    prevVy = vy;
  };
  runToFile(dir, "b.h5", s, 1, opt);
  ASSERT_GE(apex.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    double expect = h0 * std::pow(e, 2.0 * (k + 1));
    EXPECT_NEAR(apex[k], expect, 1e-9 * expect) << "bounce " << k + 1;
  }
}
