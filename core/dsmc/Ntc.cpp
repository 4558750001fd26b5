#include "core/run/Simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/physics/Collision.hpp"
#include "core/util/Errors.hpp"
#include "core/dsmc/Contact.hpp"

namespace riser {

using physics::ImpactParams;

void Simulation::collideNtc() {
  // Bird's no-time-counter scheme with pair updates: N(N-1)/2 (n/N) pi d^2 g_max dt candidate
  // pairs per cell (stochastically rounded), each accepted with probability |g|/g_max. g_max is
  // an upper bound (twice the largest speed about the cell mean), so the rejection is exact.
  const auto& s = scene_;
  const int cells = coupling_.grid.cells();
  const double d = s.particles.diameter, m = s.particles.mass(), I = s.particles.inertia();
  const double base = s.numberDensityPerSimulated() * std::numbers::pi * d * d * s.numerics.dt;
  const ImpactParams pair{s.particles.restitution, s.particles.friction, 0.5 * m, m, I, d};
  const bool spin = active_.spin;
  for (int c = 0; c < cells; ++c) {
    const int N = cells_.count[c];
    if (N < 2) continue;
    const int o = cells_.start[c];
    const double gmax = relativeSpeedBound(o, N);
    if (gmax == 0.0) continue;
    const double expected = 0.5 * N * (N - 1.0) * base * gmax;
    auto r0 = rng_.uniform2(Stream::NtcPair, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(c), 0xffffffffu);
    const double candidates = std::floor(expected + r0[0]);
    if (candidates > 4e9) throw SolverError("step " + std::to_string(step_) + ": NTC cell " + std::to_string(c) + " needs too many candidate pairs; reduce numerics.dt");
    const auto nc = static_cast<std::uint32_t>(candidates);
    for (std::uint32_t q = 0; q < nc; ++q) {
      auto blk = rng_.block(Stream::NtcPair, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(c), q);
      int i = std::min(static_cast<int>(CounterRng::uniform(blk[0], blk[1]) * N), N - 1);
      int j = (i + 1 + std::min(static_cast<int>(CounterRng::uniform(blk[2], blk[3]) * (N - 1)), N - 2)) % N;
      auto acc = rng_.block(Stream::NtcGeometry, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(c), q);
      Vec3 vi{p_.vx[o + i], p_.vy[o + i], p_.vz[o + i]}, vj{p_.vx[o + j], p_.vy[o + j], p_.vz[o + j]};
      Vec3 g = vi - vj;
      double gmag = norm(g);
      if (!(CounterRng::uniform(acc[0], acc[1]) * gmax < gmag)) continue;
      // Geometry from the two remaining words of the acceptance block plus one more block.
      auto geo = rng_.uniform2(Stream::NtcGeometry, static_cast<std::uint64_t>(step_) ^ (1ULL << 39), static_cast<std::uint32_t>(c), q);
      Vec3 n = contactNormal(g, gmag, geo[0], geo[1]);
      Vec3 wi{p_.wx[o + i], p_.wy[o + i], p_.wz[o + i]}, wj{p_.wx[o + j], p_.wy[o + j], p_.wz[o + j]};
      physics::Impulse J = physics::impulse(pair, n, vj - vi, spin ? wi + wj : Vec3{});
      Vec3 vi1 = vi + (1.0 / m) * J.total(), vj1 = vj - (1.0 / m) * J.total();
      p_.vx[o + i] = vi1.x, p_.vy[o + i] = vi1.y, p_.vz[o + i] = vi1.z;
      p_.vx[o + j] = vj1.x, p_.vy[o + j] = vj1.y, p_.vz[o + j] = vj1.z;
      if (spin) {
        // Partner: normal -n, impulse -J, so its spin changes by (d/2I)(-n) x (-J) = (d/2I) n x J.
        Vec3 dw = physics::spinChange(pair, n, J);
        Vec3 wi1 = wi + dw, wj1 = wj + dw;
        p_.wx[o + i] = wi1.x, p_.wy[o + i] = wi1.y, p_.wz[o + i] = wi1.z;
        p_.wx[o + j] = wj1.x, p_.wy[o + j] = wj1.y, p_.wz[o + j] = wj1.z;
      }
      c_.collisions += 2;
    }
  }
}

}  // namespace riser
