#pragma once
//! The constants every phase of the step takes, built once per run from the scene and its active
//! terms (StepParams.cpp): the one place that turns scene keys into kernel parameters, including
//! the two impact laws (particle-particle, particle-wall).
#include "core/dsmc/Collide.hpp"
#include "core/gas/Coupling.hpp"
#include "core/particles/CellIndex.hpp"
#include "core/particles/Move.hpp"
#include "core/scene/ActiveTerms.hpp"
#include "core/scene/Scene.hpp"

namespace riser {

struct StepParams {
  CellGrid grid;                // the collision cells (the sort)
  particles::MoveParams move;   // the free flight
  dsmc::Params collide;         // the collision passes
  gas::DepositParams deposit;   // eps and F_p onto the fluid cells
};

StepParams stepParams(const Scene& scene, const ActiveTerms& active);

}  // namespace riser
