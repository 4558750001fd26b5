#include "core/run/Simulation.hpp"

#include <algorithm>
#include <bit>
#include <array>
#include <ctime>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "core/gas/Weighting.hpp"
#include "core/physics/Collision.hpp"
#include "core/util/Clones.hpp"
#include "core/util/CpuTime.hpp"
#include "core/physics/CvodeIntegrator.hpp"
#include "core/physics/Drag.hpp"
#include "core/physics/Integrators.hpp"
#include "core/physics/Lift.hpp"
#include "core/physics/Torque.hpp"
#include "core/util/Errors.hpp"

namespace riser {

using physics::ImpactParams;

// ---------------------------------------------------------------------------------------------
// Which terms are active

ActiveTerms decideActiveTerms(const Scene& s) {
  ActiveTerms t;
  const bool gasPresent = s.gas.model != GasModel::Off;
  t.fluid = gasPresent && s.physics.drag != DragLaw::Off;
  t.field = t.fluid && s.gas.model == GasModel::Simple;
  t.walls = s.kind != SceneKind::Box;
  t.inlet = s.kind == SceneKind::Riser;
  t.collisions = s.physics.collisions && s.kind != SceneKind::Particle;
  // Angular velocity can leave zero only through friction (particle or wall), an initial spin,
  // or the torque of a gas with vorticity; otherwise rotation, Magnus and torque are exactly zero.
  bool initialSpin = s.kind == SceneKind::Particle &&
                     (s.particle.spin[0] != 0 || s.particle.spin[1] != 0 || s.particle.spin[2] != 0);
  bool frictionSpin = (t.collisions && s.particles.friction > 0) || (t.walls && s.walls.friction > 0);
  bool vorticitySpin = t.field && s.physics.torque;
  t.spin = initialSpin || frictionSpin || vorticitySpin;
  t.magnus = t.fluid && t.spin && s.physics.magnus;
  t.torque = t.fluid && t.spin && s.physics.torque;
  t.saffman = t.field && s.physics.saffman;  // uniform gas: du_z/dy = 0
  t.gasSolve = s.gas.model == GasModel::Simple && s.gas.coupling == Coupling::TwoWay;
  t.gasOnce = s.gas.model == GasModel::Simple && s.gas.coupling == Coupling::OneWay;
  t.fieldOutput = s.output.field_interval > 0;
  t.cic = t.field && s.gas.weighting == Weighting::CloudInCell;
  return t;
}

std::vector<std::string> ActiveTerms::skipped() const {
  std::vector<std::string> out;
  if (!fluid) out.push_back("fluid forces (no gas or drag off)");
  if (fluid && !field) out.push_back("gas field lookup and gradients (uniform gas)");
  if (!spin) out.push_back("rotation (no spin source: no friction, no initial spin, no vorticity)");
  if (spin && !magnus) out.push_back("Magnus lift");
  if (spin && !torque) out.push_back("rotational torque");
  if (fluid && !saffman) out.push_back("Saffman lift");
  if (!collisions) out.push_back("DSMC collisions");
  if (!gasSolve && !gasOnce) out.push_back("gas solve");
  if (gasOnce) out.push_back("per-step gas solve (one-way coupling: solved once)");
  if (!walls) out.push_back("walls (periodic box)");
  if (!inlet) out.push_back("inlet");
  if (!fieldOutput) out.push_back("field output deposit");
  return out;
}

// ---------------------------------------------------------------------------------------------
// Construction and initial state

Simulation::Simulation(const Scene& scene, std::uint64_t seed)
    : scene_(scene), seed_(seed), rng_(seed), active_(decideActiveTerms(scene)) {
  if (scene_.stepCount() >= (1LL << 40)) throw SceneError("scene: /run/t_end: too many steps (>= 2^40)");
  const auto& g = scene_.geometry;
  grid_ = {g.ny, g.nz, g.dy(), g.dz()};
  const int cells = grid_.cells();
  cellStart_.assign(cells + 1, 0);
  cellCount_.assign(cells, 0);
  forceY_.assign(cells, 0.0);
  forceZ_.assign(cells, 0.0);
  forceK_.assign(cells, 0.0);
  fpK_.assign(cells, 0.0);
  epsRaw_.assign(cells, 1.0);
  epsFloored_.assign(cells, 1.0);
  fpY_.assign(cells, 0.0);
  fpZ_.assign(cells, 0.0);
  fields_.uy.assign(cells, 0.0);
  fields_.uz.assign(cells, 0.0);
  fields_.duzdy.assign(cells, 0.0);
  fields_.curl.assign(cells, 0.0);
  rootShear_.assign(cells, 0.0);
  if (scene_.gas.model == GasModel::Uniform) {
    std::fill(fields_.uy.begin(), fields_.uy.end(), scene_.gas.uniform_velocity[0]);
    std::fill(fields_.uz.begin(), fields_.uz.end(), scene_.gas.uniform_velocity[1]);
  }
  if (scene_.gas.model == GasModel::Simple) {
    gas::SimpleSettings set;
    set.density = scene_.gas.density;
    set.superficial_velocity = scene_.gas.superficial_velocity;
    set.eps_min = scene_.gas.eps_min;
    set.tolerance = scene_.gas.tolerance;
    set.max_iterations = scene_.gas.max_iterations;
    set.relax_velocity = scene_.gas.relax_velocity;
    set.relax_pressure = scene_.gas.relax_pressure;
    set.momentum_solver = scene_.gas.momentum_solver == MomentumSolver::Jacobi
                              ? gas::SimpleSettings::MomentumSolver::Jacobi
                              : gas::SimpleSettings::MomentumSolver::GaussSeidel;
    solver_ = std::make_unique<gas::SimpleSolver>(grid_, set);
    solver_->initialise(gas_);
    refreshCellFields();
  }
  initialiseParticles();
  sortIntoCells();
}

void Simulation::initialiseParticles() {
  if (scene_.kind == SceneKind::Particle) {
    const auto& sp = scene_.particle;
    p_.push(sp.position[0], sp.position[1], sp.velocity[0], sp.velocity[1], sp.velocity[2], sp.spin[0], sp.spin[1],
            sp.spin[2]);
    c_.injected = 1;
  } else if (scene_.kind == SceneKind::Box) {
    // Uniform positions, Maxwellian velocities with variance T/m per component (Box-Muller on
    // counter-based uniforms), the mean removed so the box has zero momentum.
    const int n = scene_.box.particles;
    const double sigma = std::sqrt(scene_.box.temperature / scene_.particles.mass());
    const double W = scene_.geometry.width, L = scene_.geometry.height;
    p_.reserve(n);
    double mean[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
      auto pos = rng_.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 0);
      auto a = rng_.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 1);
      auto b = rng_.uniform2(Stream::Initial, 0, static_cast<std::uint32_t>(i), 2);
      double r1 = std::sqrt(-2.0 * std::log(1.0 - a[0])), r2 = std::sqrt(-2.0 * std::log(1.0 - b[0]));
      double v[3] = {sigma * r1 * std::cos(2 * std::numbers::pi * a[1]), sigma * r1 * std::sin(2 * std::numbers::pi * a[1]),
                     sigma * r2 * std::cos(2 * std::numbers::pi * b[1])};
      p_.push(pos[0] * W, pos[1] * L, v[0], v[1], v[2]);
      for (int k = 0; k < 3; ++k) mean[k] += v[k];
    }
    for (int i = 0; i < n; ++i) {
      p_.vx[i] -= mean[0] / n;
      p_.vy[i] -= mean[1] / n;
      p_.vz[i] -= mean[2] / n;
    }
    c_.injected = n;
  }
}

