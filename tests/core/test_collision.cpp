// The impulse model, Eq. 11-15 with docs/MODEL.md §4 conventions, over many random pairs and
// geometries (docs/VERIFICATION.md "Impacts").
#include <gtest/gtest.h>

#include <random>

#include "core/physics/Collision.hpp"

using namespace riser;
using namespace riser::physics;

namespace {
constexpr double d = 5e-4, m = 1.7148e-7, I = m * d * d / 10;

struct Pair {
  Vec3 vi, vj, wi, wj, n;
};

Pair randomApproachingPair(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0, 1);
  for (;;) {
    Pair p{{N(rng), N(rng), N(rng)}, {N(rng), N(rng), N(rng)}, {1e3 * N(rng), 1e3 * N(rng), 1e3 * N(rng)},
           {1e3 * N(rng), 1e3 * N(rng), 1e3 * N(rng)}, {N(rng), N(rng), N(rng)}};
    p.n = (1.0 / norm(p.n)) * p.n;
    if (dot(p.n, p.vj - p.vi) < 0) return p;
  }
}

double energy(Vec3 v, Vec3 w) { return 0.5 * m * dot(v, v) + 0.5 * I * dot(w, w); }

// Apply a pair collision to both particles: i gets J with normal n, j gets -J with normal -n.
void collide(const ImpactParams& prm, Pair& p) {
  Impulse J = impulse(prm, p.n, p.vj - p.vi, p.wi + p.wj);
  Vec3 mn = -1.0 * p.n;
  Impulse mJ{-1.0 * J.normal, -1.0 * J.tangential};
  applyImpulse(prm, p.n, J, p.vi, p.wi);
  applyImpulse(prm, mn, mJ, p.vj, p.wj);
}
}  // namespace

// Momentum and angular momentum about the contact point conserved to round-off; energy never
// increases; normal relative velocity after impact is -e times before. 10^6 random pairs.
TEST(PairCollision, InvariantsOverRandomPairs) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0, 1);
  double worstP = 0, worstL = 0, worstNormal = 0;
  int energyGain = 0;
  for (int it = 0; it < 1000000; ++it) {
    Pair p = randomApproachingPair(rng);
    double e = U(rng), mu = U(rng);
    ImpactParams prm{e, mu, m / 2, m, I, d};
    Pair q = p;
    collide(prm, q);
    Vec3 P0 = m * (p.vi + p.vj), P1 = m * (q.vi + q.vj);
    double scaleP = m * (norm(p.vi) + norm(p.vj));
    worstP = std::max(worstP, norm(P1 - P0) / scaleP);
    // Angular momentum about the contact point c: centres at c - (d/2) n (i) and c + (d/2) n (j).
    auto L = [&](const Pair& s) {
      Vec3 ri = (-d / 2) * p.n, rj = (d / 2) * p.n;
      return m * cross(ri, s.vi) + m * cross(rj, s.vj) + I * (s.wi + s.wj);
    };
    double scaleL = m * d * (norm(p.vi) + norm(p.vj)) + I * (norm(p.wi) + norm(p.wj));
    worstL = std::max(worstL, norm(L(q) - L(p)) / scaleL);
    double E0 = energy(p.vi, p.wi) + energy(p.vj, p.wj), E1 = energy(q.vi, q.wi) + energy(q.vj, q.wj);
    if (E1 > E0 * (1 + 1e-12)) ++energyGain;
    double gn0 = dot(p.n, p.vj - p.vi), gn1 = dot(p.n, q.vj - q.vi);
    worstNormal = std::max(worstNormal, std::fabs(gn1 + e * gn0) / std::fabs(gn0 + 1e-300) / (1 + norm(p.vi) + norm(p.vj)));
  }
  EXPECT_LT(worstP, 1e-12);
  EXPECT_LT(worstL, 1e-12);
  EXPECT_EQ(energyGain, 0);
  EXPECT_LT(worstNormal, 1e-10);
}

// e = 1, mu = 0: energy conserved to 1e-12 (and spins untouched).
TEST(PairCollision, ElasticSmoothConservesEnergy) {
  std::mt19937_64 rng(7);
  double worst = 0;
  for (int it = 0; it < 100000; ++it) {
    Pair p = randomApproachingPair(rng);
    ImpactParams prm{1.0, 0.0, m / 2, m, I, d};
    Pair q = p;
    collide(prm, q);
    double E0 = energy(p.vi, p.wi) + energy(p.vj, p.wj), E1 = energy(q.vi, q.wi) + energy(q.vj, q.wj);
    worst = std::max(worst, std::fabs(E1 - E0) / E0);
    EXPECT_EQ(q.wi.x, p.wi.x);
  }
  EXPECT_LT(worst, 1e-12);
}

// Sticking branch (J_t = 2/7 M |g_F|, large mu): the tangential contact velocity after impact is zero.
TEST(PairCollision, StickingLeavesNoSlip) {
  std::mt19937_64 rng(99);
  double worst = 0;
  for (int it = 0; it < 100000; ++it) {
    Pair p = randomApproachingPair(rng);
    ImpactParams prm{0.8, 1e6, m / 2, m, I, d};  // friction so large that the pair always sticks
    Pair q = p;
    collide(prm, q);
    Vec3 Gc = (q.vj - q.vi) - (d / 2) * cross(q.wi + q.wj, q.n);
    Vec3 slip = Gc - dot(Gc, q.n) * q.n;
    Vec3 Gc0 = (p.vj - p.vi) - (d / 2) * cross(p.wi + p.wj, p.n);
    worst = std::max(worst, norm(slip) / norm(Gc0 - dot(Gc0, p.n) * p.n));
  }
  EXPECT_LT(worst, 1e-10);
}

// Receding pairs do not collide.
TEST(PairCollision, NoImpulseWhenReceding) {
  ImpactParams prm{0.9, 0.3, m / 2, m, I, d};
  Impulse J = impulse(prm, Vec3{0, 0, 1}, Vec3{0, 0, 1}, Vec3{});
  EXPECT_EQ(norm(J.total()), 0.0);
}

// Wall impact (M = m): v_n' = -e_w v_n; a sliding impact reverses at most by friction; a
// sticking one leaves the contact point at rest tangentially.
TEST(WallImpact, NormalRestitutionAndFriction) {
  ImpactParams wall{0.94, 0.28, m, m, I, d};
  Vec3 n{0, -1, 0};  // wall at y = 0, n from the centre toward the wall
  Vec3 v{0, -2.0, 0}, w{};
  Impulse J = impulse(wall, n, -1.0 * v, w);
  applyImpulse(wall, n, J, v, w);
  EXPECT_NEAR(v.y, 0.94 * 2.0, 1e-15);
  // Oblique: vz = 1, vy = -2, sliding (mu (1+e) |v_n| = 1.086 > 2/7 * 1 = 0.286 -> sticking).
  Vec3 v2{0, -2.0, 1.0}, w2{};
  Impulse J2 = impulse(wall, n, -1.0 * v2, w2);
  applyImpulse(wall, n, J2, v2, w2);
  Vec3 contact = v2 + cross(w2, (d / 2) * n);
  EXPECT_NEAR(contact.z, 0.0, 1e-12);
  EXPECT_NEAR(v2.z, 5.0 / 7.0, 1e-12);  // rolling: v_t' = 5/7 v_t for a solid sphere
}
