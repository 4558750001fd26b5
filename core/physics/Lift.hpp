#pragma once
//! Lift forces of Eq. 6, 8, 9 (Tanaka et al. 1996), docs/MODEL.md §3.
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
//! C_LR = min(0.5, 0.25 d |w_R| / |u_R|); zero when |w_R| = 0 or |u_R| = 0. With C_LR
//! substituted the coefficient is min(rho_f A |u_R| / (4 |w_R|), rho_f A d / 8): one division
//! instead of two, the same value to round-off.
[[gnu::always_inline]] inline Vec3 magnusForce(const LiftParams& p, Vec3 uR, double uRmag, Vec3 wR) {
  const double wRmag = norm(wR);
  const double kmax = 0.125 * p.rho_f * p.area * p.d;   // C_LR = d |w_R| / (4 |u_R|)
  double k = (0.25 * p.rho_f * p.area) * uRmag / wRmag;  // C_LR = 0.5
  k = k < kmax ? k : kmax;  // the smaller C_LR; also takes kmax for 0/0 (zeroed below)
  return ((wRmag == 0.0) | (uRmag == 0.0)) ? Vec3{} : k * cross(uR, wR);
}

//! Saffman lift, y component only (Eq. 9): 1.62 u_Rz d^2 sqrt(rho_f mu) (du_z/dy)/sqrt(|du_z/dy|).
//! signedRootShear = (du_z/dy)/sqrt(|du_z/dy|), written with copysign so that du_z/dy = 0
//! gives exactly zero; a property of the gas cell, so the step loop computes it once per cell.
[[gnu::always_inline]] inline double signedRootShear(double duzdy) {
  return std::copysign(std::sqrt(std::fabs(duzdy)), duzdy);
}
[[gnu::always_inline]] inline double saffmanForceYFromRoot(const LiftParams& p, double uRz, double rootShear) {
  return (1.62 * p.d * p.d * std::sqrt(p.rho_f * p.mu)) * uRz * rootShear;
}
[[gnu::always_inline]] inline double saffmanForceY(const LiftParams& p, double uRz, double duzdy) {
  return saffmanForceYFromRoot(p, uRz, signedRootShear(duzdy));
}

}  // namespace riser::physics
