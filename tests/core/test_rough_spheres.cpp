// Rough spheres with Coulomb friction in the periodic box (docs/VERIFICATION.md, "Granular gas in a
// periodic box": e = 0.9, mu = 0.28): the translational temperature follows the Maxwellian-closure
// rate equations within 3 %, and the rotational temperature rises from zero toward a steady ratio
// T_rot / T_tr, reported against the closure.
//
// The closure (derived in docs/ACCURACY.md §1): with the impulse rule of core/physics/Collision.hpp
// (J_t = min(mu (1 + e) M g_n, (2/7) M |g_F|), M = m/2, i.e. Walton's sliding/sticking model with
// sticking tangential restitution beta_0 = 0) and Maxwellian pre-collision states, the normal
// approach speed g_n (Rayleigh, scale sqrt(a), a = 2 T_tr / m) and the tangential contact slip
// |g_F| (Rayleigh, scale sigma, sigma^2 = a + b, b = d^2 T_rot / (2 I)) are independent, and the
// mean energy changes per collision are closed-form:
//   <dE_tr>  = -(1 - e^2) T_tr - (a / sigma^2) <J_t |g_F|> + <J_t^2> / m
//   <dE_rot> =                 - (b / sigma^2) <J_t |g_F|> + q <J_t^2> / m,   q = m d^2 / (4 I)
//   <J_t |g_F|> = kappa sqrt(a) sigma (pi/2 - phi + sin(4 phi)/4) + c_s 2 sigma^2 sin^4(phi)
//   <J_t^2>     = kappa^2 2 a cos^4(phi) + c_s^2 2 sigma^2 sin^4(phi)
//   kappa = mu (1 + e) m / 2, c_s = m / 7, phi = atan((kappa / c_s) sqrt(a) / sigma)
//   dT_tr/dt = (omega_c / 3) <dE_tr>,  dT_rot/dt = (omega_c / 3) <dE_rot>,
//   omega_c = 4 n d^2 sqrt(pi T_tr / m) (N - 1) / N (N simulated particles, uniform positions).
// The first test checks this against a Monte Carlo average of the actual impulse rule; the second
// that the always-sticking limit reproduces the constant-beta = 0 ratio 0.574 (Luding, Huthmann,
// McNamara, Zippelius 1998).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/physics/Collision.hpp"
#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {

constexpr double kE = 0.9, kMu = 0.28;
constexpr double kTheta = 0.01;  // [m^2/s^2] initial T_tr / m
constexpr double kPhi = 0.01;    // solid fraction

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

