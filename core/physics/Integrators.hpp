#pragma once
//! Particle integrators over one step of dt (docs/MODEL.md §3 "Time integration"), for the
//! velocity and spin of one particle with its local gas state frozen over the step. `Forces`
//! evaluates Eq. 5-10: eval(v, w) -> {a (total acceleration with gravity), aw (spin acceleration),
//! F (fluid force), kd (drag factor: F_drag = kd u_R), kt (torque factor: torque = -kt w_R)},
//! and gives the gas velocity u and half the vorticity (for the relaxation forms).
//!   euler          forward Euler, the paper's explicit step (default)
//!   semi_implicit  drag and torque implicit with the factors frozen at the start of the step
//!   rk2            Heun's method (explicit trapezoid), second order
//!   exponential    exact relaxation of drag and torque with frozen factors, other forces constant
#include <cmath>

#include "core/physics/Vec3.hpp"

namespace riser::physics {

struct ForceEval {
  Vec3 a, aw, F;
  double kd = 0, kt = 0;
};

struct StepResult {
  Vec3 v1, w1;
  Vec3 F;  //!< fluid force to deposit on the gas (mean over the step)
  Vec3 a, aw;  //!< mean accelerations over the step (the wall-contact path uses them)
  //! d F / d u: how the deposited force changes with the gas velocity the particle saw (drag
  //! factor frozen). The gas solve uses it to treat the drag reaction implicitly (Simple.cpp).
  double dFdu = 0;
};

inline StepResult withMeanAcceleration(StepResult r, Vec3 v, Vec3 w, double dt) {
  r.a = (1.0 / dt) * (r.v1 - v);
  r.aw = (1.0 / dt) * (r.w1 - w);
  return r;
}

template <class Forces>
[[gnu::always_inline]] inline StepResult stepEuler(const Forces& f, Vec3 v, Vec3 w, double dt) {
  ForceEval e = f.eval(v, w);
  return {v + dt * e.a, w + dt * e.aw, e.F, e.a, e.aw, e.kd};
}

template <class Forces>
[[gnu::always_inline]] inline StepResult stepRk2(const Forces& f, Vec3 v, Vec3 w, double dt) {
  ForceEval e0 = f.eval(v, w);
  Vec3 vp = v + dt * e0.a, wp = w + dt * e0.aw;
  ForceEval e1 = f.eval(vp, wp);
  Vec3 a = 0.5 * (e0.a + e1.a), aw = 0.5 * (e0.aw + e1.aw);
  // F = (kd0 (u - v) + kd1 (u - v - dt a0)) / 2 with frozen factors; d(v + dt a0)/du = dt kd0 / m
  const double dFdu = 0.5 * (e0.kd + e1.kd * (1.0 - dt * e0.kd / f.mass()));
  return {v + dt * a, w + dt * aw, 0.5 * (e0.F + e1.F), a, aw, dFdu};
}

// dv/dt = (kd/m)(u - v) + a_other: with the factor frozen, implicit (backward Euler) in the
// drag part or solved exactly (exponential).
template <class Forces>
[[gnu::always_inline]] inline StepResult stepSemiImplicit(const Forces& f, Vec3 v, Vec3 w, double dt) {
  ForceEval e = f.eval(v, w);
  const double m = f.mass(), I = f.inertia();
  Vec3 u = f.gasVelocity(), halfCurl = f.halfVorticity();
  double rd = dt * e.kd / m, rt = dt * e.kt / I;
  Vec3 aOther = e.a - (e.kd / m) * (u - v);         // gravity + lift
  Vec3 awOther = e.aw + (e.kt / I) * (w - halfCurl);  // zero: torque is all relaxation
  Vec3 v1 = (1.0 / (1.0 + rd)) * (v + dt * aOther + rd * u);
  Vec3 w1 = (1.0 / (1.0 + rt)) * (w + dt * awOther + rt * halfCurl);
  // The fluid force that produced this change of momentum (deposited on the gas).
  Vec3 F = e.F - e.kd * (u - v) + e.kd * (u - v1);
  StepResult r = withMeanAcceleration({v1, w1, F, {}, {}}, v, w, dt);
  r.dFdu = e.kd / (1.0 + rd);  // d v1 / d u = rd / (1 + rd)
  return r;
}

template <class Forces>
[[gnu::always_inline]] inline StepResult stepExponential(const Forces& f, Vec3 v, Vec3 w, double dt) {
  ForceEval e = f.eval(v, w);
  const double m = f.mass(), I = f.inertia();
  Vec3 u = f.gasVelocity(), halfCurl = f.halfVorticity();
  Vec3 aOther = e.a - (e.kd / m) * (u - v);
  Vec3 awOther = e.aw + (e.kt / I) * (w - halfCurl);
  Vec3 v1, w1;
  double dFdu = 0;
  if (e.kd > 0) {
    double tau = m / e.kd, decay = std::exp(-dt / tau);
    Vec3 vinf = u + tau * aOther;
    v1 = vinf + decay * (v - vinf);
    dFdu = m * (1.0 - decay) / dt;  // d v1 / d u = 1 - decay
  } else {
    v1 = v + dt * aOther;
  }
  if (e.kt > 0) {
    double tau = I / e.kt, decay = std::exp(-dt / tau);
    Vec3 winf = halfCurl + tau * awOther;
    w1 = winf + decay * (w - winf);
  } else {
    w1 = w + dt * awOther;
  }
  // Mean fluid force over the step from the momentum change.
  Vec3 F = m * ((1.0 / dt) * (v1 - v) - f.gravity());
  StepResult r = withMeanAcceleration({v1, w1, F, {}, {}}, v, w, dt);
  r.dFdu = dFdu;
  return r;
}

}  // namespace riser::physics
