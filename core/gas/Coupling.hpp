#pragma once
//! The gas solver seen from the scene: the one mapping of a scene's geometry and gas parameters
//! onto the solver's grid and settings (the solver has no defaults of its own for them:
//! core/params/SimpleSettings.hpp). The coupling itself (deposit of eps and F_p, the solve, the cell fields)
//! is in Coupling.cpp.
#include <cstdint>
#include <memory>
#include <vector>

#include "core/gas/Simple.hpp"
#include "core/scene/Scene.hpp"

namespace riser::gas {

//! The solver's grid of the scene's cells (both phases share them).
GasGrid gridOf(const Geometry& g);
//! The solver's settings from the scene's gas parameters (riser boundaries).
SimpleSettings settingsOf(const GasParams& g);

//! The two-way coupling's state (Coupling.cpp): the gas, what the particles see of it, and what
//! they give back per cell. The move fills the force sums; deposit turns them into eps and F_p;
//! solveGas advances the gas and refreshes the cell fields for the next move.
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
  std::int64_t flooredThisStep = 0;
};

}  // namespace riser::gas