struct Closure {
  double m, d, I, e, mu, n;
  double cellFactor = 1.0;  // (N_cell - 1) / N_cell
  double omega(double Ttr) const { return 4 * n * d * d * std::sqrt(std::numbers::pi * Ttr / m) * cellFactor; }
  // Mean pair energy changes per collision (translational, rotational) [J].
  void meanChange(double Ttr, double Trot, double& dEtr, double& dErot) const {
    const double a = 2 * Ttr / m, b = d * d * Trot / (2 * I), s2 = a + b, s = std::sqrt(s2);
    const double kappa = mu * (1 + e) * m / 2, cs = m / 7.0, q = m * d * d / (4 * I);
    const double phi = std::atan((kappa / cs) * std::sqrt(a) / s);
    const double sp = std::sin(phi), cp = std::cos(phi), s4 = sp * sp * sp * sp, c4 = cp * cp * cp * cp;
    const double EJr = kappa * std::sqrt(a) * s * (std::numbers::pi / 2 - phi + std::sin(4 * phi) / 4) + cs * 2 * s2 * s4;
    const double EJ2 = kappa * kappa * 2 * a * c4 + cs * cs * 2 * s2 * s4;
    dEtr = -(1 - e * e) * Ttr - (a / s2) * EJr + EJ2 / m;
    dErot = -(b / s2) * EJr + q * EJ2 / m;
  }
  void rates(double Ttr, double Trot, double& fTr, double& fRot) const {
    double a, b;
    meanChange(Ttr, Trot, a, b);
    const double w = omega(Ttr) / 3.0;
    fTr = w * a, fRot = w * b;
  }
  // Classical RK4 of the two rate equations from (T0, R0) to each time in `times`.
  void integrate(double T0, double R0, const std::vector<double>& times, std::vector<double>& Ttr,
                 std::vector<double>& Trot, int substeps = 20) const {
    double T = T0, R = R0, t = 0;
    Ttr.clear(), Trot.clear();
    for (double tk : times) {
      const double h = (tk - t) / substeps;
      for (int s = 0; s < substeps && h > 0; ++s) {
        double k1a, k1b, k2a, k2b, k3a, k3b, k4a, k4b;
        rates(T, R, k1a, k1b);
        rates(T + 0.5 * h * k1a, R + 0.5 * h * k1b, k2a, k2b);
        rates(T + 0.5 * h * k2a, R + 0.5 * h * k2b, k3a, k3b);
        rates(T + h * k3a, R + h * k3b, k4a, k4b);
        T += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
        R += h / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
      }
      t = tk;
      Ttr.push_back(T), Trot.push_back(R);
    }
  }
  // The time-step-free form: d/dtau (T_tr, T_rot) = (<dE_tr>, <dE_rot>) / 3, tau = collisions per
  // particle (one pair collision is two particle collisions); RK4 to each tau in `taus`.
  void integrateInTau(double T0, double R0, const std::vector<double>& taus, std::vector<double>& Ttr,
                      std::vector<double>& Trot, double maxStep = 0.02) const {
    double T = T0, R = R0, u = 0;
    Ttr.clear(), Trot.clear();
    auto f = [&](double a, double b, double& fa, double& fb) {
      meanChange(a, b, fa, fb);
      fa /= 3, fb /= 3;
    };
    for (double uk : taus) {
      const int steps = std::max(1, static_cast<int>(std::ceil((uk - u) / maxStep)));
      const double h = (uk - u) / steps;
      for (int s = 0; s < steps && h > 0; ++s) {
        double k1a, k1b, k2a, k2b, k3a, k3b, k4a, k4b;
        f(T, R, k1a, k1b);
        f(T + 0.5 * h * k1a, R + 0.5 * h * k1b, k2a, k2b);
        f(T + 0.5 * h * k2a, R + 0.5 * h * k2b, k3a, k3b);
        f(T + h * k3a, R + h * k3b, k4a, k4b);
        T += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
        R += h / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
      }
      u = uk;
      Ttr.push_back(T), Trot.push_back(R);
    }
  }
  // Steady ratio r = T_rot / T_tr of the homogeneous cooling state: d ln T_tr = d ln T_rot.
  double steadyRatio() const {
    auto f = [&](double r) {
      double a, b;
      meanChange(1.0, r, a, b);
      return b / r - a;  // > 0 below the steady ratio (rotation grows relative to translation)
    };
    double lo = 1e-6, hi = 10.0;
    for (int i = 0; i < 200; ++i) {
      double mid = 0.5 * (lo + hi);
      (f(mid) > 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

Closure closureFor(const Scene& s, double e, double mu) {
  return {s.particles.mass(), s.particles.diameter, s.particles.inertia(), e, mu, kPhi / s.particles.volume()};
}

}  // namespace

// The closed-form means against a Monte Carlo average of the actual impulse rule
// (physics::impulse, applied to both partners as the NTC pair update does) over Maxwellian
// pre-collision states with the hard-sphere collision kernel |g . n|: 4 x 10^6 samples per state,
// agreement within 4 standard errors.
TEST(RoughSpheres, ClosureMatchesMonteCarloOfTheImpulseRule) {
  Scene s = scene("box", {});
  const double m = s.particles.mass(), d = s.particles.diameter, I = s.particles.inertia();
  Closure cl = closureFor(s, kE, kMu);
  const physics::ImpactParams pair{kE, kMu, 0.5 * m, m, I, d};
  std::mt19937_64 gen(20240601);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  for (double r : {0.0, 0.3, 0.6, 1.0}) {
    const double Ttr = m * kTheta, Trot = r * Ttr;
    const double sv = std::sqrt(2 * Ttr / m), sw = std::sqrt(Trot / I);
    const int S = 4000000;
    double sTr = 0, sTr2 = 0, sRot = 0, sRot2 = 0;
    const Vec3 n{0, 0, 1};
    for (int k = 0; k < S; ++k) {
      // Collision-weighted normal approach speed: Rayleigh of scale sv; tangential: Gaussian.
      double gn = sv * std::sqrt(-2.0 * std::log(1.0 - U01(gen)));
      Vec3 G{sv * N01(gen), sv * N01(gen), -gn};  // G = v_j - v_i, approaching: n . G < 0
      Vec3 wi{sw * N01(gen), sw * N01(gen), sw * N01(gen)}, wj{sw * N01(gen), sw * N01(gen), sw * N01(gen)};
      Vec3 vi = -0.5 * G, vj = 0.5 * G;
      physics::Impulse J = physics::impulse(pair, n, G, wi + wj);
      Vec3 vi1 = vi + (1.0 / m) * J.total(), vj1 = vj - (1.0 / m) * J.total();
      Vec3 dw = physics::spinChange(pair, n, J);
      Vec3 wi1 = wi + dw, wj1 = wj + dw;
      double dTr = 0.5 * m * (dot(vi1, vi1) + dot(vj1, vj1) - dot(vi, vi) - dot(vj, vj));
      double dRot = 0.5 * I * (dot(wi1, wi1) + dot(wj1, wj1) - dot(wi, wi) - dot(wj, wj));
      sTr += dTr, sTr2 += dTr * dTr, sRot += dRot, sRot2 += dRot * dRot;
    }
    double mTr = sTr / S, mRot = sRot / S;
    double seTr = std::sqrt((sTr2 / S - mTr * mTr) / S), seRot = std::sqrt((sRot2 / S - mRot * mRot) / S);
    double aTr, aRot;
    cl.meanChange(Ttr, Trot, aTr, aRot);
    std::printf("r = %.1f: <dE_tr>/T = %.5f (MC %.5f +- %.5f), <dE_rot>/T = %.5f (MC %.5f +- %.5f)\n", r, aTr / Ttr,
                mTr / Ttr, seTr / Ttr, aRot / Ttr, mRot / Ttr, seRot / Ttr);
    EXPECT_NEAR(mTr, aTr, 4 * seTr) << "r = " << r;
    EXPECT_NEAR(mRot, aRot, 4 * seRot) << "r = " << r;
  }
}

// Always sticking (mu -> infinity) is constant tangential restitution beta = 0, whose closure
// (Huthmann & Zippelius 1997; Luding et al. 1998) is linear in the temperatures:
//   <dE_tr> = -(1 - e^2) T_tr - (24/49) T_tr + (10/49) T_rot,  <dE_rot> = (10/49) T_tr - (45/49) T_rot,
// with steady ratio 0.5738 for e = 0.9.
TEST(RoughSpheres, ClosureReproducesConstantBetaZeroRatio) {
  Scene s = scene("box", {});
  Closure cl = closureFor(s, kE, 1e9);
  double r = cl.steadyRatio();
  // Root of (10/49) r^2 + (45/49 - 24/49 - (1 - e^2)) r - 10/49 = 0.
  const double A = 10.0 / 49, B = 45.0 / 49 - 24.0 / 49 - (1 - kE * kE);
  const double exact = (-B + std::sqrt(B * B + 4 * A * A)) / (2 * A);
  std::printf("beta = 0 closure: steady T_rot/T_tr = %.5f (linear theory %.5f)\n", r, exact);
  EXPECT_NEAR(r, exact, 1e-6);
  EXPECT_NEAR(exact, 0.574, 5e-4);
  Closure coulomb = closureFor(s, kE, kMu);
  std::printf("Coulomb mu = %.2f closure: steady T_rot/T_tr = %.5f\n", kMu, coulomb.steadyRatio());
}

namespace {

struct RoughRun {
  std::vector<double> time, Ttr, Trot;
  std::vector<std::int64_t> collisions;
  double seconds = 0;
};

// One run of the box through the real driver: N particles in `cells` collision cells, spin zero,
// Maxwellian at T/m = kTheta, dt = dtOmega / omega_c0, until tEndT0 Haff times t0.
RoughRun runRough(const std::string& scheme, int N, const std::string& cells, std::uint64_t seed, double dtOmega,
                  double tEndT0, const Closure& cl) {
  const double m = cl.m;
  const double w0 = 4 * cl.n * cl.d * cl.d * std::sqrt(std::numbers::pi * kTheta);
  const double t0 = 6.0 / ((1 - kE * kE) * w0);
  const double dt = dtOmega / w0, tEnd = std::round(tEndT0 * t0 / dt) * dt;
  Scene s = scene("box", {"numerics.collision_scheme=\"" + scheme + "\"", "particles.restitution=" + num(kE),
                          "particles.friction=" + num(kMu), "box.particles=" + std::to_string(N),
                          "box.solid_fraction=" + num(kPhi), "box.temperature=" + num(m * kTheta),
                          "numerics.dt=" + num(dt), "run.t_end=" + num(tEnd), "output.series_interval=" + num(10 * dt),
                          "geometry.cells=" + cells});
  TempDir dir;
  auto start = std::chrono::steady_clock::now();
  auto out = runToFile(dir, "rough.h5", s, seed);
  RoughRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  h5::File f = h5::File::openRead(out);
  r.time = f.readDoubles("/series/time");
  r.Ttr = f.readDoubles("/series/temperature_translational");
  r.Trot = f.readDoubles("/series/temperature_rotational");
  r.collisions = f.readInts("/series/collisions");
  return r;
}

struct Comparison {
  double worst = 0, worstTime = 0, endDev = 0;  // relative deviation of T_tr from the closure
  double ratio = 0, ratioFirstHalf = 0;         // mean T_rot/T_tr over the last third (and its first half)
  double closureRatio = 0;                      // the closure's T_rot/T_tr over the same samples
};

Comparison compare(const std::vector<RoughRun>& runs, Closure cl, int cellN) {
  cl.cellFactor = (cellN - 1.0) / cellN;
  const auto& t = runs[0].time;
  // Seed mean of T_tr and T_rot (same times in every run).
  std::vector<double> Ttr(t.size(), 0.0), Trot(t.size(), 0.0);
  for (const auto& r : runs)
    for (std::size_t k = 0; k < t.size(); ++k) Ttr[k] += r.Ttr[k] / runs.size(), Trot[k] += r.Trot[k] / runs.size();
  std::vector<double> cTr, cRot;
  cl.integrate(Ttr[0], Trot[0], t, cTr, cRot);
  Comparison c;
  for (std::size_t k = 0; k < t.size(); ++k) {
    double dev = Ttr[k] / cTr[k] - 1;
    if (std::fabs(dev) > std::fabs(c.worst)) c.worst = dev, c.worstTime = t[k];
  }
  c.endDev = Ttr.back() / cTr.back() - 1;
  const std::size_t from = 2 * t.size() / 3, mid = (from + t.size()) / 2;
  double s = 0, s1 = 0, sc = 0;
  for (std::size_t k = from; k < t.size(); ++k) {
    s += Trot[k] / Ttr[k];
    sc += cRot[k] / cTr[k];
    if (k < mid) s1 += Trot[k] / Ttr[k];
  }
  c.ratio = s / (t.size() - from);
  c.ratioFirstHalf = s1 / (mid - from);
  c.closureRatio = sc / (t.size() - from);
  std::printf("  closure at the end: T_tr/T0 = %.5f, T_rot/T_tr = %.4f (steady %.4f)\n", cTr.back() / Ttr[0],
              cRot.back() / cTr.back(), cl.steadyRatio());
  return c;
}

void report(const char* what, const Comparison& c, double seconds) {
  std::printf("%s: T_tr vs closure: worst %+.2f %% (t = %.3f s), at the end %+.2f %%; T_rot/T_tr over the last third "
              "%.4f, closure over the same samples %.4f (DSMC %+.1f %%); %.1f s\n",
              what, 100 * c.worst, c.worstTime, 100 * c.endDev, c.ratio, c.closureRatio,
              100 * (c.ratio / c.closureRatio - 1), seconds);
}

void checkRough(const std::vector<RoughRun>& runs, const Comparison& c) {
  for (const auto& r : runs) {
    ASSERT_EQ(r.Trot.front(), 0.0);  // spin starts at zero
    ASSERT_GT(r.collisions.back(), 0);
    ASSERT_GT(r.Trot.back(), 0.0);
  }
  EXPECT_LT(std::fabs(c.worst), 0.03);
  // Sanity band for the rotational temperature (its value is reported, not a precision claim; DSMC
  // is expected a few per cent below the closure): a sign or factor error in the spin update moves
  // it far outside.
  EXPECT_GT(c.ratio, 0.8 * c.closureRatio);
  EXPECT_LT(c.ratio, 1.05 * c.closureRatio);
}

}  // namespace

// NTC (pair-conserving), 10^5 particles in one collision cell, omega_c0 dt = 0.05, to 3 t0.
TEST(RoughSpheres, NtcFollowsTheClosure) {
  Scene s = scene("box", {});
  Closure cl = closureFor(s, kE, kMu);
  const int N = 100000;
  RoughRun r = runRough("ntc", N, "[1,1]", 41, 0.05, 3.0, cl);
  std::vector<RoughRun> runs{r};
  Comparison c = compare(runs, cl, N);
  report("NTC, 1 cell x 10^5", c, r.seconds);
  checkRough(runs, c);
}

// Nanbu (one-sided updates: energy conserved only on average, run-to-run noise about 1 % at
// 10^5 particles): the mean of 4 seeds of 5 x 10^4 particles in 10 x 10 cells (500 per cell).
TEST(RoughSpheres, NanbuFollowsTheClosure) {
  Scene s = scene("box", {});
  Closure cl = closureFor(s, kE, kMu);
  const int N = 50000, seeds = 4;
  std::vector<RoughRun> runs;
  double secs = 0;
  for (int k = 0; k < seeds; ++k) {
    runs.push_back(runRough("nanbu", N, "[10,10]", 300 + k, 0.05, 3.0, cl));
    secs += runs.back().seconds;
  }
  Comparison c = compare(runs, cl, N);  // uniform positions: E sum_c N_c (N_c - 1) = N (N - 1) / cells
  report("Nanbu, 10x10 cells x 5x10^4, 4 seeds", c, secs);
  checkRough(runs, c);
}

// The approach to the steady ratio, in the time-step-free form (tau = collisions per particle):
// the closure needs tau of about 50 to come within 1 % of its steady ratio (T_tr has then fallen
// by 5000), which at a fixed dt resolving the start would take 10^4 steps. NTC in one collision
// cell has no time-step error in tau to first order (candidate pairs are accepted on their current
// velocities, positions play no part), so this run uses omega_c0 dt = 2 and 5 x 10^4 particles up
// to omega_c0 t = 2000 (tau about 60). Checked: T_tr(tau) against the closure integrated in tau up
// to tau = 30 (within 3 %); T_rot/T_tr rises (mean over tau in [45, 60] above that over [20, 30]);
// the late ratio lies in a sanity band around the closure over the same samples and is reported.
// Not asserted: that it has settled. Beyond tau = 70 the DSMC ratio keeps rising, faster at a larger
// dt (docs/ACCURACY.md §2, an open finding).
TEST(RoughSpheres, NtcApproachToTheSteadyRatio) {
  Scene s = scene("box", {});
  Closure cl = closureFor(s, kE, kMu);
  const int N = 50000;
  const double w0 = 4 * cl.n * cl.d * cl.d * std::sqrt(std::numbers::pi * kTheta);
  const double t0 = 6.0 / ((1 - kE * kE) * w0);
  RoughRun r = runRough("ntc", N, "[1,1]", 43, 2.0, 2000.0 / (w0 * t0), cl);
  std::vector<double> tau;
  for (auto c : r.collisions) tau.push_back(static_cast<double>(c) / N);
  std::vector<double> cTr, cRot;
  cl.integrateInTau(r.Ttr[0], 0.0, tau, cTr, cRot);
  double worst = 0, worstTau = 0, a = 0, b = 0, ca = 0, cb = 0;
  int na = 0, nb = 0;
  for (std::size_t k = 0; k < tau.size(); ++k) {
    if (tau[k] <= 30) {
      double dev = r.Ttr[k] / cTr[k] - 1;
      if (std::fabs(dev) > std::fabs(worst)) worst = dev, worstTau = tau[k];
    }
    double ratio = r.Trot[k] / r.Ttr[k];
    if (tau[k] >= 20 && tau[k] <= 30) a += ratio, ca += cRot[k] / cTr[k], ++na;
    if (tau[k] >= 45 && tau[k] <= 60) b += ratio, cb += cRot[k] / cTr[k], ++nb;
  }
  ASSERT_GT(tau.back(), 58.0) << "run too short";
  ASSERT_GT(na, 2);
  ASSERT_GT(nb, 5);
  a /= na, b /= nb, ca /= na, cb /= nb;
  std::printf("NTC approach to the steady ratio (5x10^4, omega_c0 dt = 2, tau to %.1f, %.1f s): T_tr(tau) vs closure "
              "up to tau = 30: worst %+.2f %% (tau = %.1f); at tau = %.1f T_tr/T0 = %.3g (closure %.3g); "
              "T_rot/T_tr over tau in [20,30] %.4f (closure %.4f, %+.1f %%), [45,60] %.4f (closure %.4f, %+.1f %%); "
              "closure steady %.4f\n",
              tau.back(), r.seconds, 100 * worst, worstTau, tau.back(), r.Ttr.back() / r.Ttr[0], cTr.back() / r.Ttr[0],
              a, ca, 100 * (a / ca - 1), b, cb, 100 * (b / cb - 1), cl.steadyRatio());
  EXPECT_LT(std::fabs(worst), 0.03);
  EXPECT_GT(b, a);
  EXPECT_GT(b, 0.8 * cb);
  EXPECT_LT(b, 1.05 * cb);
}
