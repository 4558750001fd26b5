#pragma once
//! The wall contact of free flight (docs/MODEL.md §4, "Walls"): the first time in (0, tmax] at
//! which a particle at y0 with velocity v and constant acceleration a reaches the wall plane yb,
//! so that the move kernel (core/particles/Move.cpp) rebounds it at the exact contact time on the
//! step's path, with the impulse of core/physics/Collision.hpp against the wall.
#include <cmath>

namespace riser {

//! -1 when the path does not reach yb within tmax. Solves (a/2) t^2 + v t + (y0 - yb) = 0 with the
//! numerically stable pair of roots.
inline double crossingTime(double y0, double v, double a, double yb, double tmax) {
  double c = y0 - yb;
  double best = -1.0;
  auto consider = [&](double t) {
    if (t > 0.0 && t <= tmax && (best < 0.0 || t < best)) best = t;
  };
  if (a == 0.0) {
    if (v != 0.0) consider(-c / v);
    return best;
  }
  double disc = v * v - 2.0 * a * c;
  if (disc < 0.0) return -1.0;
  double sq = std::sqrt(disc);
  // Numerically stable roots of (a/2) t^2 + v t + c = 0.
  double q = -0.5 * (v + std::copysign(sq, v));
  if (q != 0.0) {
    consider(q / (0.5 * a));
    consider(c / q);
  } else {
    consider(std::sqrt(-2.0 * c / a));
  }
  return best;
}

}  // namespace riser
