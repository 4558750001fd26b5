#pragma once
//! Viscous torque on a rotating sphere (Eq. 10, Tanaka et al. 1996), docs/MODEL.md §3:
//! I dw/dt = -C_T (rho_f/2) (d/2)^5 |w_R| w_R, Re_R = |w_R| d^2 / (4 nu).
//! C_T = 16 pi / Re_R (Stokes: torque = pi mu d^3 |w_R|) below the switch, Dennis et al. (1980)
//! C_T = 6.45/sqrt(Re_R) + 32.1/Re_R above. Decision: the switch sits where the two branches are
//! equal, Re_R* = ((16 pi - 32.1)/6.45)^2 = 7.932, so C_T is continuous (at the nominal 8 they
//! differ by 0.16 %).
#include <cmath>
#include <numbers>

namespace riser::physics {

struct TorqueParams {
  double rho_f;  // [kg/m^3]
  double nu;     // [m^2/s]
  double d;      // [m]
};

inline constexpr double torqueSwitchReR() {
  constexpr double s = (16.0 * std::numbers::pi - 32.1) / 6.45;
  return s * s;
}

//! k such that the torque vector is -k w_R [N m s]; k = C_T |w_R| (rho_f/2)(d/2)^5. Written in
//! terms of C_T |w_R| so that w_R = 0 gives a finite k and exactly zero torque.
[[gnu::always_inline]] inline double torqueFactor(const TorqueParams& p, double wRmag) {
  // Grouped so that the run's constants are computed once per loop, not per particle.
  const double reR = wRmag * (p.d * p.d / (4.0 * p.nu));
  const double r = 0.5 * p.d, scale = 0.5 * p.rho_f * r * r * r * r * r;
  const double ctwStokes = 64.0 * std::numbers::pi * p.nu / (p.d * p.d);  // 16 pi / Re_R * |w_R|
  const double ctwDennis = std::sqrt(wRmag) * (12.9 * std::sqrt(p.nu) / p.d) + 128.4 * p.nu / (p.d * p.d);
  return (reR <= torqueSwitchReR() ? ctwStokes : ctwDennis) * scale;  // C_T |w_R| (rho_f/2)(d/2)^5
}

}  // namespace riser::physics
