#pragma once
//! Impulsive collision of a rough inelastic sphere with a partner (another particle or a wall),
//! Eq. 11-15 of Tanaka et al. 1996 with the sign conventions of docs/MODEL.md §4:
//!   n: unit vector from the centre of i toward the contact point;
//!   G = v_j - v_i; G_c = G - (d/2)(w_i + w_j) x n; g_F = G_c - (G_c.n) n; t = g_F/|g_F|;
//!   J_n = (1 + e) M (n.G) (< 0 when approaching), J_t = min(-mu J_n, 2/7 M |g_F|);
//!   v_i* = v_i + J/m, w_i* = w_i + (d/(2I)) n x J;  M = m/2 (particle), m (wall).
#include <algorithm>

#include "core/physics/Vec3.hpp"

namespace riser::physics {

struct ImpactParams {
  double restitution;  // [-] e
  double friction;     // [-] mu_F
  double reducedMass;  // [kg] M
  double mass;         // [kg] m
  double inertia;      // [kg m^2] I
  double diameter;     // [m] d
};

//! The impulse on particle i, split into its normal and tangential parts (J = normal + tangential).
struct Impulse {
  Vec3 normal, tangential;
  Vec3 total() const { return normal + tangential; }
};

//! The impulse on particle i (Eq. 13-15). Zero if the pair does not approach (n.G >= 0).
[[gnu::always_inline]] inline Impulse impulse(const ImpactParams& p, Vec3 n, Vec3 G, Vec3 wSum) {
  double nG = dot(n, G);
  if (nG >= 0.0) return {};
  Vec3 Gc = G - (0.5 * p.diameter) * cross(wSum, n);
  Vec3 gF = Gc - dot(Gc, n) * n;
  double gFmag = norm(gF);
  double Jn = (1.0 + p.restitution) * p.reducedMass * nG;
  Impulse J{Jn * n, {}};
  if (gFmag > 0.0) {
    double Jt = std::min(-p.friction * Jn, (2.0 / 7.0) * p.reducedMass * gFmag);
    J.tangential = (Jt / gFmag) * gF;
  }
  return J;
}

//! Spin change of particle i (Eq. 12). n x J uses the tangential part only: n x n = 0 exactly
//! in exact arithmetic, and dropping it keeps spins bitwise untouched when mu = 0.
[[gnu::always_inline]] inline Vec3 spinChange(const ImpactParams& p, Vec3 n, const Impulse& J) {
  return (p.diameter / (2.0 * p.inertia)) * cross(n, J.tangential);
}

//! Apply impulse J to particle i (Eq. 11-12).
[[gnu::always_inline]] inline void applyImpulse(const ImpactParams& p, Vec3 n, const Impulse& J, Vec3& v, Vec3& w) {
  v = v + (1.0 / p.mass) * J.total();
  w = w + spinChange(p, n, J);
}

}  // namespace riser::physics
