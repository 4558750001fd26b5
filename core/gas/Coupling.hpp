#pragma once
//! The gas solver seen from the scene: the one mapping of a scene's geometry and gas parameters
//! onto the solver's grid and settings (the solver has no defaults of its own for them:
//! SimpleSettings.hpp). The coupling itself (deposit of eps and F_p, the solve, the cell fields)
//! is in Coupling.cpp.
#include "core/gas/SimpleSettings.hpp"
#include "core/scene/Scene.hpp"

namespace riser::gas {

//! The solver's grid of the scene's cells (both phases share them).
GasGrid gridOf(const Geometry& g);
//! The solver's settings from the scene's gas parameters (riser boundaries).
SimpleSettings settingsOf(const GasParams& g);

}  // namespace riser::gas
