//! The free flight (docs/MODEL.md §8, step 2): the compiled kernels moveKernelBody<Mask, Integrator>,
//! their table, and particles::move, which runs one of them serially or in cell ranges.
#include "core/particles/Move.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "core/particles/Weighting.hpp"
#include "core/physics/CvodeIntegrator.hpp"
#include "core/physics/Integrators.hpp"
#include "core/physics/WallBounce.hpp"
#include "core/util/Isa.hpp"
#include "core/util/ThreadPool.hpp"

namespace riser::particles {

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

//! One call of a kernel: the run's constants, the views and outputs of this step, and the part of
//! the work (the threaded move runs the sorted cells in ranges, one per task, then the injected
//! tail alone): sorted cells [cellBegin, cellEnd), and the tail or not.
struct MoveTask {
  const MoveParams* params = nullptr;
  GasView gas;
  ParticleStore* p = nullptr;
  ForceSums forces;
  // The collision cells of the previous sort: particles [cellStart[c], cellStart[c+1]) are in
  // cell c (their force cell, nearest weighting); those from `sorted` on were injected this step.
  const std::int32_t* cellStart = nullptr;
  std::size_t sorted = 0;
  // Output for the sort (fused, so that it needs no pass of its own over the positions): the
  // collision cell of each particle's new position, -1 if it left through the top or the
  // bottom; the count per cell (slot `cells` collects the departed); the departures.
  std::int32_t* newCell = nullptr;
  std::int32_t* newCount = nullptr;
  physics::CvodeIntegrator* cvode = nullptr;
  int cellBegin = 0, cellEnd = 0;
  bool tail = true;
  std::int64_t leftTop = 0, leftBottom = 0, wallHits = 0;
  bool finite = true;  // every new position finite (else the sort's own pass names the particle)
};

// The fluid force and torque on one particle (Eq. 5-10), with the gas state of its cell frozen.
template <unsigned M>
struct LocalForces {
  const MoveParams& cx;
  double ugy = 0, ugz = 0, duzdy = 0, curl = 0;
  LocalForces(const MoveParams& c, const GasView& g, const CicStencil& st) : cx(c) {
    if constexpr (M & kCic) {
      ugy = st.interpolate(g.uy), ugz = st.interpolate(g.uz);
      duzdy = st.interpolate(g.duzdy), curl = st.interpolate(g.curl);
    } else if constexpr (M & kField) {
      const int cell = st.c00;  // the nearest cell
      ugy = g.uy[cell], ugz = g.uz[cell], curl = g.curl[cell];
      if constexpr (M & kSaffman) duzdy = g.rootShear[cell];  // here: the signed root of du_z/dy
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
// Compiled for each instruction-set path (core/util/Isa.hpp): the blocked loops below run two, four
// or eight particles per instruction. Without FMA contraction (CMakeLists.txt) every path gives
// the same bits.
template <unsigned M, Integrator Int>
[[gnu::always_inline]] inline void moveKernelBody(MoveTask& cx) {
  // Local copies of the constants and the task, and restrict-qualified array views: stores to the
  // particle arrays cannot alias them, so the compiler keeps them (and the run's constant factors
  // of the force laws) in registers instead of reloading and recomputing them per particle.
  const MoveTask t = cx;
  const MoveParams k = *t.params;
  const GasView gv = t.gas;
  ParticleStore& p = *t.p;
  const std::size_t n = p.size();
  const double dt = k.dt, m = k.m, ylo = 0.5 * k.d, yhi = k.W - 0.5 * k.d, L = k.L;
  const physics::Walls walls{ylo, yhi, k.wall};
  const double invDy = 1.0 / k.dy, invDz = 1.0 / k.dz;
  const int ny = k.ny, nz = k.nz;
  const double jMax = ny - 1, kMax = nz - 1;
  double* __restrict py = p.y.data();
  double* __restrict pz = p.z.data();
  double* __restrict pvx = p.vx.data();
  double* __restrict pvy = p.vy.data();
  double* __restrict pvz = p.vz.data();
  double* __restrict pwx = p.wx.data();
  double* __restrict pwy = p.wy.data();
  double* __restrict pwz = p.wz.data();
  std::int32_t* __restrict newCell = t.newCell;
  std::int32_t* __restrict newCount = t.newCount;
  double* __restrict forceY = t.forces.y;
  double* __restrict forceZ = t.forces.z;
  double* __restrict forceK = t.forces.k;
  std::int64_t top = 0, bottom = 0, wallHits = 0;
  double finiteAcc = 0;  // x * 0 is 0 for finite x, NaN otherwise
  int nonFinite = 0;     // the same test in the blocked loops, as an integer or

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
        const physics::Landing out = physics::wallBounce<(M & kSpin) != 0>(
            walls, physics::Flight{py[i], pz[i], in.v, in.w, in.a, in.aw}, dt, y1);
        wallHits += out.hits;
        y1 = out.y, z1 = out.z, v1 = out.v;
        if constexpr (M & kSpin) w1 = out.w;
      }
    } else {
      y1 -= k.W * std::floor(y1 / k.W);  // periodic box
      z1 -= k.L * std::floor(z1 / k.L);
    }
    py[i] = y1;
    pz[i] = z1;
    pvx[i] = v1.x, pvy[i] = v1.y, pvz[i] = v1.z;
    if constexpr (M & kSpin) pwx[i] = w1.x, pwy[i] = w1.y, pwz[i] = w1.z;
    // The sort's classification (particles::sortIntoCells): out through the top or the bottom,
    // else the collision cell; no branch (departures are a few per step).
    finiteAcc += y1 * 0.0 + z1 * 0.0;
    const int c = classifyPosition(y1, z1, L, invDy, invDz, ny, nz, k.cells, top, bottom);
    newCell[i] = c == k.cells ? -1 : c;
    ++newCount[c];
  };

