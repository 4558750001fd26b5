#pragma once
//! A particle's step that crosses a channel wall (docs/MODEL.md §4, "Walls"): free flight with the
//! step's constant accelerations to the exact contact time (crossingTime), the wall's impulse there
//! (Eq. 11-15 with M = m, core/physics/Collision.hpp), free flight for the rest of the step, again
//! if the rest crosses the other wall, up to 16 contacts; a particle still outside after them (or
//! with no time left) rests on the wall with its outward normal velocity removed.
#include <algorithm>

#include "core/physics/Collision.hpp"
#include "core/physics/Vec3.hpp"
#include "core/physics/WallContact.hpp"

namespace riser::physics {

//! The walls y = lo and y = hi and the particle against them.
struct Walls {
  double lo, hi;       // [m]
  ImpactParams wall;   // M = m
};

//! The state at the start of the step and its mean accelerations.
struct Flight {
  double y, z;  // [m]
  Vec3 v, w;    // [m/s], [1/s]
  Vec3 a, aw;   // [m/s^2], [1/s^2]
};

//! The state at the end of the step, and the contacts that changed the velocity.
struct Landing {
  double y, z;
  Vec3 v, w;
  int hits = 0;
};

//! The step of length dt of `f`, whose free flight ends at y1 outside [lo, hi]. `Spin`: the spin
//! is integrated and changed by the contacts (off: w is returned as given).
template <bool Spin>
[[gnu::always_inline]] inline Landing wallBounce(const Walls& k, const Flight& f, double dt, double y1) {
  const Vec3 a = f.a, aw = f.aw;
  double yc = f.y, zc = f.z, trem = dt;
  Vec3 vc = f.v, wc = f.w;
  Landing out{y1, f.z, f.v, f.w, 0};
  for (int bounce = 0; bounce < 16; ++bounce) {
    const double yb = (out.y < k.lo) ? k.lo : k.hi;
    double tc = crossingTime(yc, vc.y, a.y, yb, trem);
    if (tc < 0.0) tc = trem;  // grazing round-off: treat as contact at the end
    zc += vc.z * tc + 0.5 * a.z * tc * tc;
    vc = vc + tc * a;
    if constexpr (Spin) wc = wc + tc * aw;
    yc = yb;
    trem -= tc;
    const Vec3 nrm{0.0, yb == k.lo ? -1.0 : 1.0, 0.0};
    const Impulse J = impulse(k.wall, nrm, Vec3{-vc.x, -vc.y, -vc.z}, wc);
    if (J.normal.y != 0.0) {
      ++out.hits;
      vc = vc + (1.0 / k.wall.mass) * J.total();
      if constexpr (Spin) wc = wc + spinChange(k.wall, nrm, J);
    }
    out.y = yc + vc.y * trem + 0.5 * a.y * trem * trem;
    out.z = zc + vc.z * trem + 0.5 * a.z * trem * trem;
    out.v = vc + trem * a;
    if constexpr (Spin) out.w = wc + trem * aw;
    if (out.y >= k.lo && out.y <= k.hi) break;
    if (trem <= 0.0 || bounce == 15) {  // resting contact: stay on the wall
      out.y = std::clamp(out.y, k.lo, k.hi);
      // No velocity out through the wall it is put on (after the 16th contact that can be the
      // wall opposite the last one).
      if ((out.y == k.lo && out.v.y < 0) || (out.y == k.hi && out.v.y > 0)) out.v.y = 0.0;
      break;
    }
  }
  return out;
}

}  // namespace riser::physics
