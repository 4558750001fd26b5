// The wall bounce of free flight (core/physics/WallBounce.hpp; docs/MODEL.md §4, "Walls") against
// closed forms: a normal impact at the exact contact time, reflections in a narrow channel (the
// unfolded straight path), a grazing and a resting particle, and the contact cap.
#include <gtest/gtest.h>

#include <cmath>

#include "core/physics/WallBounce.hpp"

using riser::Vec3;
using namespace riser::physics;

namespace {
// A 120 um glass bead against a wall (M = m).
Walls walls(double lo, double hi, double e, double mu) {
  const double d = 1.2e-4, rho = 2500, m = rho * M_PI * d * d * d / 6, I = m * d * d / 10;
  return {lo, hi, ImpactParams{e, mu, m, m, I, d}};
}
double fold(double y, double lo, double hi) {  // the unfolded path's position in [lo, hi]
  const double w = hi - lo, u = std::fmod(y - lo, 2 * w);
  const double r = u < 0 ? u + 2 * w : u;
  return lo + (r <= w ? r : 2 * w - r);
}
}  // namespace

// 1 m/s into the wall, 2 m/s along it, no acceleration: contact at tc = 1 mm / 1 m/s, then e x 1 m/s back.
TEST(WallBounce, ObliqueImpactAtTheContactTimeSlidesByCoulomb) {
  const Walls k = walls(0.0, 0.08, 0.9, 0.3);
  const Flight f{0.001, 0.5, Vec3{0, -1.0, 2.0}, Vec3{}, Vec3{}, Vec3{}};
  const double dt = 0.005, y1 = f.y + f.v.y * dt;
  const Landing out = wallBounce<true>(k, f, dt, y1);
  EXPECT_EQ(out.hits, 1);
  EXPECT_NEAR(out.v.y, 0.9, 1e-14);
  EXPECT_NEAR(out.y, 0.9 * (dt - 0.001), 1e-15);
  // The slip (2 m/s axial) at the contact: Coulomb sliding, since mu (1 + e) |v_n| = 0.57 is below
  // the sticking limit 2/7 |g| = 0.571 (Eq. 15): v_z = 2 - 0.57, and the spin from n x J_t (Eq. 12)
  // is 5 (0.57 m/s) / d about the x axis.
  EXPECT_NEAR(out.v.z, 2.0 - 0.3 * 1.9, 1e-14);
  EXPECT_NEAR(out.z, 0.5 + 2.0 * 0.001 + (2.0 - 0.57) * (dt - 0.001), 1e-15);
  EXPECT_NEAR(out.w.x, 5 * 0.57 / 1.2e-4, 1e-8);
}

// e = 1, mu = 0 in a 1 mm channel at 10 m/s: ten wall crossings in one step; the end state is the
// unfolded straight path folded back, the speed kept.
TEST(WallBounce, RepeatedReflectionsFollowTheUnfoldedPath) {
  const Walls k = walls(0.0, 0.001, 1.0, 0.0);
  const Flight f{0.0003, 0.0, Vec3{0, 10.0, 0}, Vec3{}, Vec3{}, Vec3{}};
  const double dt = 0.00095, y1 = f.y + f.v.y * dt;  // 9.5 mm of path: crosses 9 times
  const Landing out = wallBounce<false>(k, f, dt, y1);
  EXPECT_EQ(out.hits, 9);
  EXPECT_NEAR(out.y, fold(y1, k.lo, k.hi), 1e-15);
  EXPECT_NEAR(std::abs(out.v.y), 10.0, 1e-12);
  EXPECT_LT(out.v.y, 0.0);  // an odd number of reflections
  EXPECT_GE(out.y, k.lo);
  EXPECT_LE(out.y, k.hi);
}

// A particle on the wall pushed into it by its acceleration (v = 0): the crossing time is 0, so the
// contact is taken at the end of the step; it stays exactly on the wall, moving away or at rest.
TEST(WallBounce, GrazingParticleStaysOnTheWall) {
  const Walls k = walls(0.0, 0.08, 0.9, 0.3);
  const Flight f{0.0, 1.0, Vec3{0, 0, 0.1}, Vec3{}, Vec3{0, -0.5, -9.81}, Vec3{}};
  const double dt = 5e-4, y1 = f.y + 0.5 * f.a.y * dt * dt;
  ASSERT_LT(y1, k.lo);
  const Landing out = wallBounce<true>(k, f, dt, y1);
  EXPECT_EQ(out.y, k.lo);
  EXPECT_GE(out.v.y, 0.0);
  EXPECT_TRUE(std::isfinite(out.z) && std::isfinite(out.v.z));
}

// e = 0 under a wall-ward acceleration: after the first contact the normal velocity is zero and
// the rest of the step presses it again; it ends resting on the wall with no normal velocity.
TEST(WallBounce, FullyInelasticContactRests) {
  const Walls k = walls(0.0, 0.08, 0.0, 0.0);
  const Flight f{0.08 - 1e-6, 1.0, Vec3{0, 0.5, 0}, Vec3{}, Vec3{0, 2.0, 0}, Vec3{}};
  const double dt = 5e-4, y1 = f.y + f.v.y * dt + 0.5 * f.a.y * dt * dt;
  const Landing out = wallBounce<false>(k, f, dt, y1);
  EXPECT_GE(out.hits, 1);
  EXPECT_EQ(out.y, k.hi);
  EXPECT_EQ(out.v.y, 0.0);
}

// More crossings than the 16 contacts allowed: the particle ends on a wall, never outside, with no
// velocity out through it.
TEST(WallBounce, ContactCapLeavesTheParticleOnAWall) {
  const Walls k = walls(0.0, 0.001, 1.0, 0.0);
  const Flight f{0.0005, 0.0, Vec3{0, 1000.0, 0}, Vec3{}, Vec3{}, Vec3{}};
  const double dt = 1e-4, y1 = f.y + f.v.y * dt;  // 100 mm of path in a 1 mm channel
  const Landing out = wallBounce<false>(k, f, dt, y1);
  EXPECT_EQ(out.hits, 16);
  EXPECT_TRUE(out.y == k.lo || out.y == k.hi) << out.y;
  EXPECT_TRUE((out.y == k.lo && out.v.y >= 0) || (out.y == k.hi && out.v.y <= 0)) << out.v.y;
}
