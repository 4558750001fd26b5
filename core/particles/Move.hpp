#pragma once
//! The free flight of docs/MODEL.md §8, step 2 (Move.cpp): every particle over dt with gravity and
//! the fluid force of the current gas field (Eq. 5-10, the scene's integrator), wall rebounds at
//! the exact contact time on the step's path (Eq. 11-15), the periodic wrap in the box; the fluid
//! force of each particle summed in the cell where it acted (Eq. 21); the collision cell of each
//! new position for the sort. One of the compiled kernels moveKernel<Mask, Integrator>, chosen by
//! the scene's active terms: no virtual call and no per-term branch per particle.
#include <cstdint>
#include <vector>

#include "core/particles/CellIndex.hpp"
#include "core/particles/ParticleStore.hpp"
#include "core/physics/Collision.hpp"
#include "core/physics/Drag.hpp"
#include "core/physics/Lift.hpp"
#include "core/physics/Torque.hpp"
#include "core/scene/ActiveTerms.hpp"
#include "core/scene/Scene.hpp"

namespace riser {
class ThreadPool;
namespace physics {
class CvodeIntegrator;
}
}  // namespace riser

namespace riser::particles {

//! The move's constants for a run, built once from the scene (core/run/StepParams.cpp).
struct MoveParams {
  int ny = 0, nz = 0, cells = 0;  // the collision cells (the gas has the same)
  double dy = 0, dz = 0;          // [m]
  double W = 0, L = 0;            // [m] channel width and height
  double d = 0, m = 0, I = 0;     // particle diameter [m], mass [kg], moment of inertia [kg m^2]
  double invM = 0, invI = 0;      // 1/m, 1/I: multiplications in the per-particle forces
  double dt = 0;                  // [s]
  double gy = 0, gz = 0;          // [m/s^2] gravity
  double uniformUy = 0, uniformUz = 0;  // [m/s] the uniform gas (gas.model = "uniform")
  physics::DragParams drag;
  physics::LiftParams lift;
  physics::TorqueParams torque;
  physics::ImpactParams wall;  // the particle against a wall (M = m)
  Integrator integrator = Integrator::Euler;
  ActiveTerms terms;  // which kernel: the mask of fluid, field, spin, Magnus, torque, Saffman, walls, CIC
};

//! What the particles see of the gas: its cell-centred fields from the last gas step (cells long).
struct GasView {
  const double *uy = nullptr, *uz = nullptr;  // [m/s]
  const double *duzdy = nullptr, *curl = nullptr;  // [1/s]
  const double* rootShear = nullptr;  // signedRootShear(du_z/dy) per cell, for Saffman (nearest weighting)
};

//! Where the move puts the fluid forces, per cell (cells long, zeroed by the move): the sums of
//! F_y, F_z [N] and dF/du [kg/s] of the particles whose force acted there.
struct ForceSums {
  double *y = nullptr, *z = nullptr, *k = nullptr;
};

//! The move's result: the hand-over to the sort, and the wall collisions of the step.
struct MoveResult {
  SortPlan sort;
  std::int64_t wallCollisions = 0;
};

//! Moves every particle of p over one step. Particles [0, cells.start[cells]) are sorted into the
//! cells of the last sort (their force cells); those after were injected since and move last, in
//! order. Writes the collision cell of every new position into buf.cell / buf.newCount. With pool
//! (nearest weighting, not CVODE) the sorted cells move in ranges, one per thread, bitwise the
//! serial result (docs/DETERMINISM.md). cvode: the integrator's state, for Integrator::Cvode only.
MoveResult move(const MoveParams& params, const GasView& gas, const ForceSums& forces, ParticleStore& p,
                const CellIndex& cells, SortBuffers& buf, physics::CvodeIntegrator* cvode, ThreadPool* pool);

}  // namespace riser::particles
