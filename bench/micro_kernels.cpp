// Google Benchmark micro-benchmarks of the per-particle kernels (issue 5). Not in the default
// suite: build/bin/riser_micro_bench.
#include <benchmark/benchmark.h>

#include <numbers>
#include <random>
#include <vector>

#include "core/particles/Rng.hpp"
#include "core/physics/Collision.hpp"
#include "core/physics/Drag.hpp"
#include "core/physics/Lift.hpp"
#include "core/physics/Torque.hpp"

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

BENCHMARK_MAIN();
