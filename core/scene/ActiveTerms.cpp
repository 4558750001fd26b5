#include "core/scene/ActiveTerms.hpp"

#include <string>
#include <vector>

namespace riser {

// ---------------------------------------------------------------------------------------------
// Which terms are active

ActiveTerms decideActiveTerms(const Scene& s) {
  ActiveTerms t;
  const bool gasPresent = s.gas.model != GasModel::Off;
  t.fluid = gasPresent && s.physics.drag != DragLaw::Off;
  t.field = t.fluid && s.gas.model == GasModel::Simple;
  t.walls = s.kind != SceneKind::Box;
  t.inlet = s.kind == SceneKind::Riser;
  t.collisions = s.physics.collisions && s.kind != SceneKind::Particle;
  // Angular velocity can leave zero only through friction (particle or wall), an initial spin,
  // or the torque of a gas with vorticity; otherwise rotation, Magnus and torque are exactly zero.
  bool initialSpin = s.kind == SceneKind::Particle &&
                     (s.particle.spin[0] != 0 || s.particle.spin[1] != 0 || s.particle.spin[2] != 0);
  bool frictionSpin = (t.collisions && s.particles.friction > 0) || (t.walls && s.walls.friction > 0);
  bool vorticitySpin = t.field && s.physics.torque;
  t.spin = initialSpin || frictionSpin || vorticitySpin;
  t.magnus = t.fluid && t.spin && s.physics.magnus;
  t.torque = t.fluid && t.spin && s.physics.torque;
  t.saffman = t.field && s.physics.saffman;  // uniform gas: du_z/dy = 0
  t.gasSolve = s.gas.model == GasModel::Simple && s.gas.coupling == Coupling::TwoWay;
  t.gasOnce = s.gas.model == GasModel::Simple && s.gas.coupling == Coupling::OneWay;
  t.fieldOutput = s.output.field_interval > 0;
  t.cic = t.field && s.gas.weighting == Weighting::CloudInCell;
  return t;
}

std::vector<std::string> ActiveTerms::skipped() const {
  std::vector<std::string> out;
  if (!fluid) out.push_back("fluid forces (no gas or drag off)");
  if (fluid && !field) out.push_back("gas field lookup and gradients (uniform gas)");
  if (!spin) out.push_back("rotation (no spin source: no friction, no initial spin, no vorticity)");
  if (spin && !magnus) out.push_back("Magnus lift");
  if (spin && !torque) out.push_back("rotational torque");
  if (fluid && !saffman) out.push_back("Saffman lift");
  if (!collisions) out.push_back("DSMC collisions");
  if (!gasSolve && !gasOnce) out.push_back("gas solve");
  if (gasOnce) out.push_back("per-step gas solve (one-way coupling: solved once)");
  if (!walls) out.push_back("walls (periodic box)");
  if (!inlet) out.push_back("inlet");
  if (!fieldOutput) out.push_back("field output deposit");
  return out;
}

}  // namespace riser
