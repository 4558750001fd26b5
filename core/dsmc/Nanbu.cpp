//! Modified Nanbu (Illner-Neunzert), docs/MODEL.md §5: the collision pass and the per-cell bound of
//! the relative speed that both schemes use.
#include "core/dsmc/Collide.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <sstream>

#include "core/physics/Collision.hpp"
#include "core/dsmc/Contact.hpp"
#include "core/util/Errors.hpp"
#include "core/util/Isa.hpp"
#include "core/util/ThreadPool.hpp"

namespace riser::dsmc {

namespace {
// Modified Nanbu's test for every particle i of a cell (docs/MODEL.md §5): candidate
// k = min(floor(R N), N - 1) from the first two words of i's block; collision if k != i and
// R > (k+1)/N - P_ik, P_ik = baseSub |v_i - v_k|. Writes k and the decision per particle and
// returns the number of P_ik > 1/N. No branch and no dependence between particles: the compiler
// vectorises it (on every instruction-set path, core/util/Isa.hpp). The same arithmetic as one
// particle at a time, so the same decisions.
[[gnu::always_inline]] inline std::int64_t nanbuScreenBody(
    int N, double invN, double baseSub, const std::uint32_t* __restrict w0, const std::uint32_t* __restrict w1,
    const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
    std::int32_t* __restrict partner, std::uint8_t* __restrict hit) {
  std::int64_t violations = 0;
  for (int i = 0; i < N; ++i) {
    const double R = CounterRng::uniform(w0[i], w1[i]);
    const int kk = std::min(static_cast<int>(R * N), N - 1);
    const Vec3 g{vx[i] - vx[kk], vy[i] - vy[kk], vz[i] - vz[kk]};
    const double P = baseSub * norm(g);
    const bool other = kk != i;
    violations += other & (P > invN);
    hit[i] = other & (R > (kk + 1) * invN - P);
    partner[i] = kk;
  }
  return violations;
}

[[gnu::always_inline]] inline double relativeSpeedBoundBody(const ParticleStore& p, int o, int N) {
  // Upper bound of |g_ij| over a cell: twice the largest speed about the cell mean.
  double mean[3] = {0, 0, 0};
  for (int q = 0; q < N; ++q) mean[0] += p.vx[o + q], mean[1] += p.vy[o + q], mean[2] += p.vz[o + q];
  for (double& x : mean) x /= N;
  // The largest c^2 as the largest bit pattern (non-negative doubles order like their bits), so
  // that the loop vectorises: the same value as a floating-point max; a NaN is skipped as
  // std::max(c2max, NaN) would skip it.
  const double* __restrict vx = p.vx.data() + o;
  const double* __restrict vy = p.vy.data() + o;
  const double* __restrict vz = p.vz.data() + o;
  std::int64_t c2bits = 0;
  for (int q = 0; q < N; ++q) {
    const double ax = vx[q] - mean[0], ay = vy[q] - mean[1], az = vz[q] - mean[2];
    const double c2 = ax * ax + ay * ay + az * az;
    const std::int64_t b = c2 == c2 ? std::bit_cast<std::int64_t>(c2) : 0;
    c2bits = b > c2bits ? b : c2bits;
  }
  return 2.0 * std::sqrt(std::bit_cast<double>(c2bits));
}

}  // namespace

double relativeSpeedBound(const ParticleStore& p, int o, int N) { return runIsa<&relativeSpeedBoundBody>(p, o, N); }

Tally collideNanbu(const Params& params, const CounterRng& rng, std::int64_t step, ParticleStore& p,
                   const CellIndex& cellIndex, std::vector<Scratch>& scratchPerThread, ThreadPool* pool) {
  // Modified Nanbu (Illner-Neunzert), docs/MODEL.md §5: each particle i draws R, candidate
  // k = floor(R N); collides if k != i and R > (k+1)/N - P_ik, and only i is updated. Partners are
  // read from the velocities before this (sub-)step, so the result does not depend on the order
  // in which particles are visited.
  const int cells = static_cast<int>(cellIndex.count.size());
  const double m = params.m;
  const double base = params.base;  // Eq. 2 without |g|
  const physics::ImpactParams& pair = params.pair;
  const bool spin = params.spin;
  // Cells are independent (draws keyed by step and cell, partners within the cell), so ranges of
  // cells run as tasks, each with its thread's scratch and its own exact tally, summed after.
  auto collideCells = [&](int cBegin, int cEnd, Scratch& scratch, Tally& tally) {
    for (int c = cBegin; c < cEnd; ++c) {
      const int N = cellIndex.count[c];
      if (N < 2) continue;
      if (N >= (1 << 20)) throw SolverError("step " + std::to_string(step) + ": cell " + std::to_string(c) + " holds " + std::to_string(N) + " particles (limit 2^20)");
      const int o = cellIndex.start[c];
      const double gBound = relativeSpeedBound(p, o, N);
      int sub = 1;
      if (params.subcycling) {
        double worst = N * base * gBound;  // N P_ij bound; must be <= 1
        if (worst > 1.0) {
          // Compared in double before the conversion: a huge bound must fail, not overflow an int.
          const double need = std::ceil(worst);
          if (!(need <= params.maxSubcycles)) {
            std::ostringstream os;
            os << "step " << step << ": collision cell " << c << " needs " << need
               << " sub-cycles to keep P_ij <= 1/N (numerics.max_subcycles = " << params.maxSubcycles
               << "); reduce numerics.dt";
            throw SolverError(os.str());
          }
          sub = static_cast<int>(need);
          ++tally.subcycledCells;
        }
      }
      const double baseSub = base / sub;
      const double invN = 1.0 / N;
      // Padded to whole vector groups (the batch's remainder is done one at a time); the extra
      // blocks belong to counters no particle uses.
      const std::size_t nPad = (static_cast<std::size_t>(N) + 15) & ~std::size_t{15};
      scratch.drawWords.resize(4 * nPad);
      std::uint32_t* const words[4] = {scratch.drawWords.data(), scratch.drawWords.data() + nPad, scratch.drawWords.data() + 2 * nPad,
                                       scratch.drawWords.data() + 3 * nPad};
      scratch.partner.resize(N);
      scratch.hit.resize(N);
      const double* vx = p.vx.data() + o;
      const double* vy = p.vy.data() + o;
      const double* vz = p.vz.data() + o;
      const double* wx = p.wx.data() + o;
      const double* wy = p.wy.data() + o;
      const double* wz = p.wz.data() + o;
      for (int k = 0; k < sub; ++k) {
        // One block per particle, counter b = (k << 20) | i, all of the cell's at once.
        rng.blocks(Stream::Candidate, static_cast<std::uint64_t>(step), static_cast<std::uint32_t>(c),
                    static_cast<std::uint32_t>(k) << 20, nPad, words);
        tally.violations += runIsa<&nanbuScreenBody>(N, invN, baseSub, words[0], words[1], vx, vy, vz, scratch.partner.data(), scratch.hit.data());
        // The collisions, in the order of i. Partners are read from the velocities before this
        // (sub-)step: the new velocities wait in scratch.pending until the sub-step is done.
        scratch.pending.clear();
        // The particles that collide, in the order of i: eight decisions (bytes 0 or 1) per word,
        // the next one by its lowest set bit, so the ~95 % that do not collide cost no test each.
        static_assert(std::endian::native == std::endian::little, "byte i of a word is bits 8i..8i+7");
        const std::uint8_t* hits = scratch.hit.data();
        for (int i0 = 0; i0 < N; i0 += 8) {
          std::uint64_t word = 0;
          std::memcpy(&word, hits + i0, static_cast<std::size_t>(std::min(8, N - i0)));
          for (; word != 0; word &= word - 1) {
            const int i = i0 + (std::countr_zero(word) >> 3);
            const int kk = scratch.partner[i];
            Vec3 vi{vx[i], vy[i], vz[i]}, vk{vx[kk], vy[kk], vz[kk]};
            Vec3 g = vi - vk;
            double gmag = norm(g);
            // Geometry from the other two words of the same block (32-bit resolution is ample for
            // the impact point; one Philox evaluation per particle per step).
            Vec3 n = contactNormal(g, gmag, words[2][i] * 0x1.0p-32, words[3][i] * 0x1.0p-32);
            Vec3 wi{wx[i], wy[i], wz[i]}, wk{wx[kk], wy[kk], wz[kk]};
            physics::Impulse J = physics::impulse(pair, n, vk - vi, spin ? wi + wk : Vec3{});
            Vec3 vnew = vi + (1.0 / m) * J.total();
            Vec3 wnew = spin ? wi + physics::spinChange(pair, n, J) : wi;
            scratch.pending.push_back({o + i, vnew, wnew});
            ++tally.collisions;
          }
        }
        for (const PendingVelocity& u : scratch.pending) {
          p.vx[u.index] = u.v.x, p.vy[u.index] = u.v.y, p.vz[u.index] = u.v.z;
          if (spin) p.wx[u.index] = u.w.x, p.wy[u.index] = u.w.y, p.wz[u.index] = u.w.z;
        }
      }
    }
  };
  // Eight tasks per thread (each thread its block of eight, then what is left of the others'): a
  // dense cell's cost grows with its sub-cycles (N x sub), which the particle counts of the
  // ranges do not see.
  const int tasks = pool ? 8 * pool->size() : 1;
  std::vector<Tally> tally(tasks);
  if (tasks == 1) {
    collideCells(0, cells, scratchPerThread.at(0), tally[0]);
  } else {
    scratchPerThread.resize(std::max<std::size_t>(scratchPerThread.size(), static_cast<std::size_t>(pool->size())));
    const std::vector<int> range = balancedCellRanges(cellIndex.start, cells, tasks);
    pool->run(tasks, [&](int t, int thread) { collideCells(range[t], range[t + 1], scratchPerThread[thread], tally[t]); });
  }
  Tally sum;
  for (const Tally& t : tally) sum += t;
  return sum;
}

}  // namespace riser::dsmc