// ---------------------------------------------------------------------------------------------
// One step

void Simulation::step() {
  double t0 = threadCpuSeconds();
  auto lap = [&](double& acc) {
    double t = threadCpuSeconds();
    acc += t - t0;
    t0 = t;
  };
  if (active_.inlet) inject();
  lap(times_.inject);
  move();
  lap(times_.move);
  sortIntoCells(true);
  lap(times_.sort);
  if (active_.collisions) {
    if (scene_.numerics.collision_scheme == CollisionScheme::Nanbu)
      collideNanbu();
    else
      collideNtc();
  }
  lap(times_.collide);
  ++step_;
  if (solver_) {
    if (active_.gasSolve) deposit();  // one-way coupling: the gas never sees the particles
    lap(times_.deposit);
    solveGas();
    lap(times_.gas);
  }
}

void Simulation::inject() {
  // PHYSICS.md §6: y uniform on [d/2, W - d/2], z uniform on [0, V_i dt], velocity (0, 0, V_i)
  // plus v'_i in a uniformly random 3-D direction, no rotation.
  const auto& in = scene_.inlet;
  const double d = scene_.particles.diameter, W = scene_.geometry.width, dt = scene_.numerics.dt;
  p_.grow(p_.size() + static_cast<std::size_t>(in.particles_per_step));
  for (int j = 0; j < in.particles_per_step; ++j) {
    auto pos = rng_.uniform2(Stream::Inject, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(j), 0);
    auto dir = rng_.uniform2(Stream::Inject, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(j), 1);
    double cz = 2.0 * dir[0] - 1.0, sz = std::sqrt(std::max(0.0, 1.0 - cz * cz));
    double phi = 2.0 * std::numbers::pi * dir[1];
    double f = in.fluctuation;
    p_.push(0.5 * d + pos[0] * (W - d), pos[1] * in.mean_velocity * dt, f * sz * std::cos(phi), f * sz * std::sin(phi),
            in.mean_velocity + f * cz);
  }
  c_.injected += in.particles_per_step;
}

