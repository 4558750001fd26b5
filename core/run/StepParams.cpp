#include "core/run/StepParams.hpp"

#include <numbers>

namespace riser {

namespace {
//! The impact law of a particle of the scene against a partner of reduced mass M (Eq. 11-15):
//! M = m/2 for another particle, M = m for a wall.
physics::ImpactParams impactParams(const Scene& s, double restitution, double friction, double reducedMass) {
  return {.restitution = restitution,
          .friction = friction,
          .reducedMass = reducedMass,
          .mass = s.particles.mass(),
          .inertia = s.particles.inertia(),
          .diameter = s.particles.diameter};
}
}  // namespace

StepParams stepParams(const Scene& s, const ActiveTerms& active) {
  StepParams sp;
  sp.grid = cellGridOf(s.geometry);
  const double d = s.particles.diameter, m = s.particles.mass(), I = s.particles.inertia();

  particles::MoveParams& mv = sp.move;
  mv.ny = sp.grid.ny, mv.nz = sp.grid.nz, mv.cells = sp.grid.cells();
  mv.dy = sp.grid.dy, mv.dz = sp.grid.dz;
  mv.W = s.geometry.width, mv.L = s.geometry.height;
  mv.d = d, mv.m = m, mv.I = I;
  mv.invM = 1.0 / m, mv.invI = 1.0 / I;
  mv.dt = s.numerics.dt;
  mv.gy = s.physics.gravity[0], mv.gz = s.physics.gravity[1];
  mv.uniformUy = s.gas.uniform_velocity[0], mv.uniformUz = s.gas.uniform_velocity[1];
  const double area = std::numbers::pi * d * d / 4.0;
  mv.drag = {s.gas.density, s.gas.kinematic_viscosity, d, area};
  mv.lift = {s.gas.density, s.gas.mu(), d, area};
  mv.torque = {s.gas.density, s.gas.kinematic_viscosity, d};
  mv.wall = impactParams(s, s.walls.restitution, s.walls.friction, m);
  mv.integrator = s.numerics.integrator;
  mv.terms = active;

  dsmc::Params& co = sp.collide;
  co.m = m;
  co.base = s.numberDensityPerSimulated() * std::numbers::pi * d * d * s.numerics.dt;  // Eq. 2 and 17 without |g|
  co.pair = impactParams(s, s.particles.restitution, s.particles.friction, 0.5 * m);
  co.spin = active.spin;
  co.subcycling = s.numerics.subcycling;
  co.maxSubcycles = s.numerics.max_subcycles;

  gas::DepositParams& de = sp.deposit;
  de.alpha = s.alpha();
  de.particleVolume = s.particles.volume();
  de.epsMin = s.gas.eps_min;
  de.cic = active.cic;
  return sp;
}

}  // namespace riser