  // cell: the particle's nearest cell (its force cell); fy, fz, fk: where its force goes under
  // nearest weighting (the caller's per-cell sums).
  auto one = [&](std::size_t i, int cell, double& fy, double& fz, double& fk) __attribute__((always_inline)) {
    Vec3 v{pvx[i], pvy[i], pvz[i]};
    Vec3 w{pwx[i], pwy[i], pwz[i]};
    CicStencil st;  // nearest weighting: only c00, the particle's cell
    if constexpr (M & kCic)
      st = cicStencil(py[i], pz[i], invDy, invDz, ny, nz);
    else
      st.c00 = cell;
    const LocalForces<M> forces(k, gv, st);
    physics::StepResult r;
    if constexpr (Int != Integrator::Cvode) {
      r = stepWith<Int>(forces, v, w, dt);
    } else {
      double y[6] = {v.x, v.y, v.z, w.x, w.y, w.z};
      t.cvode->advance(&cvodeRhs<M>, const_cast<LocalForces<M>*>(&forces), y, dt);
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
  // blocks through a sequence of loops: the force laws and the integrator (no branch and no
  // dependence between particles: the compiler vectorises it, square roots, divisions and the
  // selects of the force laws); the force sums, in the particle order (their order is their
  // bits); the wall bounces (a few particles per step); the stores, the finiteness test and the
  // sort's classification (vectorised again: integer cells, an exact test); the cell histogram.
  // The arithmetic per particle is the same as one at a time, so are the bits.
  constexpr bool kBlocked = !(M & kCic) && (Int == Integrator::Euler || Int == Integrator::SemiImplicit ||
                                            Int == Integrator::Rk2);
  constexpr int B = 64;
  struct Block {
    double v1x[B], v1y[B], v1z[B], w1x[B], w1y[B], w1z[B], y1[B], z1[B];
    double fy[B], fz[B], fk[B];
    std::int32_t cell[B];
  };
  Block blk;
  const std::int32_t cells = k.cells;
  for (int c = t.cellBegin; c < t.cellEnd; ++c) {
    double fy = 0.0, fz = 0.0, fk = 0.0;
    const auto e = static_cast<std::size_t>(t.cellStart[c + 1]);
    if constexpr (kBlocked) {
      CicStencil st;
      st.c00 = c;
      const LocalForces<M> forces(k, gv, st);
      for (auto i0 = static_cast<std::size_t>(t.cellStart[c]); i0 < e; i0 += B) {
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
        if constexpr (M & kFluid)
          for (int b = 0; b < nb; ++b) fy += blk.fy[b], fz += blk.fz[b], fk += blk.fk[b];
        if constexpr (M & kWalls) {
          int crossed = 0;
          for (int b = 0; b < nb; ++b) crossed |= (blk.y1[b] < ylo) | (blk.y1[b] > yhi);
          if (crossed) [[unlikely]] {
            for (int b = 0; b < nb; ++b) {
              if (!(blk.y1[b] < ylo || blk.y1[b] > yhi)) continue;
              // The step is evaluated again for this particle (the same inputs and operations, so
              // the same values) rather than keeping every particle's accelerations.
              const std::size_t i = i0 + b;
              const Vec3 v{pvx[i], pvy[i], pvz[i]}, w{pwx[i], pwy[i], pwz[i]};
              const physics::StepResult r = stepWith<Int>(forces, v, w, dt);
              const physics::Landing out = physics::wallBounce<(M & kSpin) != 0>(
                  walls, physics::Flight{py[i], pz[i], v, w, r.a, r.aw}, dt, blk.y1[b]);
              wallHits += out.hits;
              blk.y1[b] = out.y, blk.z1[b] = out.z;
              blk.v1x[b] = out.v.x, blk.v1y[b] = out.v.y, blk.v1z[b] = out.v.z;
              if constexpr (M & kSpin) blk.w1x[b] = out.w.x, blk.w1y[b] = out.w.y, blk.w1z[b] = out.w.z;
            }
          }
        } else {
          for (int b = 0; b < nb; ++b) {  // periodic box
            blk.y1[b] -= k.W * std::floor(blk.y1[b] / k.W);
            blk.z1[b] -= k.L * std::floor(blk.z1[b] / k.L);
          }
        }
        double* __restrict sy = py + i0;
        double* __restrict sz = pz + i0;
        double* __restrict svx = pvx + i0;
        double* __restrict svy = pvy + i0;
        double* __restrict svz = pvz + i0;
        double* __restrict swx = pwx + i0;
        double* __restrict swy = pwy + i0;
        double* __restrict swz = pwz + i0;
        std::int32_t* __restrict sCell = newCell + i0;
        std::int32_t above = 0, below = 0;
        for (int b = 0; b < nb; ++b) {
          const double y1 = blk.y1[b], z1 = blk.z1[b];
          sy[b] = y1, sz[b] = z1;
          svx[b] = blk.v1x[b], svy[b] = blk.v1y[b], svz[b] = blk.v1z[b];
          if constexpr (M & kSpin) swx[b] = blk.w1x[b], swy[b] = blk.w1y[b], swz[b] = blk.w1z[b];
          nonFinite |= (y1 * 0.0 + z1 * 0.0) != 0.0;
          // The sort's classification, as classifyPosition: out through the top or the bottom,
          // else the collision cell.
          const bool up = z1 > L, down = z1 < 0.0;
          above += up;
          below += down;
          const std::int32_t cell = (up || down) ? cells : cellOfClamped(y1, z1, invDy, invDz, jMax, kMax, ny);
          blk.cell[b] = cell;
          sCell[b] = cell == cells ? -1 : cell;
        }
        top += above;
        bottom += below;
        for (int b = 0; b < nb; ++b) ++newCount[blk.cell[b]];
      }
    } else {
      for (auto i = static_cast<std::size_t>(t.cellStart[c]); i < e; ++i) one(i, c, fy, fz, fk);
    }
    if constexpr ((M & kFluid) && !(M & kCic)) forceY[c] = fy, forceZ[c] = fz, forceK[c] = fk;
  }
  // Injected this step: after the sorted ones, as before.
  double unused[3];
  for (std::size_t i = t.tail ? t.sorted : n; i < n; ++i) {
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
  cx.finite = finiteAcc == 0.0 && nonFinite == 0;
}

using MoveFn = void (*)(MoveTask&);
template <Integrator Int, std::size_t... Is>
constexpr std::array<MoveFn, sizeof...(Is)> makeMoveTable(Isa isa, std::index_sequence<Is...>) {
  if (isa == Isa::Avx512) return {&IsaEntry<&moveKernelBody<normaliseMask(static_cast<unsigned>(Is)), Int>>::avx512...};
  if (isa == Isa::Avx2) return {&IsaEntry<&moveKernelBody<normaliseMask(static_cast<unsigned>(Is)), Int>>::avx2...};
  return {&IsaEntry<&moveKernelBody<normaliseMask(static_cast<unsigned>(Is)), Int>>::baseline...};
}
using MoveTables = std::array<std::array<MoveFn, kMasks>, 5>;
// Per instruction-set path, one table per integrator; each entry is the kernel for the normalised
// mask of active terms.
constexpr MoveTables makeMoveTables(Isa isa) {
  return {makeMoveTable<Integrator::Euler>(isa, std::make_index_sequence<kMasks>{}),
          makeMoveTable<Integrator::SemiImplicit>(isa, std::make_index_sequence<kMasks>{}),
          makeMoveTable<Integrator::Rk2>(isa, std::make_index_sequence<kMasks>{}),
          makeMoveTable<Integrator::Exponential>(isa, std::make_index_sequence<kMasks>{}),
          makeMoveTable<Integrator::Cvode>(isa, std::make_index_sequence<kMasks>{})};
}
constexpr std::array<MoveTables, 3> moveTables = {makeMoveTables(Isa::Baseline), makeMoveTables(Isa::Avx2),
                                                  makeMoveTables(Isa::Avx512)};

unsigned maskOf(const ActiveTerms& a) {
  return (a.fluid ? kFluid : 0) | (a.field ? kField : 0) | (a.spin ? kSpin : 0) | (a.magnus ? kMagnus : 0) |
         (a.torque ? kTorque : 0) | (a.saffman ? kSaffman : 0) | (a.walls ? kWalls : 0) | (a.cic ? kCic : 0);
}

}  // namespace

MoveResult move(const MoveParams& params, const GasView& gas, const ForceSums& forces, ParticleStore& p,
                const CellIndex& cellIndex, SortBuffers& buf, physics::CvodeIntegrator* cvode, ThreadPool* pool) {
  const int cells = params.cells;
  MoveTask cx;
  cx.params = &params;
  cx.gas = gas;
  cx.p = &p;
  std::fill(forces.y, forces.y + cells, 0.0);
  std::fill(forces.z, forces.z + cells, 0.0);
  std::fill(forces.k, forces.k + cells, 0.0);
  cx.forces = forces;
  cx.cvode = cvode;
  cx.cellStart = cellIndex.start.data();
  cx.sorted = static_cast<std::size_t>(cellIndex.start[cells]);
  const std::size_t n = p.size();
  reserveGrowth(buf.cell, n);
  buf.cell.resize(n);
  buf.newCount.assign(cells + 1, 0);
  cx.newCell = buf.cell.data();
  cx.newCount = buf.newCount.data();
  cx.cellBegin = 0;
  cx.cellEnd = cells;
  const MoveFn kernel = moveTables[static_cast<int>(activeIsa())][static_cast<int>(params.integrator)][maskOf(params.terms)];
  // Threaded: the sorted cells in ranges of about equal particle counts, one per task, each cell's
  // force sums by one task in the serial order; the per-cell counts of the new positions per task
  // (exact integers, summed after); then the injected tail alone, as in the serial order. Cloud-in-
  // cell deposits reach neighbour cells and CVODE keeps one integrator's state: those run serially.
  // One task per thread: ranges of equal particle counts balance the move (measured with the
  // pool's fixed blocks: four or eight tasks per thread gained nothing). The ranges and their
  // counts go to the sort in the returned plan.
  const int tasks = pool && !params.terms.cic && params.integrator != Integrator::Cvode ? pool->size() : 1;
  MoveResult result;
  SortPlan& plan = result.sort;
  if (tasks == 1) {
    kernel(cx);
  } else {
    std::vector<MoveTask> part(tasks, cx);
    plan.rangeCounts.resize(tasks);
    const std::vector<int> range = balancedCellRanges(cellIndex.start, cells, tasks);
    for (int t = 0; t < tasks; ++t) {
      part[t].cellBegin = range[t];
      part[t].cellEnd = range[t + 1];
      part[t].tail = false;
      plan.rangeCounts[t].assign(cells + 1, 0);
      part[t].newCount = plan.rangeCounts[t].data();
    }
    pool->run(tasks, [&](int t, int) { kernel(part[t]); });
    cx.cellBegin = cx.cellEnd = cells;  // the tail, on the step's own counts
    kernel(cx);
    // The sort takes these particle ranges and their counts for its own (no counting pass of its
    // own): the injected tail joins the last range.
    plan.rangeBounds.resize(tasks + 1);
    for (int t = 0; t < tasks; ++t) plan.rangeBounds[t] = static_cast<std::size_t>(cellIndex.start[range[t]]);
    plan.rangeBounds[tasks] = n;
    for (int c = 0; c <= cells; ++c) {
      const std::int32_t tail = buf.newCount[c];
      std::int32_t sum = tail;
      for (int t = 0; t < tasks; ++t) sum += plan.rangeCounts[t][c];
      buf.newCount[c] = sum;
      plan.rangeCounts[tasks - 1][c] += tail;
    }
    for (int t = 0; t < tasks; ++t) {
      cx.leftTop += part[t].leftTop;
      cx.leftBottom += part[t].leftBottom;
      cx.wallHits += part[t].wallHits;
      cx.finite = cx.finite && part[t].finite;
    }
  }
  plan.finite = cx.finite;
  plan.top = cx.leftTop;
  plan.bottom = cx.leftBottom;
  result.wallCollisions = cx.wallHits;
  return result;
}

}  // namespace riser::particles
