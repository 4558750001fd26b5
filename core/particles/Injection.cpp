#include "core/particles/Injection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace riser::particles {

std::int64_t placeInitialParticles(const Scene& scene, const CounterRng& rng, ParticleStore& p) {
  if (scene.kind == SceneKind::Particle) {
    const auto& sp = scene.particle;
    p.push(sp.position[0], sp.position[1], sp.velocity[0], sp.velocity[1], sp.velocity[2], sp.spin[0], sp.spin[1],
           sp.spin[2]);
    return 1;
  }
  if (scene.kind != SceneKind::Box) return 0;
  // Uniform positions, Maxwellian velocities with variance T/m per component (Box-Muller on
  // counter-based uniforms), the mean removed so the box has zero momentum.
  const int n = scene.box.particles;
  const double sigma = std::sqrt(scene.box.temperature / scene.particles.mass());
  const double W = scene.geometry.width, L = scene.geometry.height;
  p.reserve(n);
  double mean[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    auto pos = rng.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 0);
    auto a = rng.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 1);
    auto b = rng.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 2);
    double r1 = std::sqrt(-2.0 * std::log(1.0 - a[0])), r2 = std::sqrt(-2.0 * std::log(1.0 - b[0]));
    double v[3] = {sigma * r1 * std::cos(2 * std::numbers::pi * a[1]), sigma * r1 * std::sin(2 * std::numbers::pi * a[1]),
                   sigma * r2 * std::cos(2 * std::numbers::pi * b[1])};
    p.push(pos[0] * W, pos[1] * L, v[0], v[1], v[2]);
    for (int k = 0; k < 3; ++k) mean[k] += v[k];
  }
  for (int i = 0; i < n; ++i) {
    p.vx[i] -= mean[0] / n;
    p.vy[i] -= mean[1] / n;
    p.vz[i] -= mean[2] / n;
  }
  return n;
}

std::int64_t injectInlet(const InletParams& in, double d, double W, double dt, const CounterRng& rng, std::int64_t step,
                         ParticleStore& p) {
  p.grow(p.size() + static_cast<std::size_t>(in.particles_per_step));
  for (int j = 0; j < in.particles_per_step; ++j) {
    auto pos = rng.uniform2(Stream::Inject, static_cast<std::uint64_t>(step), static_cast<std::uint32_t>(j), 0);
    auto dir = rng.uniform2(Stream::Inject, static_cast<std::uint64_t>(step), static_cast<std::uint32_t>(j), 1);
    double cz = 2.0 * dir[0] - 1.0, sz = std::sqrt(std::max(0.0, 1.0 - cz * cz));
    double phi = 2.0 * std::numbers::pi * dir[1];
    double f = in.fluctuation;
    p.push(0.5 * d + pos[0] * (W - d), pos[1] * in.mean_velocity * dt, f * sz * std::cos(phi), f * sz * std::sin(phi),
           in.mean_velocity + f * cz);
  }
  return in.particles_per_step;
}

}  // namespace riser::particles