namespace {

// Compile-time variants of the free-flight kernel: bits of the mask select the terms.
// kCic: cloud-in-cell interpolation of the gas field and deposit of the force (gas.weighting).
constexpr unsigned kFluid = 1, kField = 2, kSpin = 4, kMagnus = 8, kTorque = 16, kSaffman = 32, kWalls = 64,
                   kCic = 128;
constexpr unsigned kMasks = 256;

constexpr unsigned normaliseMask(unsigned m) {
  if (!(m & kFluid)) m &= ~(kField | kMagnus | kTorque | kSaffman);
  if (!(m & kSpin)) m &= ~(kMagnus | kTorque);
  if (!(m & kField)) m &= ~(kSaffman | kCic);
  return m;
}

struct MoveContext {
  ParticleStore* p;
  double* forceY;
  double* forceZ;
  double* forceK;  // per cell: sum of dF/du (implicit drag reaction in the gas solve)
  const double *uy, *uz, *duzdy, *curl;  // cell-centred gas fields
  double uniformUy, uniformUz;
  int ny, nz;
  double dy, dz, W, L, d, m, I, dt, gy, gz;
  physics::DragParams drag;
  physics::LiftParams lift;
  physics::TorqueParams torque;
  ImpactParams wall;
  double invM, invI;  // 1/m, 1/I: multiplications in the per-particle forces
  physics::CvodeIntegrator* cvode = nullptr;
  const double* rootShear;  // per cell: signedRootShear(du_z/dy) for Saffman (nearest weighting)
  // The collision cells of the previous sort: particles [cellStart[c], cellStart[c+1]) are in
  // cell c (their force cell, nearest weighting); those from `sorted` on were injected this step.
  const std::int32_t* cellStart;
  int cells;
  std::size_t sorted;
  // Output for the sort (fused, so that it needs no pass of its own over the positions): the
  // collision cell of each particle's new position, -1 if it left through the top or the
  // bottom; the count per cell (slot `cells` collects the departed); the departures.
  std::int32_t* newCell;
  std::int32_t* newCount;
  std::int64_t leftTop = 0, leftBottom = 0, wallHits = 0;
  bool finite = true;  // every new position finite (else the sort's own pass names the particle)
};

// Cell index from a position; invDy = 1/dy (a multiply, not a divide, in the hot loops).
// Clamped in double before the conversion (the same cell as clamping the truncated index), so
// that a non-finite position, which the step reports afterwards, is never converted to int
// (undefined behaviour): the comparisons send NaN to cell 0.
inline int cellOf(double y, double z, double invDy, double invDz, int ny, int nz) {
  double fj = y * invDy, fk = z * invDz;
  fj = fj >= 0.0 ? fj : 0.0;
  fk = fk >= 0.0 ? fk : 0.0;
  fj = fj <= ny - 1 ? fj : ny - 1;
  fk = fk <= nz - 1 ? fk : nz - 1;
  return static_cast<int>(fk) * ny + static_cast<int>(fj);
}

// Smallest t in (0, tmax] with y0 + v t + a t^2 / 2 = yb, or -1 if none.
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

// The fluid force and torque on one particle (Eq. 5-10), with the gas state of its cell frozen.
template <unsigned M>
struct LocalForces {
  const MoveContext& cx;
  double ugy = 0, ugz = 0, duzdy = 0, curl = 0;
  LocalForces(const MoveContext& c, const gas::CicStencil& st) : cx(c) {
    if constexpr (M & kCic) {
      ugy = st.interpolate(cx.uy), ugz = st.interpolate(cx.uz);
      duzdy = st.interpolate(cx.duzdy), curl = st.interpolate(cx.curl);
    } else if constexpr (M & kField) {
      const int cell = st.c00;  // the nearest cell
      ugy = cx.uy[cell], ugz = cx.uz[cell], curl = cx.curl[cell];
      if constexpr (M & kSaffman) duzdy = cx.rootShear[cell];  // here: the signed root of du_z/dy
    } else {
      ugy = cx.uniformUy, ugz = cx.uniformUz;
    }
  }
  double mass() const { return cx.m; }
  double inertia() const { return cx.I; }
  Vec3 gravity() const { return {0.0, cx.gy, cx.gz}; }
  Vec3 gasVelocity() const { return {0.0, ugy, ugz}; }
  Vec3 halfVorticity() const { return {0.5 * curl, 0.0, 0.0}; }
  [[gnu::always_inline]] physics::ForceEval eval(Vec3 v, Vec3 w) const {
    physics::ForceEval e;
    e.a = gravity();
    if constexpr (M & kFluid) {
      Vec3 uR{-v.x, ugy - v.y, ugz - v.z};
      double uRmag = norm(uR);
      e.kd = physics::dragFactor(cx.drag, uRmag);
      Vec3 F = e.kd * uR;  // Eq. 6, drag
      if constexpr (M & kSpin) {
        Vec3 wR = w;
        if constexpr (M & kField) wR.x -= 0.5 * curl;  // Eq. 7
        if constexpr (M & kMagnus) F = F + physics::magnusForce(cx.lift, uR, uRmag, wR);
        if constexpr (M & kTorque) {
          e.kt = physics::torqueFactor(cx.torque, norm(wR));
          e.aw = (-e.kt * cx.invI) * wR;  // Eq. 10
        }
      }
      if constexpr (M & kSaffman) {  // Eq. 9
        if constexpr (M & kCic)
          F.y += physics::saffmanForceY(cx.lift, uR.z, duzdy);
        else
          F.y += physics::saffmanForceYFromRoot(cx.lift, uR.z, duzdy);
      }
      e.a = e.a + cx.invM * F;
      e.F = F;
    }
    return e;
  }
};

// One step of an integrator of plain arithmetic (all but CVODE, which needs the solver object).
template <Integrator Int, class Forces>
[[gnu::always_inline]] inline physics::StepResult stepWith(const Forces& forces, Vec3 v, Vec3 w, double dt) {
  if constexpr (Int == Integrator::Euler)
    return physics::stepEuler(forces, v, w, dt);
  else if constexpr (Int == Integrator::SemiImplicit)
    return physics::stepSemiImplicit(forces, v, w, dt);
  else if constexpr (Int == Integrator::Rk2)
    return physics::stepRk2(forces, v, w, dt);
  else
    return physics::stepExponential(forces, v, w, dt);
}

template <unsigned M>
void cvodeRhs(const double* y, double* ydot, void* ctx) {
  const auto& f = *static_cast<const LocalForces<M>*>(ctx);
  physics::ForceEval e = f.eval(Vec3{y[0], y[1], y[2]}, Vec3{y[3], y[4], y[5]});
  ydot[0] = e.a.x, ydot[1] = e.a.y, ydot[2] = e.a.z, ydot[3] = e.aw.x, ydot[4] = e.aw.y, ydot[5] = e.aw.z;
}

// Free flight over dt (Eq. 5-15 with the integrator Int) of every particle: force and dF/du
// onto the force accumulators of its cell, new state, and the collision cell of its new
// position for the sort.
// Compiled for AVX2 and for the baseline, chosen at load time: the blocked loop below runs four
// particles per instruction instead of two. Without FMA contraction (CMakeLists.txt) both
// versions give the same bits.
template <unsigned M, Integrator Int>
RISER_AVX2_CLONES void moveKernel(MoveContext& cx) {
  // A local copy of the constants and restrict-qualified array views: stores to the particle
  // arrays cannot alias them, so the compiler keeps them (and the run's constant factors of
  // the force laws) in registers instead of reloading and recomputing them per particle.
  const MoveContext k = cx;
  ParticleStore& p = *k.p;
  const std::size_t n = p.size();
  const double dt = k.dt, m = k.m, ylo = 0.5 * k.d, yhi = k.W - 0.5 * k.d, L = k.L;
  const double invDy = 1.0 / k.dy, invDz = 1.0 / k.dz;
  const int ny = k.ny, nz = k.nz, cells = k.cells;
  double* __restrict py = p.y.data();
  double* __restrict pz = p.z.data();
  double* __restrict pvx = p.vx.data();
  double* __restrict pvy = p.vy.data();
  double* __restrict pvz = p.vz.data();
  double* __restrict pwx = p.wx.data();
  double* __restrict pwy = p.wy.data();
  double* __restrict pwz = p.wz.data();
  std::int32_t* __restrict newCell = k.newCell;
  std::int32_t* __restrict newCount = k.newCount;
  double* __restrict forceY = k.forceY;
  double* __restrict forceZ = k.forceZ;
  double* __restrict forceK = k.forceK;
  std::int64_t top = 0, bottom = 0, wallHits = 0;
  double finiteAcc = 0;  // x * 0 is 0 for finite x, NaN otherwise

  // The end of a particle's step: walls (the exact crossing on the constant-acceleration path),
  // or the periodic box; the new state; the sort's classification. v, w: the state at the start
  // of the step; a, aw: the step's mean accelerations (both from wallInputs(), called only when
  // the path crosses a wall: a few particles per step); y1, z1, v1, w1: the free flight.
  struct WallInputs {
    Vec3 v, w, a, aw;
  };
  auto finish = [&](std::size_t i, double y1, double z1, Vec3 v1, Vec3 w1, auto&& wallInputs)
      __attribute__((always_inline)) {
    if constexpr (M & kWalls) {
      if (y1 < ylo || y1 > yhi) [[unlikely]] {
        const WallInputs in = wallInputs();
        const Vec3 v = in.v, w = in.w, a = in.a, aw = in.aw;
        // The path crosses a wall: find the contact time on the constant-acceleration path,
        // apply the impulse there (Eq. 11-15 with M = m), continue for the rest of the step.
        double yc = py[i], zc = pz[i], trem = dt;
        Vec3 vc = v, wc = w;
        for (int bounce = 0; bounce < 16; ++bounce) {
          double yb = (y1 < ylo) ? ylo : yhi;
          double tc = crossingTime(yc, vc.y, a.y, yb, trem);
          if (tc < 0.0) tc = trem;  // grazing round-off: treat as contact at the end
          zc += vc.z * tc + 0.5 * a.z * tc * tc;
          vc = vc + tc * a;
          if constexpr (M & kSpin) wc = wc + tc * aw;
          yc = yb;
          trem -= tc;
          Vec3 nrm{0.0, yb == ylo ? -1.0 : 1.0, 0.0};
          physics::Impulse J = physics::impulse(k.wall, nrm, Vec3{-vc.x, -vc.y, -vc.z}, wc);
          if (J.normal.y != 0.0) {
            ++wallHits;
            vc = vc + (1.0 / m) * J.total();
            if constexpr (M & kSpin) wc = wc + physics::spinChange(k.wall, nrm, J);
          }
          y1 = yc + vc.y * trem + 0.5 * a.y * trem * trem;
          z1 = zc + vc.z * trem + 0.5 * a.z * trem * trem;
          v1 = vc + trem * a;
          if constexpr (M & kSpin) w1 = wc + trem * aw;
          if (y1 >= ylo && y1 <= yhi) break;
          if (trem <= 0.0 || bounce == 15) {  // resting contact: stay on the wall
            y1 = std::clamp(y1, ylo, yhi);
            if ((yb == ylo && v1.y < 0) || (yb == yhi && v1.y > 0)) v1.y = 0.0;
            break;
          }
        }
      }
    } else {
      y1 -= k.W * std::floor(y1 / k.W);  // periodic box
      z1 -= k.L * std::floor(z1 / k.L);
    }
    py[i] = y1;
    pz[i] = z1;
    pvx[i] = v1.x, pvy[i] = v1.y, pvz[i] = v1.z;
    if constexpr (M & kSpin) pwx[i] = w1.x, pwy[i] = w1.y, pwz[i] = w1.z;
    // The sort's classification (Simulation::sortIntoCells): out through the top or the bottom,
    // else the collision cell; no branch (departures are a few per step).
    finiteAcc += y1 * 0.0 + z1 * 0.0;
    const bool above = z1 > L, below = z1 < 0.0;
    top += above;
    bottom += below;
    const int c = (above || below) ? k.cells : cellOf(y1, z1, invDy, invDz, ny, nz);
    newCell[i] = c == k.cells ? -1 : c;
    ++newCount[c];
  };

  // cell: the particle's nearest cell (its force cell); fy, fz, fk: where its force goes under
  // nearest weighting (the caller's per-cell sums).
  auto one = [&](std::size_t i, int cell, double& fy, double& fz, double& fk) __attribute__((always_inline)) {
    Vec3 v{pvx[i], pvy[i], pvz[i]};
    Vec3 w{pwx[i], pwy[i], pwz[i]};
    gas::CicStencil st;  // nearest weighting: only c00, the particle's cell
    if constexpr (M & kCic)
      st = gas::cicStencil(py[i], pz[i], invDy, invDz, ny, nz);
    else
      st.c00 = cell;
    const LocalForces<M> forces(k, st);
    physics::StepResult r;
    if constexpr (Int != Integrator::Cvode) {
      r = stepWith<Int>(forces, v, w, dt);
    } else {
      double y[6] = {v.x, v.y, v.z, w.x, w.y, w.z};
      k.cvode->advance(&cvodeRhs<M>, const_cast<LocalForces<M>*>(&forces), y, dt);
      r.v1 = {y[0], y[1], y[2]};
      r.w1 = {y[3], y[4], y[5]};
      r = physics::withMeanAcceleration(r, v, w, dt);
      r.F = m * (r.a - forces.gravity());
      r.dFdu = forces.eval(v, w).kd;  // the start-of-step factor (CVODE's internal steps are not exposed)
    }
    if constexpr (M & kCic) {  // the transpose of the interpolation: equal and opposite exchange
      st.deposit(forceY, r.F.y);
      st.deposit(forceZ, r.F.z);
      st.deposit(forceK, r.dFdu);
    } else if constexpr (M & kFluid) {
      fy += r.F.y;
      fz += r.F.z;
      fk += r.dFdu;
    }
    // Position with the mean of old and new velocity: exact for constant acceleration, so
    // ballistic flight has no step error. Walls use the step's mean acceleration.
    const double y1 = py[i] + 0.5 * dt * (v.y + r.v1.y);
    const double z1 = pz[i] + 0.5 * dt * (v.z + r.v1.z);
    finish(i, y1, z1, r.v1, r.w1, [&] { return WallInputs{v, w, r.a, r.aw}; });
  };

  // Particles sorted at the end of the last step, cell by cell: the force cell is known and the
  // force sums stay in registers (the same additions in the same order as one at a time).
  // With nearest weighting and an integrator of plain arithmetic the cell's particles go in
  // blocks through two loops: the first has no branch and no dependence between particles (the
  // compiler vectorises it: sqrt, division and the selects of the force laws), the second does
  // what cannot be vectorised in the original order (force sums, walls, classification). The
  // arithmetic per particle is the same, so are the bits.
  constexpr bool kBlocked = !(M & kCic) && (Int == Integrator::Euler || Int == Integrator::SemiImplicit ||
                                            Int == Integrator::Rk2);
  constexpr int B = 64;
  struct Block {
    double v1x[B], v1y[B], v1z[B], w1x[B], w1y[B], w1z[B], y1[B], z1[B];
    double fy[B], fz[B], fk[B];
  };
  Block blk;
  for (int c = 0; c < cells; ++c) {
    double fy = 0.0, fz = 0.0, fk = 0.0;
    const auto e = static_cast<std::size_t>(k.cellStart[c + 1]);
    if constexpr (kBlocked) {
      gas::CicStencil st;
      st.c00 = c;
      const LocalForces<M> forces(k, st);
      for (auto i0 = static_cast<std::size_t>(k.cellStart[c]); i0 < e; i0 += B) {
        const int nb = static_cast<int>(std::min<std::size_t>(B, e - i0));
        const double* __restrict qy = py + i0;
        const double* __restrict qz = pz + i0;
        const double* __restrict qvx = pvx + i0;
        const double* __restrict qvy = pvy + i0;
        const double* __restrict qvz = pvz + i0;
        const double* __restrict qwx = pwx + i0;
        const double* __restrict qwy = pwy + i0;
        const double* __restrict qwz = pwz + i0;
        for (int b = 0; b < nb; ++b) {
          const Vec3 v{qvx[b], qvy[b], qvz[b]};
          const Vec3 w{qwx[b], qwy[b], qwz[b]};
          const physics::StepResult r = stepWith<Int>(forces, v, w, dt);
          blk.v1x[b] = r.v1.x, blk.v1y[b] = r.v1.y, blk.v1z[b] = r.v1.z;
          blk.w1x[b] = r.w1.x, blk.w1y[b] = r.w1.y, blk.w1z[b] = r.w1.z;
          blk.y1[b] = qy[b] + 0.5 * dt * (v.y + r.v1.y);
          blk.z1[b] = qz[b] + 0.5 * dt * (v.z + r.v1.z);
          blk.fy[b] = r.F.y, blk.fz[b] = r.F.z, blk.fk[b] = r.dFdu;
        }
        for (int b = 0; b < nb; ++b) {
          const std::size_t i = i0 + b;
          if constexpr (M & kFluid) fy += blk.fy[b], fz += blk.fz[b], fk += blk.fk[b];
          // At a wall the step is evaluated again for this particle (the same inputs and
          // operations, so the same values) rather than keeping every particle's accelerations.
          finish(i, blk.y1[b], blk.z1[b], Vec3{blk.v1x[b], blk.v1y[b], blk.v1z[b]},
                 Vec3{blk.w1x[b], blk.w1y[b], blk.w1z[b]}, [&] {
                   const Vec3 v{pvx[i], pvy[i], pvz[i]}, w{pwx[i], pwy[i], pwz[i]};
                   const physics::StepResult r = stepWith<Int>(forces, v, w, dt);
                   return WallInputs{v, w, r.a, r.aw};
                 });
        }
      }
    } else {
      for (auto i = static_cast<std::size_t>(k.cellStart[c]); i < e; ++i) one(i, c, fy, fz, fk);
    }
    if constexpr ((M & kFluid) && !(M & kCic)) forceY[c] = fy, forceZ[c] = fz, forceK[c] = fk;
  }
  // Injected this step: after the sorted ones, as before.
  double unused[3];
  for (std::size_t i = k.sorted; i < n; ++i) {
    if constexpr ((M & kFluid) && !(M & kCic)) {
      const int c = cellOf(py[i], pz[i], invDy, invDz, ny, nz);
      one(i, c, forceY[c], forceZ[c], forceK[c]);
    } else {
      one(i, 0, unused[0], unused[1], unused[2]);
    }
  }
  cx.leftTop = top;
  cx.leftBottom = bottom;
  cx.wallHits = wallHits;
  cx.finite = finiteAcc == 0.0;
}

using MoveFn = void (*)(MoveContext&);
template <Integrator Int, std::size_t... Is>
constexpr std::array<MoveFn, sizeof...(Is)> makeMoveTable(std::index_sequence<Is...>) {
  return {&moveKernel<normaliseMask(static_cast<unsigned>(Is)), Int>...};
}
// One table per integrator; each entry is the kernel for the normalised mask of active terms.
constexpr std::array<std::array<MoveFn, kMasks>, 5> moveTables = {
    makeMoveTable<Integrator::Euler>(std::make_index_sequence<kMasks>{}),
    makeMoveTable<Integrator::SemiImplicit>(std::make_index_sequence<kMasks>{}),
    makeMoveTable<Integrator::Rk2>(std::make_index_sequence<kMasks>{}),
    makeMoveTable<Integrator::Exponential>(std::make_index_sequence<kMasks>{}),
    makeMoveTable<Integrator::Cvode>(std::make_index_sequence<kMasks>{})};

}  // namespace

