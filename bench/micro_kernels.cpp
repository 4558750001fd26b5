// Google Benchmark micro-benchmarks of the per-particle kernels, of the move kernel and the Nanbu step on a riser
// state, and of one SIMPLE step (docs/PERFORMANCE.md). Not in
// the default suite: build/bin/riser_micro_bench.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/gas/Coupling.hpp"
#include "core/gas/Simple.hpp"
#include "core/particles/Rng.hpp"
#include "core/physics/Collision.hpp"
#include "core/physics/Drag.hpp"
#include "core/physics/Lift.hpp"
#include "core/physics/Torque.hpp"
#include "core/run/Simulation.hpp"
#include "core/scene/Scene.hpp"

using namespace riser;
using namespace riser::physics;

namespace {
std::vector<double> speeds(std::size_t n) {
  std::mt19937_64 g(1);
  std::uniform_real_distribution<double> u(0.0, 8.0);
  std::vector<double> v(n);
  for (auto& x : v) x = u(g);
  return v;
}
}  // namespace

static void BM_DragFactor(benchmark::State& st) {
  DragParams p{1.205, 1.515e-5, 5e-4, std::numbers::pi * 25e-8 / 4};
  auto v = speeds(4096);
  for (auto _ : st)
    for (double s : v) benchmark::DoNotOptimize(dragFactor(p, s));
  st.SetItemsProcessed(st.iterations() * v.size());
}
BENCHMARK(BM_DragFactor);

static void BM_TorqueFactor(benchmark::State& st) {
  TorqueParams p{1.205, 1.515e-5, 5e-4};
  auto v = speeds(4096);
  for (auto _ : st)
    for (double s : v) benchmark::DoNotOptimize(torqueFactor(p, 500 * s));
  st.SetItemsProcessed(st.iterations() * v.size());
}
BENCHMARK(BM_TorqueFactor);

static void BM_Magnus(benchmark::State& st) {
  LiftParams p{1.205, 1.205 * 1.515e-5, 5e-4, std::numbers::pi * 25e-8 / 4};
  auto v = speeds(4096);
  for (auto _ : st)
    for (double s : v) benchmark::DoNotOptimize(magnusForce(p, Vec3{0.1, 0.2, s}, s + 0.1, Vec3{100 * s, 3, 1}));
  st.SetItemsProcessed(st.iterations() * v.size());
}
BENCHMARK(BM_Magnus);

static void BM_PairImpulse(benchmark::State& st) {
  const double m = 1.7148e-7, d = 5e-4;
  ImpactParams p{0.94, 0.28, m / 2, m, m * d * d / 10, d};
  auto v = speeds(4096);
  for (auto _ : st)
    for (double s : v)
      benchmark::DoNotOptimize(impulse(p, Vec3{0, 0.6, 0.8}, Vec3{0.1, -s, 0.3}, Vec3{10, 20 * s, 5}).total());
  st.SetItemsProcessed(st.iterations() * v.size());
}
BENCHMARK(BM_PairImpulse);

