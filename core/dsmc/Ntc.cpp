//! Bird's no-time-counter scheme with pair updates (docs/MODEL.md §5).
#include "core/dsmc/Collide.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/physics/Collision.hpp"
#include "core/dsmc/Contact.hpp"
#include "core/util/Errors.hpp"

namespace riser::dsmc {

Tally collideNtc(const Params& params, const CounterRng& rng, std::int64_t step, ParticleStore& p,
                 const CellIndex& cellIndex) {
  // Bird's no-time-counter scheme with pair updates: N(N-1)/2 (n/N) pi d^2 g_max dt candidate
  // pairs per cell (stochastically rounded), each accepted with probability |g|/g_max. g_max is
  // an upper bound (twice the largest speed about the cell mean), so the rejection is exact.
  const int cells = static_cast<int>(cellIndex.count.size());
  const double m = params.m, base = params.base;
  const physics::ImpactParams& pair = params.pair;
  const bool spin = params.spin;
  Tally tally;
  for (int c = 0; c < cells; ++c) {
    const int N = cellIndex.count[c];
    if (N < 2) continue;
    const int o = cellIndex.start[c];
    const double gmax = relativeSpeedBound(p, o, N);
    if (gmax == 0.0) continue;
    const double expected = 0.5 * N * (N - 1.0) * base * gmax;
    auto r0 = rng.uniform2(Stream::NtcPair, static_cast<std::uint64_t>(step), static_cast<std::uint32_t>(c), 0xffffffffu);
    const double candidates = std::floor(expected + r0[0]);
    if (candidates > 4e9) throw SolverError("step " + std::to_string(step) + ": NTC cell " + std::to_string(c) + " needs too many candidate pairs; reduce numerics.dt");
    const auto nc = static_cast<std::uint32_t>(candidates);
    for (std::uint32_t q = 0; q < nc; ++q) {
      auto blk = rng.block(Stream::NtcPair, static_cast<std::uint64_t>(step), static_cast<std::uint32_t>(c), q);
      int i = std::min(static_cast<int>(CounterRng::uniform(blk[0], blk[1]) * N), N - 1);
      int j = (i + 1 + std::min(static_cast<int>(CounterRng::uniform(blk[2], blk[3]) * (N - 1)), N - 2)) % N;
      auto acc = rng.block(Stream::NtcAccept, static_cast<std::uint64_t>(step), static_cast<std::uint32_t>(c), q);
      Vec3 vi{p.vx[o + i], p.vy[o + i], p.vz[o + i]}, vj{p.vx[o + j], p.vy[o + j], p.vz[o + j]};
      Vec3 g = vi - vj;
      double gmag = norm(g);
      if (!(CounterRng::uniform(acc[0], acc[1]) * gmax < gmag)) continue;
      // The contact geometry of an accepted pair from its own stream, keyed like the pair.
      auto geo = rng.uniform2(Stream::NtcContact, static_cast<std::uint64_t>(step), static_cast<std::uint32_t>(c), q);
      Vec3 n = contactNormal(g, gmag, geo[0], geo[1]);
      Vec3 wi{p.wx[o + i], p.wy[o + i], p.wz[o + i]}, wj{p.wx[o + j], p.wy[o + j], p.wz[o + j]};
      physics::Impulse J = physics::impulse(pair, n, vj - vi, spin ? wi + wj : Vec3{});
      Vec3 vi1 = vi + (1.0 / m) * J.total(), vj1 = vj - (1.0 / m) * J.total();
      p.vx[o + i] = vi1.x, p.vy[o + i] = vi1.y, p.vz[o + i] = vi1.z;
      p.vx[o + j] = vj1.x, p.vy[o + j] = vj1.y, p.vz[o + j] = vj1.z;
      if (spin) {
        // Partner: normal -n, impulse -J, so its spin changes by (d/2I)(-n) x (-J) = (d/2I) n x J.
        Vec3 dw = physics::spinChange(pair, n, J);
        Vec3 wi1 = wi + dw, wj1 = wj + dw;
        p.wx[o + i] = wi1.x, p.wy[o + i] = wi1.y, p.wz[o + i] = wi1.z;
        p.wx[o + j] = wj1.x, p.wy[o + j] = wj1.y, p.wz[o + j] = wj1.z;
      }
      tally.collisions += 2;
    }
  }
  return tally;
}

}  // namespace riser::dsmc
