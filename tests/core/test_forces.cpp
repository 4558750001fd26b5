// Unit tests of the fluid-force models (docs/MODEL.md §3; docs/VERIFICATION.md "Particle forces").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/physics/Drag.hpp"
#include "core/physics/Lift.hpp"
#include "core/physics/Torque.hpp"
#include "core/scene/Scene.hpp"

using namespace riser;
using namespace riser::physics;

// Reference: docs/VERIFICATION.md spot values of Morsi & Alexander (1972), 1e-5 relative.
TEST(MorsiAlexander, SpotValues) {
  const std::pair<double, double> spots[] = {{0.5, 49.5112}, {5, 6.89978},     {50, 1.50003},    {500, 0.549948},
                                             {2000, 0.419435}, {7000, 0.401732}, {20000, 0.449517}};
  for (auto [re, cd] : spots) EXPECT_NEAR(MorsiAlexander::dragCoefficient(re), cd, 1e-5 * cd) << "Re = " << re;
}

// Bracket convention: each range includes its lower bound, so Re = 1e4 takes the 1e4..5e4 range.
TEST(MorsiAlexander, LowerBoundInclusive) {
  EXPECT_NEAR(MorsiAlexander::dragCoefficient(1e4), 0.40702, 1e-5);
  EXPECT_NEAR(MorsiAlexander::dragCoefficient(std::nextafter(1e4, 0.0)), 0.41673, 1e-5);
  EXPECT_DOUBLE_EQ(MorsiAlexander::dragCoefficient(0.1), 3.690 + 22.73 / 0.1 + 0.0903 / 0.01);
}

// C_D Re is the Stokes 24 at vanishing Re, so the force has no 0/0.
TEST(MorsiAlexander, StokesLimitIsFinite) {
  EXPECT_EQ(MorsiAlexander::dragTimesRe(0.0), 24.0);
  DragParams p{1.205, 1.515e-5, 5e-4, std::numbers::pi * 25e-8 / 4};
  // Stokes drag 3 pi mu d |u_R|.
  double mu = 1.205 * 1.515e-5;
  EXPECT_NEAR(dragFactor(p, 1e-6), 3 * std::numbers::pi * mu * 5e-4, 1e-12 * 3 * std::numbers::pi * mu * 5e-4);
}

// Reference: Stokes' torque pi mu d^3 |w_R| as Re_R -> 0 (1e-12 relative), docs/MODEL.md §3 Decision.
TEST(Torque, StokesLimit) {
  TorqueParams p{1.205, 1.515e-5, 5e-4};
  double mu = p.rho_f * p.nu;
  for (double w : {1e-6, 1.0, 100.0, 1000.0}) {
    double torque = torqueFactor(p, w) * w;
    double stokes = std::numbers::pi * mu * std::pow(p.d, 3) * w;
    EXPECT_NEAR(torque, stokes, 1e-12 * stokes) << "w = " << w;
  }
}

// C_T is continuous at the switch between Stokes and Dennis et al. (1980).
TEST(Torque, ContinuousAtSwitch) {
  TorqueParams p{1.205, 1.515e-5, 5e-4};
  double wSwitch = torqueSwitchReR() * 4 * p.nu / (p.d * p.d);
  double below = torqueFactor(p, wSwitch * (1 - 1e-12)), above = torqueFactor(p, wSwitch * (1 + 1e-12));
  EXPECT_NEAR(below, above, 1e-9 * below);
  EXPECT_NEAR(torqueSwitchReR(), 7.932, 1e-3);
  // Upper branch equals C_T = 6.45/sqrt(Re_R) + 32.1/Re_R.
  double w = 1e5, reR = w * p.d * p.d / (4 * p.nu);
  double ct = 6.45 / std::sqrt(reR) + 32.1 / reR;
  double expect = ct * 0.5 * p.rho_f * std::pow(p.d / 2, 5) * w;
  EXPECT_NEAR(torqueFactor(p, w), expect, 1e-12 * expect);
}

