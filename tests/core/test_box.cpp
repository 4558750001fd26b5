// Granular gas in the periodic box (no gas phase, no gravity, no walls), through the run driver:
// docs/VERIFICATION.md "Granular gas in a periodic box". Kinetic theory references:
//   omega_c = 4 n d^2 sqrt(pi T / m) (dilute, chi = 1), events per particle = omega_c (N-1)/N;
//   Haff: T(t) = T0 / (1 + t/t0)^2, t0 = 6 / ((1 - e^2) omega_c0).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {

struct BoxRun {
  std::vector<double> time, T;
  std::vector<std::int64_t> collisions, violations, subcycled;
  std::vector<double> vx, vy, vz;
  double omega0 = 0, n = 0;
  int N = 0;
};

constexpr double kTheta = 0.01;

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}  // [m^2/s^2] initial granular temperature T/m

double omegaC(double n, double d, double T, double m) { return 4 * n * d * d * std::sqrt(std::numbers::pi * T / m); }

// One cell holding all particles, so the number per cell is exactly N.
BoxRun runBox(const std::string& scheme, double e, int N, std::uint64_t seed, double dtOmega, double tEndOmega,
              bool subcycling = true, const std::string& cells = "[1,1]") {
  Scene probe = scene("box", {});
  const double m = probe.particles.mass(), d = probe.particles.diameter, phi = 0.01;
  const double n = phi / probe.particles.volume();
  const double w0 = omegaC(n, d, m * kTheta, m);
  const double dt = dtOmega / w0, tEnd = tEndOmega / w0;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.17g", dt);
  std::string dts = buf;
  std::snprintf(buf, sizeof buf, "%.17g", std::round(tEnd / dt) * dt);
  std::string ts = buf;
  Scene s = scene("box", {"numerics.collision_scheme=\"" + scheme + "\"", "particles.restitution=" + num(e),
                          "particles.friction=0", "box.particles=" + std::to_string(N), "box.solid_fraction=0.01",
                          "box.temperature=" + num(m * kTheta), "numerics.dt=" + dts, "run.t_end=" + ts,
                          "output.series_interval=0", "geometry.cells=" + cells, std::string("numerics.subcycling=") + (subcycling ? "true" : "false")});
  TempDir dir;
  auto out = runToFile(dir, "box.h5", s, seed);
  h5::File f = h5::File::openRead(out);
  BoxRun r;
  r.time = f.readDoubles("/series/time");
  r.T = f.readDoubles("/series/temperature_translational");
  r.collisions = f.readInts("/series/collisions");
  r.violations = f.readInts("/series/nanbu_violations");
  r.subcycled = f.readInts("/series/subcycled_cells");
  r.vx = f.readDoubles("/particles/final/vx");
  r.vy = f.readDoubles("/particles/final/vy");
  r.vz = f.readDoubles("/particles/final/vz");
  r.omega0 = omegaC(n, d, r.T.front(), m);
  r.n = n;
  r.N = N;
  return r;
}

// Expected collision events from the measured T(t): sum of N omega_c(T) (N-1)/N dt.
double expectedEvents(const BoxRun& r) {
  Scene probe = scene("box", {});
  const double m = probe.particles.mass(), d = probe.particles.diameter;
  double ev = 0;
  for (std::size_t k = 0; k + 1 < r.time.size(); ++k)
    ev += r.N * omegaC(r.n, d, r.T[k], m) * (r.N - 1.0) / r.N * (r.time[k + 1] - r.time[k]);
  return ev;
}

double excessKurtosis(const BoxRun& r) {
  double s2 = 0, s4 = 0;
  std::size_t n = 0;
  for (const auto* v : {&r.vx, &r.vy, &r.vz})
    for (double x : *v) s2 += x * x, s4 += x * x * x * x, ++n;
  s2 /= n, s4 /= n;
  return s4 / (s2 * s2) - 3.0;
}

// Elastic equilibrium pooled over `seeds` runs of N particles for 20 collision times: the event
// count against kinetic theory (3 SE), the Maxwellian (excess kurtosis, 3 SE) and the temperature
// (NTC: exact; Nanbu: the seed mean within 1 %).
void checkEquilibrium(const std::string& scheme, int N, int seeds, bool exactEnergy) {
  double ev = 0, got = 0, k = 0, drift = 0, drift2 = 0;
  std::int64_t violations = 0;
  for (int s = 0; s < seeds; ++s) {
    BoxRun r = runBox(scheme, 1.0, N, 11 + s, 0.05, 20.0);
    ev += expectedEvents(r);
    got += static_cast<double>(r.collisions.back());
    k += excessKurtosis(r) / seeds;
    double dT = r.T.back() / r.T.front() - 1;
    drift += dT / seeds;
    drift2 += dT * dT / seeds;
    violations += r.violations.back();
    if (exactEnergy) {
      EXPECT_NEAR(dT, 0.0, 1e-10);  // pair updates with e = 1 conserve energy exactly
    }
  }
  double se = std::sqrt(ev), kse = std::sqrt(24.0 / (3.0 * N * seeds));
  double driftSe = std::sqrt(std::max(0.0, drift2 - drift * drift) / std::max(1, seeds - 1));
  std::printf("%s elastic (%d x %d particles): events %.0f, kinetic theory %.0f (%.2f SE); excess kurtosis %.4f "
              "(SE %.4f); mean T drift %.3e (SE %.1e)\n",
              scheme.c_str(), seeds, N, got, ev, (got - ev) / se, k, kse, drift, driftSe);
  EXPECT_NEAR(got, ev, 3 * se);
  EXPECT_NEAR(k, 0.0, 3 * kse);
  EXPECT_NEAR(drift, 0.0, 0.01);
  EXPECT_EQ(violations, 0);
}