void Simulation::move() {
  const auto& s = scene_;
  const double d = s.particles.diameter;
  MoveContext cx;
  cx.p = &p_;
  std::fill(forceY_.begin(), forceY_.end(), 0.0);
  std::fill(forceZ_.begin(), forceZ_.end(), 0.0);
  std::fill(forceK_.begin(), forceK_.end(), 0.0);
  cx.forceY = forceY_.data();
  cx.forceZ = forceZ_.data();
  cx.forceK = forceK_.data();
  cx.uy = fields_.uy.data();
  cx.uz = fields_.uz.data();
  cx.duzdy = fields_.duzdy.data();
  cx.curl = fields_.curl.data();
  cx.uniformUy = s.gas.uniform_velocity[0];
  cx.uniformUz = s.gas.uniform_velocity[1];
  cx.ny = grid_.ny, cx.nz = grid_.nz, cx.dy = grid_.dy, cx.dz = grid_.dz;
  cx.W = s.geometry.width, cx.L = s.geometry.height, cx.d = d;
  cx.m = s.particles.mass(), cx.I = s.particles.inertia(), cx.dt = s.numerics.dt;
  cx.gy = s.physics.gravity[0], cx.gz = s.physics.gravity[1];
  const double area = std::numbers::pi * d * d / 4.0;
  cx.drag = {s.gas.density, s.gas.kinematic_viscosity, d, area};
  cx.lift = {s.gas.density, s.gas.mu(), d, area};
  cx.torque = {s.gas.density, s.gas.kinematic_viscosity, d};
  cx.wall = {s.walls.restitution, s.walls.friction, cx.m, cx.m, cx.I, d};
  unsigned mask = (active_.fluid ? kFluid : 0) | (active_.field ? kField : 0) | (active_.spin ? kSpin : 0) |
                  (active_.magnus ? kMagnus : 0) | (active_.torque ? kTorque : 0) |
                  (active_.saffman ? kSaffman : 0) | (active_.walls ? kWalls : 0) | (active_.cic ? kCic : 0);
  if (s.numerics.integrator == Integrator::Cvode && !cvode_)
    cvode_ = std::make_unique<physics::CvodeIntegrator>(s.numerics.rtol, 1e-12, 1e-9);
  cx.cvode = cvode_.get();
  cx.invM = 1.0 / cx.m;
  cx.invI = 1.0 / cx.I;
  cx.rootShear = rootShear_.data();
  cx.cellStart = cellStart_.data();
  cx.cells = grid_.cells();
  cx.sorted = static_cast<std::size_t>(cellStart_[grid_.cells()]);
  if (cx.sorted > p_.size())
    throw Error("step " + std::to_string(step_) + ": " + std::to_string(p_.size()) + " particles but " +
                std::to_string(cx.sorted) + " sorted into cells: particles were removed outside the step loop");
  const std::size_t n = p_.size();
  reserveGrowth(cell_, n);
  cell_.resize(n);
  newCount_.assign(grid_.cells() + 1, 0);
  cx.newCell = cell_.data();
  cx.newCount = newCount_.data();
  moveTables[static_cast<int>(s.numerics.integrator)][mask](cx);
  c_.wall_collisions += cx.wallHits;
  classified_ = {cx.finite, cx.leftTop, cx.leftBottom};
}

