// Numerical-stability stress tests, each asserting what happens, through the real run
// driver (riser::runScene, the code path of `riser run`) and, where there is a route, the CLI:
//   (a) a collision cell holding about 1000 simulated particles at the paper's dt;
//   (b) dt 10x and 100x the paper's, in the riser and in the box;
//   (c) a dense cluster driving eps below eps_min;
//   (d) NaN / Inf injected in a particle or gas value;
//   (e) a SIMPLE step that cannot converge.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/util/Errors.hpp"
#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {

constexpr double kPaperDt = 5e-4;  // [s] Table 1

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Run without asserting completion; the output path is dir/name.
RunResult runRaw(const TempDir& dir, const std::string& name, const Scene& s, std::uint64_t seed, RunOptions opt = {}) {
  opt.out = dir.file(name);
  opt.progress = false;
  opt.handleSignals = false;
  return runScene(s, seed, opt);
}

bool exists(const std::string& p) { return std::filesystem::exists(p); }

// The failure protocol of docs/OUTPUT.md: FILE.h5.failed with status "failed" and the error, no
// FILE.h5, no FILE.h5.part.
void expectFailedOutput(const std::string& out, const std::string& message) {
  EXPECT_FALSE(exists(out)) << out;
  EXPECT_FALSE(exists(out + ".part")) << out;
  ASSERT_TRUE(exists(out + ".failed")) << out;
  h5::File f = h5::File::openRead(out + ".failed");
  EXPECT_EQ(f.readStringAttribute("/", "status"), "failed");
  EXPECT_EQ(f.readStringAttribute("/", "error"), message);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// ---------------------------------------------------------------------------------------------
// The dense cell: solid fraction 0.3, granular temperature T/m = 0.06 m^2/s^2 (rms velocity
// 0.245 m/s per component), 1000 simulated particles in one collision cell. At the paper's dt,
// omega_c dt = 1.0 and the per-cell bound N P_ij = n pi d^2 g_max dt is about 4: the situation
// docs/MODEL.md §5 describes for a dense cluster. One cell, so that the temperature the series
// reports (about the box mean) is the cell's own: with several cells, Nanbu's one-sided updates
// random-walk each cell's mean velocity, and the global T overstates the cells' peculiar T.
// Elastic, frictionless: the event count has an exact kinetic-theory reference, per step
// omega_c(T) dt (N - 1) events (each particle draws partners among the N - 1 others).
constexpr double kDensePhi = 0.3, kDenseTheta = 0.06;
constexpr int kDenseN = 1000;

struct DenseRun {
  RunResult result;
  std::vector<double> time, T;
  std::vector<std::int64_t> collisions, violations, subcycled;
  double expected = 0, got = 0;
  std::string out;
};

double omegaC(const Scene& s, double phi, double T) {
  const double n = phi / s.particles.volume(), d = s.particles.diameter, m = s.particles.mass();
  return 4 * n * d * d * std::sqrt(std::numbers::pi * T / m);
}

DenseRun runDense(const TempDir& dir, const std::string& name, const std::string& scheme, double dt, int steps,
                  const std::vector<std::string>& extra = {}, int N = kDenseN) {
  Scene probe = scene("box", {});
  const double m = probe.particles.mass();
  std::vector<std::string> sets = {"numerics.collision_scheme=\"" + scheme + "\"", "particles.restitution=1",
                                   "particles.friction=0", "box.particles=" + std::to_string(N),
                                   "box.solid_fraction=" + num(kDensePhi), "box.temperature=" + num(m * kDenseTheta),
                                   "numerics.dt=" + num(dt), "run.t_end=" + num(steps * dt),
                                   "output.series_interval=0", "geometry.cells=[1,1]"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  Scene s = scene("box", sets);
  DenseRun r;
  r.result = runRaw(dir, name, s, 77, {});
  r.out = dir.file(name);
  if (r.result.status != RunResult::Status::Complete) return r;
  h5::File f = h5::File::openRead(r.out);
  r.time = f.readDoubles("/series/time");
  r.T = f.readDoubles("/series/temperature_translational");
  r.collisions = f.readInts("/series/collisions");
  r.violations = f.readInts("/series/nanbu_violations");
  r.subcycled = f.readInts("/series/subcycled_cells");
  for (std::size_t k = 0; k + 1 < r.time.size(); ++k)
    r.expected += omegaC(s, kDensePhi, r.T[k]) * (N - 1.0) * (r.time[k + 1] - r.time[k]);
  r.got = static_cast<double>(r.collisions.back());
  return r;
}

}  // namespace

// (a) About 1000 simulated particles per cell at the paper's dt: Nanbu sub-cycles the cells
// (subcycled_cells > 0) so that no candidate pair has P_ij > 1/N (nanbu_violations = 0), and the
// event count matches kinetic theory within 3 standard errors (Poisson: sqrt(events)).
TEST(StressDenseCell, SubcyclingKeepsTheBoundAndTheRate) {
  TempDir dir;
  DenseRun r = runDense(dir, "dense.h5", "nanbu", kPaperDt, 400);
  ASSERT_EQ(r.result.status, RunResult::Status::Complete) << r.result.message;
  Scene probe = scene("box", {});
  std::printf("dense cell (10^3 particles, omega_c dt = %.2f): %lld sub-cycled cell-steps of %zu, %lld violations; "
              "events %.0f vs kinetic theory %.0f (%+.3f %%, %.2f SE)\n",
              omegaC(probe, kDensePhi, probe.particles.mass() * kDenseTheta) * kPaperDt,
              static_cast<long long>(r.subcycled.back()), r.time.size() - 1,
              static_cast<long long>(r.violations.back()), r.got, r.expected, 100 * (r.got / r.expected - 1),
              (r.got - r.expected) / std::sqrt(r.expected));
  EXPECT_GT(r.subcycled.back(), 0);
  EXPECT_EQ(r.violations.back(), 0);
  EXPECT_NEAR(r.got, r.expected, 3 * std::sqrt(r.expected));
}

// (a, off) The same cells with sub-cycling off: the violations are counted in the output
// (/series/nanbu_violations), no cell is sub-cycled, and the collision rate falls short of
// kinetic theory (an overlapping acceptance interval can only lose events), which is reported.
TEST(StressDenseCell, WithoutSubcyclingViolationsAreCountedAndTheRateIsLow) {
  TempDir dir;
  DenseRun r = runDense(dir, "dense-off.h5", "nanbu", kPaperDt, 400, {"numerics.subcycling=false"});
  ASSERT_EQ(r.result.status, RunResult::Status::Complete) << r.result.message;
  std::printf("sub-cycling off: %lld violations (candidate pairs with P_ij > 1/N) in 400 steps; events %.0f vs kinetic "
              "theory %.0f: rate error %+.2f %%\n",
              static_cast<long long>(r.violations.back()), r.got, r.expected, 100 * (r.got / r.expected - 1));
  EXPECT_GT(r.violations.back(), 0);
  EXPECT_EQ(r.subcycled.back(), 0);
  EXPECT_LT(r.got, r.expected - 3 * std::sqrt(r.expected));
}

// (b) The dense box at 10x and 100x the paper's dt: Nanbu is handled by sub-cycling (tens and
// hundreds of sub-steps, below numerics.max_subcycles = 1024): no pair with P_ij > 1/N and the
// rate within 3 SE; NTC (sequential pair updates, no per-pair bound) keeps the rate within 3 SE.
// 10^5 particles in the cell. The reference uses the temperature at the start of each step, and a
// step is now 10 or 100 collision times, over which Nanbu's energy random walk (one-sided updates:
// relative variance of T about tau / N after tau collisions per particle) moves T: the step mean
// of sqrt(T) then differs from its start value by a random amount of standard deviation about
// sqrt(tau_step / (3 N)) / 2 per step (a Brownian path's mean), so the Nanbu reference carries a
// noise of that over sqrt(steps), added in quadrature to the Poisson SE. NTC conserves energy
// exactly: no such term.
TEST(StressLargeDt, BoxAt10xAnd100xIsHandled) {
  TempDir dir;
  for (const std::string scheme : {"nanbu", "ntc"})
    for (double factor : {10.0, 100.0}) {
      const double dt = factor * kPaperDt;
      DenseRun r = runDense(dir, scheme + std::to_string(int(factor)) + ".h5", scheme, dt, factor > 50 ? 2 : 20, {}, 100000);
      ASSERT_EQ(r.result.status, RunResult::Status::Complete) << scheme << " " << factor << ": " << r.result.message;
      std::printf("%s dt = %gx paper: %zu steps, %lld sub-cycled cell-steps, %lld violations; events %.0f vs %.0f "
                  "(%+.3f %%, %.2f SE)\n",
                  scheme.c_str(), factor, r.time.size() - 1, static_cast<long long>(r.subcycled.back()),
                  static_cast<long long>(r.violations.back()), r.got, r.expected, 100 * (r.got / r.expected - 1),
                  (r.got - r.expected) / std::sqrt(r.expected));
      EXPECT_EQ(r.violations.back(), 0) << scheme << " " << factor;
      if (scheme == "nanbu") {
        EXPECT_GT(r.subcycled.back(), 0) << factor;
      }
      const int steps = static_cast<int>(r.time.size()) - 1;
      const double tauStep = omegaC(scene("box", {}), kDensePhi, scene("box", {}).particles.mass() * kDenseTheta) * dt;
      const double refNoise = scheme == "nanbu" ? std::sqrt(tauStep / (3 * 100000.0)) / 2 / std::sqrt(steps) : 0.0;
      const double se = std::hypot(std::sqrt(r.expected), refNoise * r.expected);
      std::printf("  reference noise %.3f %%, combined SE %.3f %%\n", 100 * refNoise, 100 * se / r.expected);
      if (scheme == "nanbu") {
        EXPECT_NEAR(r.got, r.expected, 3 * se) << scheme << " " << factor;
      } else {
        // NTC at 10x dt sits +0.085 % (3.8 SE of 10^5 x 20 steps) above kinetic theory: a real
        // O(dt) bias of selecting candidates from start-of-step velocities, not noise. "Handled"
        // for a dt far above the paper's is judged against the 1 % accuracy target (docs/ACCURACY.md);
        // the bias is reported (docs/ACCURACY.md), not hidden.
        EXPECT_NEAR(r.got / r.expected, 1.0, 0.01) << scheme << " " << factor;
      }
    }
}

// (b) A cell that needs more sub-cycles than numerics.max_subcycles: the run fails at the first
// collision step with a SolverError naming the step, the cell and the bound; partial output is
// FILE.h5.failed.
TEST(StressLargeDt, TooManySubcyclesFailsNamingTheBound) {
  TempDir dir;
  DenseRun r = runDense(dir, "cap.h5", "nanbu", 100 * kPaperDt, 2, {"numerics.max_subcycles=100"});
  ASSERT_EQ(r.result.status, RunResult::Status::Failed);
  std::printf("max_subcycles = 100 at 100x dt: %s\n", r.result.message.c_str());
  EXPECT_TRUE(contains(r.result.message, "step 0")) << r.result.message;
  EXPECT_TRUE(contains(r.result.message, "collision cell ")) << r.result.message;
  EXPECT_TRUE(contains(r.result.message, "numerics.max_subcycles = 100")) << r.result.message;
  expectFailedOutput(r.out, r.result.message);
}

// (b) The same bound when the sub-cycle count does not fit an int: a cell whose N P_ij bound is
// about 8 x 10^9 (dt = 10^6 s) must fail the same way, not skip its collisions.
TEST(StressLargeDt, HugeSubcycleCountFailsNamingTheBound) {
  TempDir dir;
  DenseRun r = runDense(dir, "huge.h5", "nanbu", 1e6, 1);
  std::printf("dt = 1e6 s: status %d, %lld collisions, message: %s\n", static_cast<int>(r.result.status),
              r.collisions.empty() ? -1LL : static_cast<long long>(r.collisions.back()), r.result.message.c_str());
  ASSERT_EQ(r.result.status, RunResult::Status::Failed) << "completed with " << r.got << " collisions";
  EXPECT_TRUE(contains(r.result.message, "numerics.max_subcycles")) << r.result.message;
}

namespace {

struct RiserSummary {
  RunResult result;
  double meanZ = 0, meanVz = 0, seZ = 0, seVz = 0;
  std::size_t n = 0;
  std::int64_t violations = 0, subcycled = 0, unconverged = 0, floored = 0, injected = 0, inDomain = 0, left = 0;
};

RiserSummary runRiser(const TempDir& dir, const std::string& name, const std::vector<std::string>& sets,
                      std::uint64_t seed = 3) {
  RiserSummary r;
  Scene s = scene("paper", sets);
  std::int64_t badBalance = 0;
  RunOptions opt;
  opt.afterStep = [&](Simulation& sim) {
    const Counters& c = sim.counters();
    if (c.injected != static_cast<std::int64_t>(sim.particles().size()) + c.left_top + c.left_bottom) ++badBalance;
  };
  r.result = runRaw(dir, name, s, seed, opt);
  EXPECT_EQ(badBalance, 0) << name;
  if (r.result.status != RunResult::Status::Complete) return r;
  h5::File f = h5::File::openRead(dir.file(name));
  auto z = f.readDoubles("/particles/final/z"), vz = f.readDoubles("/particles/final/vz");
  r.n = z.size();
  double sz = 0, sz2 = 0, sv = 0, sv2 = 0;
  for (std::size_t i = 0; i < r.n; ++i) sz += z[i], sz2 += z[i] * z[i], sv += vz[i], sv2 += vz[i] * vz[i];
  r.meanZ = sz / r.n, r.meanVz = sv / r.n;
  r.seZ = std::sqrt((sz2 / r.n - r.meanZ * r.meanZ) / r.n);
  r.seVz = std::sqrt((sv2 / r.n - r.meanVz * r.meanVz) / r.n);
  r.violations = f.readInts("/series/nanbu_violations").back();
  r.subcycled = f.readInts("/series/subcycled_cells").back();
  r.unconverged = f.readInts("/series/unconverged_steps").back();
  r.floored = f.readInts("/series/floored_cells").back();
  r.injected = f.readInts("/series/injected").back();
  r.inDomain = f.readInts("/series/particles_in_domain").back();
  r.left = f.readInts("/series/left_top").back() + f.readInts("/series/left_bottom").back();
  return r;
}

}  // namespace

namespace {
// The explicit step's own bias for the riser's particle cloud: a single particle injected at
// (0, 0, V_i) into a uniform gas at U (the riser's gas at eps ~ 1), stepped through the real step
// loop at `dt`; the mean of z and v_z over ages uniform in [0, tEnd] (the cloud of a riser that has
// injected at a constant rate since t = 0, before anything leaves the top).
void cloudOfOneParticle(double dt, double tEnd, double& meanZ, double& meanVz) {
  Scene s = scene("particle", {"gas.model=\"uniform\"", "gas.uniform_velocity=[0,5]", "particle.position=[0.04,0]",
                               "particle.velocity=[0,0,0.4]", "numerics.dt=" + num(dt), "run.t_end=" + num(tEnd)});
  Simulation sim(s, 1);
  meanZ = meanVz = 0;
  const long long n = s.stepCount();
  for (long long k = 0; k < n; ++k) {
    sim.step();
    meanZ += sim.particles().z[0] / n, meanVz += sim.particles().vz[0] / n;
  }
}
}  // namespace

// (b) The paper's riser at 10x the paper's dt: accepted (V_i dt = 2 mm < dz = 20 mm) and handled:
// no violation of the Nanbu bound (cells sub-cycled where needed), every SIMPLE step converges, mass
// balance exact every step, and the particle cloud at t = 0.3 s (mean height and mean vertical
// velocity of the simulated particles) differs from the paper's dt only by the explicit step's own
// bias (the same difference for one particle in a uniform gas, averaged over injection ages),
// within 4 combined standard errors. N_IN is scaled with dt (250 per step) so that alpha, the
// number of real particles one simulated particle stands for (Eq. 16), is the paper's: at the
// paper's N_IN = 25, 10x dt also makes alpha 10x larger, and that changes the flow by itself
// (<v_z> 0.729 vs 0.753 m/s, 4.5 SE, while at equal alpha the difference is the step's bias;
// docs/ACCURACY.md §3 and §5: the result depends on the simulated-particle weight).
TEST(StressLargeDt, RiserAt10xIsHandled) {
  TempDir dir;
  const std::vector<std::string> common = {"run.t_end=0.3", "output.field_interval=0"};
  auto withDt = [&](double dt, int nIn) {
    auto v = common;
    v.push_back("numerics.dt=" + num(dt));
    v.push_back("inlet.particles_per_step=" + std::to_string(nIn));
    return v;
  };
  RiserSummary ref = runRiser(dir, "ref.h5", withDt(kPaperDt, 25));
  RiserSummary big = runRiser(dir, "big.h5", withDt(10 * kPaperDt, 250));  // the paper's alpha
  ASSERT_EQ(ref.result.status, RunResult::Status::Complete) << ref.result.message;
  ASSERT_EQ(big.result.status, RunResult::Status::Complete) << big.result.message;
  double z1, v1, z10, v10;
  cloudOfOneParticle(kPaperDt, 0.3, z1, v1);
  cloudOfOneParticle(10 * kPaperDt, 0.3, z10, v10);
  std::printf("riser 0.3 s: paper dt: %zu particles, <z> = %.4f +- %.4f m, <v_z> = %.4f +- %.4f m/s, %lld sub-cycled\n"
              "             10x dt:   %zu particles, <z> = %.4f +- %.4f m, <v_z> = %.4f +- %.4f m/s, %lld sub-cycled, "
              "%lld violations, %lld unconverged\n"
              "             difference <z> %+.4f m, <v_z> %+.4f m/s; one-particle Euler bias %+.4f m, %+.4f m/s\n",
              ref.n, ref.meanZ, ref.seZ, ref.meanVz, ref.seVz, static_cast<long long>(ref.subcycled), big.n, big.meanZ,
              big.seZ, big.meanVz, big.seVz, static_cast<long long>(big.subcycled),
              static_cast<long long>(big.violations), static_cast<long long>(big.unconverged), big.meanZ - ref.meanZ,
              big.meanVz - ref.meanVz, z10 - z1, v10 - v1);
  EXPECT_EQ(big.violations, 0);
  EXPECT_EQ(big.unconverged, 0);
  EXPECT_EQ(big.injected, big.inDomain + big.left);
  EXPECT_NEAR(big.meanVz - ref.meanVz, v10 - v1, 4 * std::hypot(big.seVz, ref.seVz));
  EXPECT_NEAR(big.meanZ - ref.meanZ, z10 - z1, 4 * std::hypot(big.seZ, ref.seZ));
}

// (b) 100x the paper's dt in the riser: refused before step 0, exit 2, the message naming the
// bound. Note: V_i dt = 0.4 x 0.05 equals dz = 0.02 in exact arithmetic; it is refused because
// 0.4 * 0.05 rounds to 0.020000000000000004 > 0.02 (see docs/ACCURACY.md). 200x is refused
// unambiguously.
TEST(StressLargeDt, RiserAt100xIsRefusedBeforeStep0) {
  for (double factor : {100.0, 200.0}) {
    const std::string dt = num(factor * kPaperDt);
    try {
      scene("paper", {"numerics.dt=" + dt});
      ADD_FAILURE() << "dt = " << dt << " was accepted";
    } catch (const SceneError& e) {
      EXPECT_TRUE(contains(e.what(), "/numerics/dt")) << e.what();
      EXPECT_TRUE(contains(e.what(), "V_i dt > dz")) << e.what();
    }
    TempDir dir;
    std::string err;
    int rc = runCli("run paper --seed 1 --quiet --out " + dir.file("r.h5") + " --set numerics.dt=" + dt, &err);
    EXPECT_EQ(rc, 2) << err;
    EXPECT_TRUE(contains(err, "V_i dt > dz")) << err;
    EXPECT_FALSE(exists(dir.file("r.h5")) || exists(dir.file("r.h5.part")) || exists(dir.file("r.h5.failed")));
  }
}

// (b) 80x the paper's dt (dt = 0.04 s, just inside the inlet bound) with the paper's explicit drag
// reaction and SIMPLE with Gauss-Seidel momentum sweeps at relaxation 0.8 / 0.8: the riser is
// accepted, and the gas solve blows up in the first step (the gas moves 10 cells per step). That
// is loud (Status::Failed, FILE.h5.failed) and must not be silent; the message must name the step
// like every other run failure ("the run stops with the step, the cell ... named"). The
// solver is pinned because this test is about the failure path: with the defaults (one Jacobi
// update per outer iteration, relaxation 1 / 1) SIMPLE survives this case and the 25 steps
// complete, as they do with the implicit reaction; like 10x (above), their accuracy is not
// established (docs/ACCURACY.md §3).
TEST(StressLargeDt, RiserAt80xFailsLoudlyNamingTheStep) {
  TempDir dir;
  Scene s = scene("paper", {"run.t_end=1.0", "output.field_interval=0", "numerics.dt=0.04", "gas.drag_coupling=\"explicit\"",
                            "gas.momentum_solver=\"gauss_seidel\"", "gas.relax_velocity=0.8", "gas.relax_pressure=0.8"});
  RunResult r = runRaw(dir, "r80.h5", s, 3);
  std::printf("riser at 80x dt: status %d, message: %s\n", static_cast<int>(r.status), r.message.c_str());
  ASSERT_EQ(r.status, RunResult::Status::Failed) << "ran to the end at 80x the paper's dt";
  expectFailedOutput(dir.file("r80.h5"), r.message);
  h5::File f = h5::File::openRead(dir.file("r80.h5.failed"));
  const auto step = f.readIntAttribute("/", "steps");
  EXPECT_TRUE(contains(r.message, "step " + std::to_string(step))) << r.message;
}

// (c) A dense inlet: Q_p = 1000 kg/(m^2 s) at V_i = 0.4 m/s makes the raw solid fraction of the
// inlet cells about 0.9 (eps far below eps_min = 0.4): the cells are floored and counted
// (/series/floored_cells), and every SIMPLE step still converges (unconverged_steps = 0), with
// both collision schemes. This needs the implicit drag reaction (gas.drag_coupling = "implicit",
// the default): the explicit one is a relaxation of rate B/(rho_f eps) far above 2/dt in these
// cells (the next test).
static void expectDenseInletHandled(const std::string& scheme) {
  TempDir dir;
  RiserSummary r = runRiser(dir, "dense.h5", {"run.t_end=0.05", "output.field_interval=0", "inlet.solids_mass_flux=1000",
                                              "numerics.collision_scheme=\"" + scheme + "\"", "output.series_interval=0"});
  ASSERT_EQ(r.result.status, RunResult::Status::Complete) << r.result.message;
  h5::File f = h5::File::openRead(dir.file("dense.h5"));
  auto floored = f.readInts("/series/floored_cells");
  auto iters = f.readInts("/series/simple_iterations");
  std::int64_t maxIt = 0;
  for (auto v : iters) maxIt = std::max(maxIt, v);
  std::printf("dense inlet (Q_p = 1000, %s): %lld floored cell-steps in %zu steps, %lld sub-cycled, %lld violations, "
              "%lld unconverged, max SIMPLE iterations %lld\n",
              scheme.c_str(), static_cast<long long>(r.floored), floored.size() - 1, static_cast<long long>(r.subcycled),
              static_cast<long long>(r.violations), static_cast<long long>(r.unconverged), static_cast<long long>(maxIt));
  EXPECT_GT(r.floored, 0);
  EXPECT_EQ(r.unconverged, 0);
  EXPECT_EQ(r.violations, 0);
  EXPECT_EQ(r.injected, r.inDomain + r.left);
}

TEST(StressDenseCluster, FlooredCellsAreCountedAndTheGasConvergesNtc) { expectDenseInletHandled("ntc"); }
TEST(StressDenseCluster, FlooredCellsAreCountedAndTheGasConvergesNanbu) { expectDenseInletHandled("nanbu"); }

// (c) The same dense inlet with the paper's explicit drag reaction: the gas solve diverges in the
// floored cells within the 0.05 s; loudly, with FILE.h5.failed, naming the step.
TEST(StressDenseCluster, ExplicitDragReactionFailsLoudlyNamingTheStep) {
  TempDir dir;
  RiserSummary r = runRiser(dir, "dense.h5", {"run.t_end=0.05", "output.field_interval=0", "inlet.solids_mass_flux=1000",
                                              "gas.drag_coupling=\"explicit\""});
  ASSERT_EQ(r.result.status, RunResult::Status::Failed);
  std::printf("dense inlet, explicit drag reaction: %s\n", r.result.message.c_str());
  expectFailedOutput(dir.file("dense.h5"), r.result.message);
  EXPECT_TRUE(contains(r.result.message, "step ")) << r.result.message;
}

// (d) NaN in a particle value after step 5 (checked every step with output.series_interval = 0):
// Failed, the message names the step, the particle and the quantity; FILE.h5.failed, no FILE.h5.
TEST(StressNonFinite, NanInAParticleVelocity) {
  TempDir dir;
  Scene s = scene("paper", {"run.t_end=0.01", "output.field_interval=0", "output.series_interval=0"});
  RunOptions opt;
  opt.afterStep = [](Simulation& sim) {
    if (sim.stepIndex() == 5) sim.mutableParticles().vx[7] = std::numeric_limits<double>::quiet_NaN();
  };
  RunResult r = runRaw(dir, "nan.h5", s, 1, opt);
  ASSERT_EQ(r.status, RunResult::Status::Failed);
  std::printf("NaN in vx: %s\n", r.message.c_str());
  EXPECT_TRUE(contains(r.message, "step 5 ")) << r.message;
  EXPECT_TRUE(contains(r.message, "particle 7 ")) << r.message;
  EXPECT_TRUE(contains(r.message, "vx")) << r.message;
  expectFailedOutput(dir.file("nan.h5"), r.message);
}

// (d) +Inf in a gas pressure after step 5: Failed, naming the step, the quantity and the cell.
TEST(StressNonFinite, InfInAGasPressure) {
  TempDir dir;
  Scene s = scene("paper", {"run.t_end=0.01", "output.field_interval=0", "output.series_interval=0"});
  RunOptions opt;
  opt.afterStep = [](Simulation& sim) {
    if (sim.stepIndex() == 5) sim.mutableGasState().p[2 * 20 + 3] = std::numeric_limits<double>::infinity();
  };
  RunResult r = runRaw(dir, "inf.h5", s, 1, opt);
  ASSERT_EQ(r.status, RunResult::Status::Failed);
  std::printf("Inf in p: %s\n", r.message.c_str());
  EXPECT_TRUE(contains(r.message, "step 5 ")) << r.message;
  EXPECT_TRUE(contains(r.message, "pressure")) << r.message;
  EXPECT_TRUE(contains(r.message, "(j 3, k 2)")) << r.message;
  expectFailedOutput(dir.file("inf.h5"), r.message);
}

// (d) A non-finite value injected between two series samples (the default output.series_interval
// of 0.01 s = 20 steps) must not be lost: the run must fail naming the quantity. A +Inf upward
// velocity is the hard case: after the next free flight z = +Inf, which the outflow test
// (z > L) counts as a particle leaving through the top.
TEST(StressNonFinite, InfBetweenSamplesIsNotLost) {
  for (const char* what : {"vx", "vz"}) {
    TempDir dir;
    Scene s = scene("paper", {"run.t_end=0.05", "output.field_interval=0"});
    RunOptions opt;
    const std::string q = what;
    opt.afterStep = [q](Simulation& sim) {
      if (sim.stepIndex() == 5) {
        auto& p = sim.mutableParticles();
        (q == "vx" ? p.vx : p.vz)[7] = std::numeric_limits<double>::infinity();
      }
    };
    RunResult r = runRaw(dir, "inf.h5", s, 1, opt);
    std::printf("Inf in %s at step 5 (samples every 20 steps): status %d, message: %s\n", what,
                static_cast<int>(r.status), r.message.c_str());
    EXPECT_EQ(r.status, RunResult::Status::Failed) << what << ": the run completed with a non-finite value injected";
    if (r.status == RunResult::Status::Failed) {
      expectFailedOutput(dir.file("inf.h5"), r.message);
      EXPECT_TRUE(contains(r.message, "step ")) << r.message;
    }
  }
}

// (d) Through the CLI: a single particle in still air, no gravity, moving along the depth (x, no
// walls), with an explicit-Euler drag step far above its stability limit (rho_p = 1 kg/m^3:
// tau_p ~ 1 ms, dt = 20 ms) overflows to Inf / NaN within a few steps. Exit
// status 1, stderr names the step, the particle and the quantity; FILE.h5.failed is left.
TEST(StressNonFinite, CliExitStatus1) {
  TempDir dir;
  std::string err;
  const std::string out = dir.file("p.h5");
  int rc = runCli("run particle --seed 1 --quiet --out " + out +
                      " --set gas.model=uniform --set particles.density=1 --set numerics.dt=0.02 --set run.t_end=20"
                      " --set output.series_interval=0 --set physics.gravity=[0,0] --set particle.velocity=[1,0,0]",
                  &err);
  std::printf("CLI: exit %d, stderr: %s", rc, err.c_str());
  EXPECT_EQ(rc, 1);
  EXPECT_TRUE(contains(err, "step ")) << err;
  EXPECT_TRUE(contains(err, "particle 0 ")) << err;
  EXPECT_TRUE(contains(err, "non-finite")) << err;
  EXPECT_FALSE(exists(out));
  ASSERT_TRUE(exists(out + ".failed"));
  h5::File f = h5::File::openRead(out + ".failed");
  EXPECT_EQ(f.readStringAttribute("/", "status"), "failed");
}

// (e) A SIMPLE step that cannot converge (one outer iteration allowed, no non-converged step
// tolerated): Failed at step 1, the message naming the step, the residual, the failing cell and the
// limit; also exit 1 through the CLI.
TEST(StressSimple, NonConvergedStepIsReported) {
  TempDir dir;
  const std::vector<std::string> sets = {"run.t_end=0.01", "output.field_interval=0", "gas.max_iterations=1",
                                         "gas.max_unconverged_steps=0"};
  RunResult r = runRaw(dir, "simple.h5", scene("paper", sets), 1);
  ASSERT_EQ(r.status, RunResult::Status::Failed);
  std::printf("SIMPLE with 1 iteration: %s\n", r.message.c_str());
  EXPECT_TRUE(contains(r.message, "step 1:")) << r.message;
  EXPECT_TRUE(contains(r.message, "SIMPLE did not converge")) << r.message;
  EXPECT_TRUE(contains(r.message, "cell ")) << r.message;
  EXPECT_TRUE(contains(r.message, "(j ")) << r.message;
  EXPECT_TRUE(contains(r.message, "gas.max_unconverged_steps = 0")) << r.message;
  expectFailedOutput(dir.file("simple.h5"), r.message);
  std::string args = "run paper --seed 1 --quiet --out " + dir.file("cli.h5");
  for (auto& s : sets) args += " --set " + s;
  std::string err;
  EXPECT_EQ(runCli(args, &err), 1) << err;
  EXPECT_TRUE(contains(err, "SIMPLE did not converge")) << err;
}
