#pragma once
//! The contact normal of a sampled hard-sphere collision, shared by the Nanbu and NTC schemes.

#include <cmath>
#include <numbers>

#include "core/physics/Vec3.hpp"

namespace riser {

// Unit vector n from i toward the contact point for a hard-sphere collision with relative
// velocity g = v_i - v_k: impact point uniform over the cross-section disc (sin theta = sqrt(R1),
// azimuth 2 pi R2) about the direction of g (docs/MODEL.md §5 Decision).
inline Vec3 contactNormal(Vec3 g, double gmag, double r1, double r2) {
  Vec3 e = (1.0 / gmag) * g;
  // Any unit vector orthogonal to e: cross with the axis least aligned with e.
  Vec3 ref = std::fabs(e.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  Vec3 e1 = cross(e, ref);
  e1 = (1.0 / norm(e1)) * e1;
  Vec3 e2 = cross(e, e1);
  double st = std::sqrt(r1), ct = std::sqrt(1.0 - r1);
  double phi = 2.0 * std::numbers::pi * r2;
  return ct * e + (st * std::cos(phi)) * e1 + (st * std::sin(phi)) * e2;
}

}  // namespace riser