void Simulation::classifyForSort() {
  // The collision cell of each particle, -1 for those that left through the top or the bottom
  // (the move does the same for the new positions, fused; this pass serves the initial state,
  // a restored checkpoint, and the error message for a non-finite position).
  const std::size_t n = p_.size();
  const double L = scene_.geometry.height;
  const double invDy = 1.0 / grid_.dy, invDz = 1.0 / grid_.dz;
  reserveGrowth(cell_, n);
  cell_.resize(n);
  newCount_.assign(grid_.cells() + 1, 0);
  std::int64_t top = 0, bottom = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double z = p_.z[i];
    if (!std::isfinite(z) || !std::isfinite(p_.y[i])) {
      // Never let a non-finite position pass for a particle leaving through the outlet.
      std::ostringstream os;
      os << "step " << step_ << " (t = " << time() << " s): particle " << i << " has non-finite "
         << (std::isfinite(z) ? "y = " : "z = ") << (std::isfinite(z) ? p_.y[i] : z);
      throw SolverError(os.str());
    }
    if (z > L) {
      cell_[i] = -1, ++top;
    } else if (z < 0.0) {
      cell_[i] = -1, ++bottom;
    } else {
      int c = cellOf(p_.y[i], z, invDy, invDz, grid_.ny, grid_.nz);
      cell_[i] = c;
      ++newCount_[c];
    }
  }
  classified_ = {true, top, bottom};
}

void Simulation::sortIntoCells(bool classified) {
  // Counting sort by collision cell that also drops particles that left through the top or the
  // bottom (counted exactly). Stable, so the order is a function of the previous order only.
  // The cell of each particle and the counts come from the move (classified) or classifyForSort.
  if (!classified || !classified_.finite) classifyForSort();  // throws naming a non-finite position
  const std::size_t n = p_.size();
  const int cells = grid_.cells();
  const std::int64_t top = classified_.top, bottom = classified_.bottom;
  std::copy(newCount_.begin(), newCount_.begin() + cells, cellCount_.begin());
  c_.left_top += top;
  c_.left_bottom += bottom;
  cellStart_[0] = 0;
  for (int c = 0; c < cells; ++c) cellStart_[c + 1] = cellStart_[c] + cellCount_[c];
  const std::size_t kept = static_cast<std::size_t>(cellStart_[cells]);
  scratch_.grow(kept);
  scratch_.resize(kept);
  sortNext_.assign(cellStart_.begin(), cellStart_.end() - 1);
  // The destination of each particle replaces its cell index in place (one int array, not two).
  std::int32_t* next = sortNext_.data();
  std::int32_t* dest = cell_.data();
  for (std::size_t i = 0; i < n; ++i) dest[i] = dest[i] < 0 ? -1 : next[dest[i]]++;
  auto src = p_.arrays();
  auto dst = scratch_.arrays();
  for (std::size_t a = 0; a < src.size(); ++a) {
    const double* s = src[a]->data();
    double* d = dst[a]->data();
    for (std::size_t i = 0; i < n; ++i)
      if (dest[i] >= 0) d[dest[i]] = s[i];
  }
  std::swap(p_, scratch_);
}

