#pragma once
//! Morsi & Alexander (1972) standard drag curve, C_D = a1 + a2/Re + a3/Re^2 (docs/MODEL.md §3,
//! Eq. 6 of Tanaka et al. 1996). Bracket convention: each range includes its lower bound,
//! [lo, hi); so at Re = 1e4 the 1e4..5e4 coefficients apply (0.40702, not 0.41673).
#include <array>
#include <cstddef>

namespace riser::physics {

struct MorsiAlexander {
  struct Range {
    double upper, a1, a2, a3;
  };
  static constexpr std::array<Range, 8> ranges{{{0.1, 0.0, 24.0, 0.0},
                                                {1.0, 3.690, 22.73, 0.0903},
                                                {10.0, 1.222, 29.1667, -3.8889},
                                                {100.0, 0.6167, 46.50, -116.67},
                                                {1000.0, 0.3644, 98.33, -2778.0},
                                                {5000.0, 0.357, 148.62, -47500.0},
                                                {10000.0, 0.46, -490.546, 578700.0},
                                                {1e300, 0.5191, -1662.5, 5416700.0}}};

  [[gnu::always_inline]] static const Range& rangeFor(double re) {
    for (const auto& r : ranges)
      if (re < r.upper) return r;
    return ranges.back();
  }
  //! C_D(Re); Re > 0.
  static double dragCoefficient(double re) {
    const Range& r = rangeFor(re);
    return r.a1 + r.a2 / re + r.a3 / (re * re);
  }
  //! C_D * Re, finite as Re -> 0 (24 in the Stokes range), so the force needs no division by |u_R|.
  //! Branch-free and without an indexed load: the coefficients of the range are picked by a chain
  //! of selects, one per range bound, so a loop over particles vectorises (the move kernel) and
  //! a riser's Re straddling the bounds costs no mispredicted branches. Same ranges, same bracket
  //! convention as rangeFor, same arithmetic once the range is chosen.
  [[gnu::always_inline]] static double dragTimesRe(double re) {
    double a1 = ranges[0].a1, a2 = ranges[0].a2, a3 = ranges[0].a3;
#pragma GCC unroll 8
    for (std::size_t k = 1; k < ranges.size(); ++k) {
      const bool above = re >= ranges[k - 1].upper;
      a1 = above ? ranges[k].a1 : a1;
      a2 = above ? ranges[k].a2 : a2;
      a3 = above ? ranges[k].a3 : a3;
    }
    const double v = a1 * re + a2 + a3 / re;
    return re < 0.1 ? a2 : v;
  }
};

//! Drag force coefficient k with F_drag = k u_R (Eq. 6 first term):
//! 1/2 rho_f |u_R| A C_D u_R = 1/2 rho_f A (nu/d) (C_D Re) u_R.
struct DragParams {
  double rho_f;  // [kg/m^3]
  double nu;     // [m^2/s]
  double d;      // [m]
  double area;   // [m^2] pi d^2 / 4
};
[[gnu::always_inline]] inline double dragFactor(const DragParams& p, double speedRel) {
  // Grouped so that the run's constants (d/nu, 1/2 rho_f A nu/d) are computed once per loop.
  double re = speedRel * (p.d / p.nu);
  return (0.5 * p.rho_f * p.area * (p.nu / p.d)) * MorsiAlexander::dragTimesRe(re);
}

//! The single particle's terminal velocity in still gas: the speed v where the drag k(v) v of
//! Eq. 6 carries the weight m g (the model has no buoyancy). k(v) v grows monotonically with v
//! (C_D Re does), so bisection on [0, 1e3] m/s to a relative 1e-12 finds it. Used to state the
//! filter box in the units of the filtered-statistics literature, Delta g / v_t^2.
inline double terminalVelocity(const DragParams& p, double mass, double g) {
  const double weight = mass * g;
  double lo = 0.0, hi = 1e3;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double v = 0.5 * (lo + hi);
    (dragFactor(p, v) * v < weight ? lo : hi) = v;
  }
  return 0.5 * (lo + hi);
}

}  // namespace riser::physics