double haffRatio(double e, double t, double w0) {
  double t0 = 6.0 / ((1 - e * e) * w0);
  return 1.0 / ((1 + t / t0) * (1 + t / t0));
}

}  // namespace

// Nanbu conserves energy only on average: one run's T random-walks by about sqrt(20 / N), so the
// 1 % check is on the mean of 8 runs of 10^5 particles (SE about 0.5 %).
TEST(BoxEquilibrium, NanbuCollisionRateAndMaxwellian) { checkEquilibrium("nanbu", 100000, 8, false); }
TEST(BoxEquilibrium, NtcCollisionRateAndMaxwellian) { checkEquilibrium("ntc", 20000, 1, true); }

// The dt bound (docs/MODEL.md §5 Decision): at a dt where N P_ij exceeds 1 the cell is sub-cycled
// and the collision rate stays correct; with sub-cycling off the violations are counted.
TEST(BoxEquilibrium, SubcyclingRestoresTheBound) {
  const int N = 20000;
  BoxRun r = runBox("nanbu", 1.0, N, 12, 1.0, 20.0);
  ASSERT_GT(r.subcycled.back(), 0);
  EXPECT_EQ(r.violations.back(), 0);
  double ev = expectedEvents(r), got = static_cast<double>(r.collisions.back());
  std::printf("sub-cycled (omega dt = 1): %lld cell-steps sub-cycled; events %.0f vs %.0f (%.2f SE)\n",
              static_cast<long long>(r.subcycled.back()), got, ev, (got - ev) / std::sqrt(ev));
  EXPECT_NEAR(got, ev, 3 * std::sqrt(ev));
  BoxRun off = runBox("nanbu", 1.0, N, 12, 1.0, 20.0, false);
  double evOff = expectedEvents(off), gotOff = static_cast<double>(off.collisions.back());
  std::printf("sub-cycling off: %lld violations, rate error %.2f %%\n", static_cast<long long>(off.violations.back()),
              100 * (gotOff / evOff - 1));
  EXPECT_GT(off.violations.back(), 0);
  EXPECT_EQ(off.subcycled.back(), 0);
}

// Haff's law with NTC (pair-conserving): within 2 % at t = 5 t0 with 10^5 particles.
TEST(BoxHaff, NtcRestitution09) {
  const double e = 0.9;
  const double t0w = 6.0 / (1 - e * e);
  BoxRun r = runBox("ntc", e, 100000, 21, 0.05, 5 * t0w);
  double ratio = r.T.back() / r.T.front(), haff = haffRatio(e, r.time.back(), r.omega0);
  std::printf("NTC e = 0.9: T/T0 = %.5f, Haff %.5f (%.2f %%)\n", ratio, haff, 100 * (ratio / haff - 1));
  EXPECT_NEAR(ratio / haff, 1.0, 0.02);
}

TEST(BoxHaff, NtcRestitution05) {
  const double e = 0.5;
  const double t0w = 6.0 / (1 - e * e);
  BoxRun r = runBox("ntc", e, 100000, 22, 0.02, 5 * t0w);
  double ratio = r.T.back() / r.T.front(), haff = haffRatio(e, r.time.back(), r.omega0);
  std::printf("NTC e = 0.5: T/T0 = %.5f, Haff %.5f (%.2f %%)\n", ratio, haff, 100 * (ratio / haff - 1));
  EXPECT_NEAR(ratio / haff, 1.0, 0.02);
}

// Haff's law with Nanbu (one-sided updates): the mean over 8 seeds at 10^5 particles within 3 %.
// 10 x 10 collision cells of about 1000 particles keep partner look-ups in cache; the box (17
// mean free paths) is small enough that the homogeneous cooling state stays homogeneous to 5 t0.
// The Sonine correction of the cooling rate, (1 + 3 a2 / 16), is reported rather than folded in.
void checkNanbuHaff(double e, double dtOmega) {
  const double t0w = 6.0 / (1 - e * e);
  double sum = 0;
  const int seeds = 8;
  for (int k = 0; k < seeds; ++k) {
    BoxRun r = runBox("nanbu", e, 100000, 100 + k, dtOmega, 5 * t0w, true, "[10,10]");
    sum += (r.T.back() / r.T.front()) / haffRatio(e, r.time.back(), r.omega0);
  }
  double mean = sum / seeds;
  double a2 = 16 * (1 - e) * (1 - 2 * e * e) / (81 - 17 * e + 30 * e * e * (1 - e));
  std::printf("Nanbu e = %.1f: mean T/T_Haff at 5 t0 = %.4f over %d seeds (Sonine a2 = %.4f, rate factor %.4f)\n", e,
              mean, seeds, a2, 1 + 3 * a2 / 16);
  EXPECT_NEAR(mean, 1.0, 0.03);
}

TEST(BoxHaff, NanbuRestitution09) { checkNanbuHaff(0.9, 0.1); }
TEST(BoxHaff, NanbuRestitution05) { checkNanbuHaff(0.5, 0.04); }
