#pragma once
//! Lift forces of Eq. 6, 8, 9 (Tanaka et al. 1996), PHYSICS.md §3.
#include <algorithm>
#include <cmath>

#include "core/physics/Vec3.hpp"

namespace riser::physics {

struct LiftParams {
  double rho_f;  // [kg/m^3]
  double mu;     // [Pa s] rho_f nu
  double d;      // [m]
  double area;   // [m^2]
};

//! Magnus lift (Eq. 6 second term, Eq. 8): 1/2 rho_f |u_R| A C_LR (u_R x w_R)/|w_R|,
//! C_LR = min(0.5, 0.25 d |w_R| / |u_R|); zero when |w_R| = 0.
[[gnu::always_inline]] inline Vec3 magnusForce(const LiftParams& p, Vec3 uR, double uRmag, Vec3 wR) {
  double wRmag = norm(wR);
  if (wRmag == 0.0 || uRmag == 0.0) return {};
  double cl = std::min(0.5, 0.25 * p.d * wRmag / uRmag);
  return (0.5 * p.rho_f * uRmag * p.area * cl / wRmag) * cross(uR, wR);
}

//! Saffman lift, y component only (Eq. 9): 1.62 u_Rz d^2 sqrt(rho_f mu) (du_z/dy)/sqrt(|du_z/dy|).
//! Written with copysign so that du_z/dy = 0 gives exactly zero.
[[gnu::always_inline]] inline double saffmanForceY(const LiftParams& p, double uRz, double duzdy) {
  return 1.62 * uRz * p.d * p.d * std::sqrt(p.rho_f * p.mu) * std::copysign(std::sqrt(std::fabs(duzdy)), duzdy);
}

}  // namespace riser::physics