namespace {
// Unit vector n from i toward the contact point for a hard-sphere collision with relative
// velocity g = v_i - v_k: impact point uniform over the cross-section disc (sin theta = sqrt(R1),
// azimuth 2 pi R2) about the direction of g (PHYSICS.md §5 Decision).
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
}  // namespace

namespace {
// Modified Nanbu's test for every particle i of a cell (PHYSICS.md §5): candidate
// k = min(floor(R N), N - 1) from the first two words of i's block; collision if k != i and
// R > (k+1)/N - P_ik, P_ik = baseSub |v_i - v_k|. Writes k and the decision per particle and
// returns the number of P_ik > 1/N. No branch and no dependence between particles: the compiler
// vectorises it (AVX2 clone: the partner's velocity by a gather). The same arithmetic as one
// particle at a time, so the same decisions.
RISER_AVX2_CLONES std::int64_t nanbuScreen(
    int N, double invN, double baseSub, const std::uint32_t* __restrict w0, const std::uint32_t* __restrict w1,
    const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
    std::int32_t* __restrict partner, std::uint8_t* __restrict hit) {
  std::int64_t violations = 0;
  for (int i = 0; i < N; ++i) {
    const double R = CounterRng::uniform(w0[i], w1[i]);
    const int kk = std::min(static_cast<int>(R * N), N - 1);
    const Vec3 g{vx[i] - vx[kk], vy[i] - vy[kk], vz[i] - vz[kk]};
    const double P = baseSub * norm(g);
    const bool other = kk != i;
    violations += other & (P > invN);
    hit[i] = other & (R > (kk + 1) * invN - P);
    partner[i] = kk;
  }
  return violations;
}
}  // namespace

RISER_AVX2_CLONES double Simulation::relativeSpeedBound(int o, int N) const {
  // Upper bound of |g_ij| over a cell: twice the largest speed about the cell mean.
  double mean[3] = {0, 0, 0};
  for (int q = 0; q < N; ++q) mean[0] += p_.vx[o + q], mean[1] += p_.vy[o + q], mean[2] += p_.vz[o + q];
  for (double& x : mean) x /= N;
  // The largest c^2 as the largest bit pattern (non-negative doubles order like their bits), so
  // that the loop vectorises: the same value as a floating-point max; a NaN is skipped as
  // std::max(c2max, NaN) would skip it.
  const double* __restrict vx = p_.vx.data() + o;
  const double* __restrict vy = p_.vy.data() + o;
  const double* __restrict vz = p_.vz.data() + o;
  std::int64_t c2bits = 0;
  for (int q = 0; q < N; ++q) {
    const double ax = vx[q] - mean[0], ay = vy[q] - mean[1], az = vz[q] - mean[2];
    const double c2 = ax * ax + ay * ay + az * az;
    const std::int64_t b = c2 == c2 ? std::bit_cast<std::int64_t>(c2) : 0;
    c2bits = b > c2bits ? b : c2bits;
  }
  return 2.0 * std::sqrt(std::bit_cast<double>(c2bits));
}

void Simulation::collideNanbu() {
  // Modified Nanbu (Illner-Neunzert), PHYSICS.md §5: each particle i draws R, candidate
  // k = floor(R N); collides if k != i and R > (k+1)/N - P_ik, and only i is updated. Partners are
  // read from the velocities before this (sub-)step, so the result does not depend on the order
  // in which particles are visited.
  const auto& s = scene_;
  const int cells = grid_.cells();
  const double d = s.particles.diameter, m = s.particles.mass(), I = s.particles.inertia();
  const double nOverN = s.numberDensityPerSimulated();  // Eq. 17
  const double base = nOverN * std::numbers::pi * d * d * s.numerics.dt;  // Eq. 2 without |g|
  const ImpactParams pair{s.particles.restitution, s.particles.friction, 0.5 * m, m, I, d};
  const bool spin = active_.spin;
  for (int c = 0; c < cells; ++c) {
    const int N = cellCount_[c];
    if (N < 2) continue;
    if (N >= (1 << 20)) throw SolverError("step " + std::to_string(step_) + ": cell " + std::to_string(c) + " holds " + std::to_string(N) + " particles (limit 2^20)");
    const int o = cellStart_[c];
    const double gBound = relativeSpeedBound(o, N);
    int sub = 1;
    if (s.numerics.subcycling) {
      double worst = N * base * gBound;  // N P_ij bound; must be <= 1
      if (worst > 1.0) {
        // Compared in double before the conversion: a huge bound must fail, not overflow an int.
        const double need = std::ceil(worst);
        if (!(need <= s.numerics.max_subcycles)) {
          std::ostringstream os;
          os << "step " << step_ << ": collision cell " << c << " needs " << need
             << " sub-cycles to keep P_ij <= 1/N (numerics.max_subcycles = " << s.numerics.max_subcycles
             << "); reduce numerics.dt";
          throw SolverError(os.str());
        }
        sub = static_cast<int>(need);
        ++c_.subcycled_cells;
      }
    }
    const double baseSub = base / sub;
    const double invN = 1.0 / N;
    // Padded to whole vector groups (the batch's remainder is done one at a time); the extra
    // blocks belong to counters no particle uses.
    const std::size_t nPad = (static_cast<std::size_t>(N) + 15) & ~std::size_t{15};
    drawWords_.resize(4 * nPad);
    std::uint32_t* const words[4] = {drawWords_.data(), drawWords_.data() + nPad, drawWords_.data() + 2 * nPad,
                                     drawWords_.data() + 3 * nPad};
    partner_.resize(N);
    hit_.resize(N);
    const double* vx = p_.vx.data() + o;
    const double* vy = p_.vy.data() + o;
    const double* vz = p_.vz.data() + o;
    const double* wx = p_.wx.data() + o;
    const double* wy = p_.wy.data() + o;
    const double* wz = p_.wz.data() + o;
    for (int k = 0; k < sub; ++k) {
      // One block per particle, counter b = (k << 20) | i, all of the cell's at once.
      rng_.blocks(Stream::Candidate, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(c),
                  static_cast<std::uint32_t>(k) << 20, nPad, words);
      c_.nanbu_violations += nanbuScreen(N, invN, baseSub, words[0], words[1], vx, vy, vz, partner_.data(), hit_.data());
      // The collisions, in the order of i. Partners are read from the velocities before this
      // (sub-)step: the new velocities wait in pending_ until the sub-step is done.
      pending_.clear();
      for (int i = 0; i < N; ++i) {
        if (!hit_[i]) continue;
        const int kk = partner_[i];
        Vec3 vi{vx[i], vy[i], vz[i]}, vk{vx[kk], vy[kk], vz[kk]};
        Vec3 g = vi - vk;
        double gmag = norm(g);
        // Geometry from the other two words of the same block (32-bit resolution is ample for
        // the impact point; one Philox evaluation per particle per step).
        Vec3 n = contactNormal(g, gmag, words[2][i] * 0x1.0p-32, words[3][i] * 0x1.0p-32);
        Vec3 wi{wx[i], wy[i], wz[i]}, wk{wx[kk], wy[kk], wz[kk]};
        physics::Impulse J = physics::impulse(pair, n, vk - vi, spin ? wi + wk : Vec3{});
        Vec3 vnew = vi + (1.0 / m) * J.total();
        Vec3 wnew = spin ? wi + physics::spinChange(pair, n, J) : wi;
        pending_.push_back({o + i, vnew, wnew});
        ++c_.collisions;
      }
      for (const PendingVelocity& u : pending_) {
        p_.vx[u.index] = u.v.x, p_.vy[u.index] = u.v.y, p_.vz[u.index] = u.v.z;
        if (spin) p_.wx[u.index] = u.w.x, p_.wy[u.index] = u.w.y, p_.wz[u.index] = u.w.z;
      }
    }
  }
}