// docs/MODEL.md §3 sign check: a particle lagging the gas (u_Rz > 0) in a shear du_z/dy > 0 is
// pushed toward +y, toward faster gas; magnitude against the hand value of Eq. 9.
TEST(Saffman, DirectionAndMagnitude) {
  LiftParams p{1.205, 1.205 * 1.515e-5, 5e-4, std::numbers::pi * 25e-8 / 4};
  double f = saffmanForceY(p, 2.0, 50.0);
  EXPECT_GT(f, 0.0);
  double hand = 1.62 * 2.0 * 25e-8 * std::sqrt(1.205 * 1.205 * 1.515e-5) * std::sqrt(50.0);
  EXPECT_NEAR(f, hand, 1e-14 * hand);
  EXPECT_LT(saffmanForceY(p, 2.0, -50.0), 0.0);  // shear reversed: toward -y (faster gas)
  EXPECT_LT(saffmanForceY(p, -2.0, 50.0), 0.0);  // particle leading the gas: away from faster gas
  EXPECT_EQ(saffmanForceY(p, 2.0, 0.0), 0.0);    // no shear, no lift (and no NaN)
}

// Magnus: a particle spinning about +x in a gas moving past it in +z (u_R = +z) is lifted along
// u_R x w_R = z x x = +y; magnitude 1/2 rho |u_R| A C_LR with C_LR = min(0.5, 0.25 d |w_R|/|u_R|).
TEST(Magnus, DirectionAndMagnitude) {
  LiftParams p{1.205, 1.205 * 1.515e-5, 5e-4, std::numbers::pi * 25e-8 / 4};
  Vec3 uR{0, 0, 3.0}, wR{400.0, 0, 0};
  Vec3 F = magnusForce(p, uR, 3.0, wR);
  double cl = 0.25 * 5e-4 * 400.0 / 3.0;
  EXPECT_GT(F.y, 0.0);
  EXPECT_NEAR(F.y, 0.5 * 1.205 * 3.0 * p.area * cl * 3.0, 1e-15);
  EXPECT_EQ(F.x, 0.0);
  EXPECT_EQ(F.z, 0.0);
  // C_LR saturates at 0.5.
  Vec3 Fs = magnusForce(p, uR, 3.0, Vec3{1e6, 0, 0});
  EXPECT_NEAR(Fs.y, 0.5 * 1.205 * 3.0 * p.area * 0.5 * 3.0, 1e-15);
  // No spin, no lift.
  Vec3 F0 = magnusForce(p, uR, 3.0, Vec3{});
  EXPECT_EQ(F0.y, 0.0);
}

// Table 1 derived values (docs/MODEL.md §2): m = 1.7148e-7 kg, alpha = 233.3.
TEST(SceneDerived, PaperMassAndAlpha) {
  Scene s = parseScene(resolveScene(nlohmann::json::object()));
  EXPECT_NEAR(s.particles.mass(), 1.7148e-7, 1e-10);
  EXPECT_NEAR(s.alpha(), 233.3, 0.05);
}

// The terminal velocity of Eq. 6's drag against the weight. References: Stokes' law, v = rho_p g
// d^2 / (18 mu), for a particle whose Re stays below 0.1 (C_D Re = 24 there); and the balance
// itself for the paper's particle (d = 0.5 mm, rho_p = 2620 kg/m^3 in air), whose drag at v_t must
// equal its weight.
TEST(TerminalVelocity, StokesLawForASmallParticleAndTheBalanceForThePapers) {
  const double rhoF = 1.205, nu = 1.515e-5, rhoP = 2620, g = 9.81;
  auto params = [&](double d) { return DragParams{rhoF, nu, d, std::numbers::pi * d * d / 4}; };
  auto mass = [&](double d) { return rhoP * std::numbers::pi * d * d * d / 6; };
  const double dSmall = 10e-6;
  const double stokes = rhoP * g * dSmall * dSmall / (18 * rhoF * nu);
  const double vSmall = terminalVelocity(params(dSmall), mass(dSmall), g);
  ASSERT_LT(vSmall * dSmall / nu, 0.1);  // in the Stokes range of the law
  EXPECT_NEAR(vSmall, stokes, 1e-9 * stokes);
  const double d = 0.5e-3, v = terminalVelocity(params(d), mass(d), g);
  EXPECT_NEAR(dragFactor(params(d), v) * v, mass(d) * g, 1e-9 * mass(d) * g);
  EXPECT_GT(v, 3.0);  // Re near 100: far from Stokes (which would give 19 m/s)
  EXPECT_LT(v, 5.0);
}