static void BM_PhiloxBlock(benchmark::State& st) {
  CounterRng rng(12345);
  std::uint32_t i = 0;
  for (auto _ : st) {
    auto b = rng.block(Stream::Candidate, 77, 5, i++);
    benchmark::DoNotOptimize(b);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_PhiloxBlock);

// The batched form the DSMC uses: one cell's worth of blocks (64) per call, per block.
static void BM_PhiloxBatch(benchmark::State& st) {
  CounterRng rng(12345);
  constexpr std::size_t n = 64;
  std::vector<std::uint32_t> w0(n), w1(n), w2(n), w3(n);
  std::uint32_t* w[4] = {w0.data(), w1.data(), w2.data(), w3.data()};
  std::uint32_t a = 0;
  for (auto _ : st) {
    rng.blocks(Stream::Candidate, 77, a++, 0, n, w);
    benchmark::DoNotOptimize(w0.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n);
}
BENCHMARK(BM_PhiloxBatch);

// One SIMPLE gas step on the riser grid (20 x 100, dt 5e-4, U = 5) with the scene's defaults
// (relaxation 1 / 1, one Jacobi update; Arg 1: Gauss-Seidel at 0.8 / 0.8, the old defaults; Arg 2:
// Jacobi at Patankar's steady-state pair 0.7 / 0.3; Arg 3: Jacobi at 0.8 / 0.8, which suits the
// riser's CFL of about 0.1), in a synthetic developed load: a dense blob rising through a dilute
// suspension, with cell noise of the size of the DSMC's (4e-4 in eps per step), the particles'
// drag as the force and its derivative for the implicit reaction. Warmed up for 200 steps;
// reports the SIMPLE iterations and the factorizations of the pressure correction per step.
static void BM_SimpleStep(benchmark::State& st) {
  using namespace riser::gas;
  const GasGrid g = gridOf(riser::Geometry{});
  SimpleSettings set;
  set.superficial_velocity = 5;
  const double relax[4][2] = {{1.0, 1.0}, {0.8, 0.8}, {0.7, 0.3}, {0.8, 0.8}};
  set.relax_velocity = relax[st.range(0)][0];
  set.relax_pressure = relax[st.range(0)][1];
  set.momentum_solver = st.range(0) == 1 ? MomentumSolver::GaussSeidel : MomentumSolver::Jacobi;
  SimpleSolver solver(g, set);
  GasState s;
  solver.initialise(s);
  CellFields f;
  std::vector<double> eps(g.cells()), fy(g.cells()), fz(g.cells()), B(g.cells()), noise(g.cells(), 0.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double dt = 5e-4, rhoP = 2620, grav = 9.81, vt = 3.83, vp = 1.0;
  long n = 0;
  auto load = [&] {
    const double t = n * dt, y0 = 0.04 + 0.02 * std::sin(4 * std::numbers::pi * t), z0 = 0.4 + std::fmod(t, 1.2);
    solver.cellFields(s, f);
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j) {
        const int c = k * g.ny + j;
        const double y = (j + 0.5) * g.dy, z = (k + 0.5) * g.dz;
        const double r2 = std::pow((y - y0) / 0.015, 2) + std::pow((z - z0) / 0.1, 2);
        noise[c] = 0.945 * noise[c] + 0.327 * 1.2e-3 * normal(rng);
        eps[c] = std::clamp(0.97 - 0.01 * z - 0.12 * std::exp(-r2) + noise[c], 0.4, 1.0);
        B[c] = (1 - eps[c]) * rhoP * grav / vt;
        fz[c] = -B[c] * (f.uz[c] - vp);
        fy[c] = -B[c] * f.uy[c];
      }
    ++n;
  };
  for (int w = 0; w < 200; ++w) {
    load();
    solver.step(s, eps, fy, fz, dt, &B);
  }
  long iterations = 0, factorizations = 0;
  for (auto _ : st) {
    st.PauseTiming();
    load();
    st.ResumeTiming();
    const SimpleReport r = solver.step(s, eps, fy, fz, dt, &B);
    iterations += r.iterations;
    factorizations += r.factorizations;
  }
  st.counters["SIMPLE_it"] = benchmark::Counter(double(iterations) / double(st.iterations()));
  st.counters["factor"] = benchmark::Counter(double(factorizations) / double(st.iterations()));
}
BENCHMARK(BM_SimpleStep)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// The step's own kernels on a riser state: the paper's scene (U = 5, W = 80 mm, Q_p = 25) run for
// 1 s (2000 steps, about 45,000 simulated particles on their way up), built once. Each iteration
// runs one phase through Simulation::runPhase on the current state, so these time exactly the
// code of step(): the fused move kernel (free flight with every fluid force, walls, the sort's
// classification) with the counting sort after it, and one modified-Nanbu collision pass over
// all cells (sub-cycling included). Items are particle-updates: ns per particle per phase.
namespace {
Simulation& riserState() {
  static Simulation* sim = [] {
    Scene sc = loadScene("paper", {"run.t_end=1.0"});
    auto* s = new Simulation(sc, 20261215);
    for (long k = 0; k < sc.stepCount(); ++k) s->step();
    return s;
  }();
  return *sim;
}
}  // namespace

static void BM_MoveAndSort(benchmark::State& st) {
  Simulation& sim = riserState();
  const Simulation::State start = sim.saveState();
  std::size_t items = 0;
  for (auto _ : st) {
    items += sim.particles().size();
    sim.runPhase(Simulation::Phase::MoveAndSort);
    if (sim.particles().size() + 500 < start.particles.size()) {  // keep the load of the 1 s state
      st.PauseTiming();
      sim.restoreState(start);
      st.ResumeTiming();
    }
  }
  sim.restoreState(start);
  st.SetItemsProcessed(static_cast<std::int64_t>(items));
  st.counters["particles"] = double(sim.particles().size());
}
BENCHMARK(BM_MoveAndSort)->Unit(benchmark::kMicrosecond);

static void BM_NanbuCollisions(benchmark::State& st) {
  Simulation& sim = riserState();
  const Simulation::State start = sim.saveState();
  std::size_t items = 0;
  for (auto _ : st) {
    items += sim.particles().size();
    sim.runPhase(Simulation::Phase::Collide);  // the same step's draws on ever-changing velocities
  }
  sim.restoreState(start);
  st.SetItemsProcessed(static_cast<std::int64_t>(items));
  st.counters["particles"] = double(sim.particles().size());
}
BENCHMARK(BM_NanbuCollisions)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