void Simulation::collideNtc() {
  // Bird's no-time-counter scheme with pair updates: N(N-1)/2 (n/N) pi d^2 g_max dt candidate
  // pairs per cell (stochastically rounded), each accepted with probability |g|/g_max. g_max is
  // an upper bound (twice the largest speed about the cell mean), so the rejection is exact.
  const auto& s = scene_;
  const int cells = grid_.cells();
  const double d = s.particles.diameter, m = s.particles.mass(), I = s.particles.inertia();
  const double base = s.numberDensityPerSimulated() * std::numbers::pi * d * d * s.numerics.dt;
  const ImpactParams pair{s.particles.restitution, s.particles.friction, 0.5 * m, m, I, d};
  const bool spin = active_.spin;
  for (int c = 0; c < cells; ++c) {
    const int N = cellCount_[c];
    if (N < 2) continue;
    const int o = cellStart_[c];
    const double gmax = relativeSpeedBound(o, N);
    if (gmax == 0.0) continue;
    const double expected = 0.5 * N * (N - 1.0) * base * gmax;
    auto r0 = rng_.uniform2(Stream::NtcPair, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(c), 0xffffffffu);
    const double candidates = std::floor(expected + r0[0]);
    if (candidates > 4e9) throw SolverError("step " + std::to_string(step_) + ": NTC cell " + std::to_string(c) + " needs too many candidate pairs; reduce numerics.dt");
    const auto nc = static_cast<std::uint32_t>(candidates);
    for (std::uint32_t q = 0; q < nc; ++q) {
      auto blk = rng_.block(Stream::NtcPair, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(c), q);
      int i = std::min(static_cast<int>(CounterRng::uniform(blk[0], blk[1]) * N), N - 1);
      int j = (i + 1 + std::min(static_cast<int>(CounterRng::uniform(blk[2], blk[3]) * (N - 1)), N - 2)) % N;
      auto acc = rng_.block(Stream::NtcGeometry, static_cast<std::uint64_t>(step_), static_cast<std::uint32_t>(c), q);
      Vec3 vi{p_.vx[o + i], p_.vy[o + i], p_.vz[o + i]}, vj{p_.vx[o + j], p_.vy[o + j], p_.vz[o + j]};
      Vec3 g = vi - vj;
      double gmag = norm(g);
      if (!(CounterRng::uniform(acc[0], acc[1]) * gmax < gmag)) continue;
      // Geometry from the two remaining words of the acceptance block plus one more block.
      auto geo = rng_.uniform2(Stream::NtcGeometry, static_cast<std::uint64_t>(step_) ^ (1ULL << 39), static_cast<std::uint32_t>(c), q);
      Vec3 n = contactNormal(g, gmag, geo[0], geo[1]);
      Vec3 wi{p_.wx[o + i], p_.wy[o + i], p_.wz[o + i]}, wj{p_.wx[o + j], p_.wy[o + j], p_.wz[o + j]};
      physics::Impulse J = physics::impulse(pair, n, vj - vi, spin ? wi + wj : Vec3{});
      Vec3 vi1 = vi + (1.0 / m) * J.total(), vj1 = vj - (1.0 / m) * J.total();
      p_.vx[o + i] = vi1.x, p_.vy[o + i] = vi1.y, p_.vz[o + i] = vi1.z;
      p_.vx[o + j] = vj1.x, p_.vy[o + j] = vj1.y, p_.vz[o + j] = vj1.z;
      if (spin) {
        // Partner: normal -n, impulse -J, so its spin changes by (d/2I)(-n) x (-J) = (d/2I) n x J.
        Vec3 dw = physics::spinChange(pair, n, J);
        Vec3 wi1 = wi + dw, wj1 = wj + dw;
        p_.wx[o + i] = wi1.x, p_.wy[o + i] = wi1.y, p_.wz[o + i] = wi1.z;
        p_.wx[o + j] = wj1.x, p_.wy[o + j] = wj1.y, p_.wz[o + j] = wj1.z;
      }
      c_.collisions += 2;
    }
  }
}

void Simulation::cicCounts(std::vector<double>& w) const {
  const int ny = grid_.ny, nz = grid_.nz;
  const double invDy = 1.0 / grid_.dy, invDz = 1.0 / grid_.dz;
  w.assign(grid_.cells(), 0.0);
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) gas::cicStencil(p_.y[i], p_.z[i], invDy, invDz, ny, nz).deposit(w.data(), 1.0);
}

void Simulation::deposit() {
  const int cells = grid_.cells();
  const double cellVol = grid_.dy * grid_.dz;  // unit depth
  const double alpha = scene_.alpha();
  const double vp = scene_.particles.volume();
  // Eq. 20 (counts after the move: nearest cell, or cloud-in-cell weights) and Eq. 21 (reaction
  // of the fluid forces, deposited by the move kernel with the same weighting).
  if (active_.cic) cicCounts(cicCount_);
  std::int64_t floored = 0;
  for (int c = 0; c < cells; ++c) {
    const double count = active_.cic ? cicCount_[c] : static_cast<double>(cellCount_[c]);
    double eps = 1.0 - alpha * count * vp / cellVol;
    epsRaw_[c] = eps;
    if (eps < scene_.gas.eps_min) {
      ++floored;
      eps = scene_.gas.eps_min;
    }
    epsFloored_[c] = eps;
    fpY_[c] = -(alpha / cellVol) * forceY_[c];
    fpZ_[c] = -(alpha / cellVol) * forceZ_[c];
    fpK_[c] = (alpha / cellVol) * forceK_[c];  // -dF_p/du of Eq. 21 [kg/(m^3 s)]
  }
  flooredThisStep_ = floored;
}

