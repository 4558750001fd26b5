#include "core/run/Simulation.hpp"

#include <algorithm>
#include <bit>
#include <array>
#include <ctime>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "core/gas/Coupling.hpp"
#include "core/gas/Weighting.hpp"
#include "core/physics/Collision.hpp"
#include "core/util/Clones.hpp"
#include "core/util/CpuTime.hpp"
#include "core/physics/CvodeIntegrator.hpp"
#include "core/physics/Drag.hpp"
#include "core/physics/Integrators.hpp"
#include "core/physics/Lift.hpp"
#include "core/physics/Torque.hpp"
#include "core/util/Errors.hpp"

namespace riser {

using physics::ImpactParams;


// ---------------------------------------------------------------------------------------------
// Construction and initial state

Simulation::Simulation(const Scene& scene, std::uint64_t seed)
    : scene_(scene), seed_(seed), rng_(seed), active_(decideActiveTerms(scene)) {
  if (scene_.stepCount() >= (1LL << 40)) throw SceneError("scene: /run/t_end: too many steps (>= 2^40)");
  const auto& g = scene_.geometry;
  coupling_.grid = gas::gridOf(g);
  const int cells = coupling_.grid.cells();
  cells_.start.assign(cells + 1, 0);
  cells_.count.assign(cells, 0);
  coupling_.forceY.assign(cells, 0.0);
  coupling_.forceZ.assign(cells, 0.0);
  coupling_.forceK.assign(cells, 0.0);
  coupling_.fpK.assign(cells, 0.0);
  coupling_.epsRaw.assign(cells, 1.0);
  coupling_.epsFloored.assign(cells, 1.0);
  coupling_.fpY.assign(cells, 0.0);
  coupling_.fpZ.assign(cells, 0.0);
  coupling_.fields.uy.assign(cells, 0.0);
  coupling_.fields.uz.assign(cells, 0.0);
  coupling_.fields.duzdy.assign(cells, 0.0);
  coupling_.fields.curl.assign(cells, 0.0);
  coupling_.rootShear.assign(cells, 0.0);
  if (scene_.gas.model == GasModel::Uniform) {
    std::fill(coupling_.fields.uy.begin(), coupling_.fields.uy.end(), scene_.gas.uniform_velocity[0]);
    std::fill(coupling_.fields.uz.begin(), coupling_.fields.uz.end(), scene_.gas.uniform_velocity[1]);
  }
  if (scene_.gas.model == GasModel::Simple) {
    coupling_.solver = std::make_unique<gas::SimpleSolver>(coupling_.grid, gas::settingsOf(scene_.gas));
    coupling_.solver->initialise(coupling_.state);
    refreshCellFields();
  }
  initialiseParticles();
  sortIntoCells();
}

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

// ---------------------------------------------------------------------------------------------
// One step

void Simulation::step() {
  double t0 = threadCpuSeconds();
  auto lap = [&](double& acc) {
    double t = threadCpuSeconds();
    acc += t - t0;
    t0 = t;
  };
  if (active_.inlet) inject();
  lap(times_.inject);
  move();
  lap(times_.move);
  sortIntoCells(true);
  lap(times_.sort);
  if (active_.collisions) collide();
  lap(times_.collide);
  ++step_;
  if (coupling_.solver) {
    if (active_.gasSolve) deposit();  // one-way coupling: the gas never sees the particles
    lap(times_.deposit);
    solveGas();
    lap(times_.gas);
  }
}

void Simulation::collide() {
  if (scene_.numerics.collision_scheme == CollisionScheme::Nanbu)
    collideNanbu();
  else
    collideNtc();
}

void Simulation::runPhase(Phase ph) {
  switch (ph) {
    case Phase::Inject: return inject();
    case Phase::Move: return move();
    case Phase::Sort: return sortIntoCells(true);
    case Phase::Collide: return collide();
    case Phase::Deposit: return deposit();
    case Phase::Gas: return solveGas();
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


void Simulation::restoreState(const State& s) {
  step_ = s.step;
  c_ = s.counters;
  p_ = s.particles;
  if (coupling_.solver) {
    coupling_.state = s.gas;
    coupling_.solver->restoreFactorState(s.gasFactor);
    coupling_.solvedOnce = step_ > 0;
    refreshCellFields();
  }
  sortIntoCells();  // particles are stored sorted; this rebuilds the cell index without reordering
}

}  // namespace riser
