//! Where particles come from (docs/MODEL.md §6): the inlet's N_IN particles per step, and the
//! initial state of the box (uniform positions, Maxwellian velocities) and of the single particle.
//! Every draw is counter-based (streams Inject and Initial), keyed by the step and the particle.
#include "core/run/Simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace riser {

void Simulation::initialiseParticles() {
  if (scene_.kind == SceneKind::Particle) {
    const auto& sp = scene_.particle;
    p_.push(sp.position[0], sp.position[1], sp.velocity[0], sp.velocity[1], sp.velocity[2], sp.spin[0], sp.spin[1],
            sp.spin[2]);
    c_.injected = 1;
  } else if (scene_.kind == SceneKind::Box) {
    // Uniform positions, Maxwellian velocities with variance T/m per component (Box-Muller on
    // counter-based uniforms), the mean removed so the box has zero momentum.
    const int n = scene_.box.particles;
    const double sigma = std::sqrt(scene_.box.temperature / scene_.particles.mass());
    const double W = scene_.geometry.width, L = scene_.geometry.height;
    p_.reserve(n);
    double mean[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
      auto pos = rng_.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 0);
      auto a = rng_.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 1);
      auto b = rng_.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 2);
      double r1 = std::sqrt(-2.0 * std::log(1.0 - a[0])), r2 = std::sqrt(-2.0 * std::log(1.0 - b[0]));
      double v[3] = {sigma * r1 * std::cos(2 * std::numbers::pi * a[1]), sigma * r1 * std::sin(2 * std::numbers::pi * a[1]),
                     sigma * r2 * std::cos(2 * std::numbers::pi * b[1])};
      p_.push(pos[0] * W, pos[1] * L, v[0], v[1], v[2]);
      for (int k = 0; k < 3; ++k) mean[k] += v[k];
    }
    for (int i = 0; i < n; ++i) {
      p_.vx[i] -= mean[0] / n;
      p_.vy[i] -= mean[1] / n;
      p_.vz[i] -= mean[2] / n;
    }
    c_.injected = n;
  }
}

void Simulation::inject() {
  // docs/MODEL.md §6: y uniform on [d/2, W - d/2], z uniform on [0, V_i dt], velocity (0, 0, V_i)
  // plus v'_i in a uniformly random 3-D direction, no rotation.
  const auto& in = scene_.inlet;
  const double d = scene_.particles.diameter, W = scene_.geometry.width, dt = scene_.numerics.dt;
  p_.grow(p_.size() + static_cast<std::size_t>(in.particles_per_step));
  for (int j = 0; j < in.particles_per_step; ++j) {
    auto pos = rng_.uniform2(Stream::Inject, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(j), 0);
    auto dir = rng_.uniform2(Stream::Inject, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(j), 1);
    double cz = 2.0 * dir[0] - 1.0, sz = std::sqrt(std::max(0.0, 1.0 - cz * cz));
    double phi = 2.0 * std::numbers::pi * dir[1];
    double f = in.fluctuation;
    p_.push(0.5 * d + pos[0] * (W - d), pos[1] * in.mean_velocity * dt, f * sz * std::cos(phi), f * sz * std::sin(phi),
            in.mean_velocity + f * cz);
  }
  c_.injected += in.particles_per_step;
}

}  // namespace riser