void Simulation::solveGas() {
  std::int64_t floored = flooredThisStep_;
  if (!active_.gasSolve) {
    if (!active_.gasOnce || gasSolvedOnce_) return;
    // One-way coupling: the gas is solved once, for an empty channel, and frozen.
    std::fill(epsFloored_.begin(), epsFloored_.end(), 1.0);
    std::fill(fpY_.begin(), fpY_.end(), 0.0);
    std::fill(fpZ_.begin(), fpZ_.end(), 0.0);
    std::fill(fpK_.begin(), fpK_.end(), 0.0);
    floored = 0;
  }
  c_.floored_cells += floored;
  gas::SimpleReport rep;
  try {
    const bool implicitDrag = scene_.gas.drag_coupling == DragCoupling::Implicit;
    rep = solver_->step(gas_, epsFloored_, fpY_, fpZ_, scene_.numerics.dt, implicitDrag ? &fpK_ : nullptr);
  } catch (const SolverError& e) {
    std::ostringstream os;
    os << "step " << step_ << " (t = " << time() << " s): " << e.what();
    throw SolverError(os.str());
  }
  gasSolvedOnce_ = true;
  c_.last_simple_iterations = rep.iterations;
  c_.last_simple_residual = rep.residual;
  c_.worst_simple_residual = std::max(c_.worst_simple_residual, rep.residual);
  if (!rep.converged) {
    ++c_.unconverged_steps;
    if (c_.unconverged_steps > scene_.gas.max_unconverged_steps) {
      const int cell = rep.failing_cell >= 0 ? rep.failing_cell : rep.worst_cell;
      int j = cell % grid_.ny, k = cell / grid_.ny;
      std::ostringstream os;
      os << "step " << step_ << ": SIMPLE did not converge (" << rep.iterations << " iterations, continuity residual "
         << rep.residual << ", momentum residual " << rep.momentum_residual << ", tolerance " << scene_.gas.tolerance
         << ", failing cell " << cell << " = (j "
         << j << ", k " << k << ")); " << c_.unconverged_steps << " non-converged steps exceed gas.max_unconverged_steps = "
         << scene_.gas.max_unconverged_steps;
      throw SolverError(os.str());
    }
  }
  refreshCellFields();
}

void Simulation::refreshCellFields() {
  if (!solver_) return;
  solver_->cellFields(gas_, fields_);
  // Per cell, not per particle: the square root in Saffman's lift (Eq. 9) under nearest weighting.
  for (std::size_t c = 0; c < fields_.duzdy.size(); ++c) rootShear_[c] = physics::signedRootShear(fields_.duzdy[c]);
}

// ---------------------------------------------------------------------------------------------
// Diagnostics

namespace {
// <|a - <a>|^2> over the particles of a 3-vector field stored as three arrays (PHYSICS notation:
// temperatures are always peculiar).
double peculiarMeanSquare(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
  const std::size_t n = x.size();
  if (n == 0) return 0.0;
  double s[3] = {0, 0, 0}, s2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s[0] += x[i], s[1] += y[i], s[2] += z[i];
    s2 += x[i] * x[i] + y[i] * y[i] + z[i] * z[i];
  }
  double mean2 = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / (double(n) * n);
  return std::max(0.0, s2 / n - mean2);
}
}  // namespace

double Simulation::temperatureTranslational() const {
  return scene_.particles.mass() / 3.0 * peculiarMeanSquare(p_.vx, p_.vy, p_.vz);
}

double Simulation::temperatureRotational() const {
  return scene_.particles.inertia() / 3.0 * peculiarMeanSquare(p_.wx, p_.wy, p_.wz);
}

double Simulation::kineticEnergy() const {
  double e = 0;
  const double m = scene_.particles.mass(), I = scene_.particles.inertia();
  for (std::size_t i = 0; i < p_.size(); ++i)
    e += 0.5 * m * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]) +
         0.5 * I * (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]);
  return e;
}

std::size_t Simulation::particleMemoryBytes() const {
  std::size_t b = 0;
  for (auto* a : p_.arrays()) b += a->capacity() * sizeof(double);
  for (auto* a : scratch_.arrays()) b += a->capacity() * sizeof(double);
  b += cell_.capacity() * sizeof(std::int32_t);
  b += pending_.capacity() * sizeof(PendingVelocity) + partner_.capacity() * sizeof(std::int32_t) + hit_.capacity();
  b += drawWords_.capacity() * sizeof(std::uint32_t);
  return b;
}

void Simulation::fieldFrame(FieldFrame& f) const {
  const int cells = grid_.cells();
  const double cellVol = grid_.dy * grid_.dz, alpha = scene_.alpha(), vp = scene_.particles.volume();
  f.solid_fraction.assign(cells, 0.0);
  f.particle_count.assign(cells, 0.0);
  f.particle_velocity_z.assign(cells, 0.0);
  std::vector<double> weighted;
  if (active_.cic) cicCounts(weighted);
  for (int c = 0; c < cells; ++c) {
    // 1 - eps of Eq. 20, unfloored, with the scene's weighting
    f.solid_fraction[c] = alpha * (active_.cic ? weighted[c] : static_cast<double>(cellCount_[c])) * vp / cellVol;
    f.particle_count[c] = cellCount_[c];
    double s = 0;
    for (int q = cellStart_[c]; q < cellStart_[c] + cellCount_[c]; ++q) s += p_.vz[q];
    f.particle_velocity_z[c] = cellCount_[c] > 0 ? s / cellCount_[c] : 0.0;
  }
  f.gas_velocity_y = fields_.uy;
  f.gas_velocity_z = fields_.uz;
  f.pressure = solver_ ? gas_.p : std::vector<double>(cells, 0.0);
  if (f.pressure.size() != static_cast<std::size_t>(cells)) f.pressure.assign(cells, 0.0);
}

bool Simulation::allFinite() const {
  // x * 0 is 0 for finite x and NaN otherwise: one vectorisable pass per array.
  double acc = 0.0;
  for (const auto* a : p_.arrays())
    for (double x : *a) acc += x * 0.0;
  if (solver_)
    for (const auto* a : {&gas_.uy, &gas_.uz, &gas_.p})
      for (double x : *a) acc += x * 0.0;
  return acc == 0.0;
}

void Simulation::checkFinite() const {
  static const char* names[8] = {"y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
  auto arrs = p_.arrays();
  for (std::size_t a = 0; a < arrs.size(); ++a)
    for (std::size_t i = 0; i < arrs[a]->size(); ++i)
      if (!std::isfinite((*arrs[a])[i])) {
        std::ostringstream os;
        os << "step " << step_ << " (t = " << time() << " s): particle " << i << " has non-finite " << names[a] << " = "
           << (*arrs[a])[i];
        throw SolverError(os.str());
      }
  if (!solver_) return;
  auto checkGas = [&](const std::vector<double>& v, const char* what, int stride) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) {
        std::ostringstream os;
        os << "step " << step_ << " (t = " << time() << " s): gas " << what << " is " << v[i] << " at index " << i
           << " (j " << (i % stride) << ", k " << (i / stride) << ")";
        throw SolverError(os.str());
      }
  };
  checkGas(gas_.uy, "velocity u_y", grid_.ny + 1);
  checkGas(gas_.uz, "velocity u_z", grid_.ny);
  checkGas(gas_.p, "pressure", grid_.ny);
}

void Simulation::restoreState(const State& s) {
  step_ = s.step;
  c_ = s.counters;
  p_ = s.particles;
  if (solver_) {
    gas_ = s.gas;
    solver_->restoreFactorState(s.gasFactor);
    gasSolvedOnce_ = step_ > 0;
    refreshCellFields();
  }
  sortIntoCells();  // particles are stored sorted; this rebuilds the cell index without reordering
}

}  // namespace riser
