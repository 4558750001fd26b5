#pragma once
//! The scratch of the DSMC collision passes (Nanbu.cpp, Ntc.cpp), one cell at a time, reused
//! across cells and steps: nothing in it survives a cell, so it is not part of a checkpoint.
#include <cstdint>
#include <vector>

#include "core/physics/Vec3.hpp"

namespace riser::dsmc {

//! A post-collision velocity and spin of particle `index`, applied after its (sub-)step.
struct PendingVelocity {
  int index;
  Vec3 v, w;
};

struct Scratch {
  std::vector<PendingVelocity> pending;  // a (sub-)step's post-collision velocities, applied after it
  std::vector<std::int32_t> partner;     // each particle's candidate partner
  std::vector<std::uint8_t> hit;         // whether it collides with it
  std::vector<std::uint32_t> drawWords;  // a cell's Philox blocks, word-major (CounterRng::blocks)
};

}  // namespace riser::dsmc
