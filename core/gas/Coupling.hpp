#pragma once
//! The two-way coupling of docs/MODEL.md §7 (Coupling.cpp): the one mapping of a scene's geometry
//! and gas parameters onto the solver's grid and settings (the solver has no defaults of its own
//! for them: core/params/SimpleSettings.hpp), the deposit of eps and F_p onto the fluid cells
//! (Eq. 20-21, step 5 of §8), the gas step (step 6) and the cell fields the next move sees.
#include <cstdint>
#include <memory>
#include <vector>

#include "core/gas/Simple.hpp"
#include "core/particles/CellIndex.hpp"
#include "core/particles/Move.hpp"
#include "core/particles/ParticleStore.hpp"
#include "core/scene/Scene.hpp"

namespace riser::gas {

//! The solver's grid of the scene's cells (both phases share them).
GasGrid gridOf(const Geometry& g);
//! The solver's settings from the scene's gas parameters (riser boundaries).
SimpleSettings settingsOf(const GasParams& g);

//! The coupling's state: the gas, what the particles see of it, and what they give back per cell.
//! The move fills the force sums; deposit turns them into eps and F_p; advance steps the gas and
//! refreshes the cell fields for the next move.
struct CouplingState {
  GasGrid grid;
  std::unique_ptr<SimpleSolver> solver;  // null when the scene has no SIMPLE gas
  GasState state;
  CellFields fields;                      // cell-centred gas velocity, du_z/dy, curl
  std::vector<double> rootShear;          // per cell: signedRootShear(du_z/dy), for Saffman
  std::vector<double> forceY, forceZ, forceK;  // per cell: sum of fluid forces on its particles [N]
                                               // (forceK: of dF/du, the implicit drag reaction)
  std::vector<double> epsRaw, epsFloored, fpY, fpZ, fpK;  // Eq. 20-21 per cell
  std::vector<double> cicCount;           // cloud-in-cell weighted counts (gas.weighting = "cic")
  bool solvedOnce = false;                // one-way coupling: the gas was solved
};

//! The coupling of a scene at t = 0: the grid, the per-cell arrays, the uniform gas or the SIMPLE
//! solver in its initial state with its cell fields.
void initialise(CouplingState& cs, const Scene& scene);

//! What the move reads of the gas and where it puts the fluid forces.
particles::GasView gasView(const CouplingState& cs);
particles::ForceSums forceSums(CouplingState& cs);

//! The deposit's constants for a run, built once from the scene (core/run/StepParams.cpp).
struct DepositParams {
  double alpha = 1;           // physical particles per simulated particle per metre of depth
  double particleVolume = 0;  // [m^3]
  double epsMin = 0.4;        // the floor of eps in the gas solve
  bool cic = false;           // cloud-in-cell counts (else the sort's nearest-cell counts)
};

struct DepositResult {
  std::int64_t flooredCells = 0;  // cells whose eps was raised to eps_min this step
};

//! Eq. 20 (eps from the counts after the move: nearest cell, or cloud-in-cell weights, floored at
//! eps_min) and Eq. 21 (F_p and its derivative from the move's force sums) on every fluid cell.
DepositResult deposit(const DepositParams& params, const ParticleStore& p, const CellIndex& cells, CouplingState& cs);

//! Cloud-in-cell weighted particle counts per cell of the current positions (Weighting.hpp).
void cicCounts(const ParticleStore& p, const GasGrid& grid, std::vector<double>& w);

//! One-way coupling: the sources of an empty channel (eps = 1, F_p = 0) for its single solve.
void clearParticleSources(CouplingState& cs);

//! One SIMPLE step of dt with the deposited eps and F_p (the drag reaction implicit or explicit),
//! then the cell fields for the next move. Throws SolverError as the solver does.
SimpleReport advance(CouplingState& cs, double dt, bool implicitDrag);

//! The cell-centred fields (and the per-cell root of the shear for Saffman) of the current gas.
void refreshCellFields(CouplingState& cs);

}  // namespace riser::gas
