#pragma once
//! Where particles come from (docs/MODEL.md §6; Injection.cpp): the inlet's N_IN particles per
//! step, and the initial state of the box and of the single particle. Every draw is counter-based
//! (streams Inject and Initial), keyed by the step and the particle.
#include <cstdint>

#include "core/particles/ParticleStore.hpp"
#include "core/particles/Rng.hpp"
#include "core/scene/Scene.hpp"

namespace riser::particles {

//! The initial particles of the scene: the box's (uniform positions, Maxwellian velocities, zero
//! momentum) or the single particle; none for the riser. Returns how many were added to p.
std::int64_t placeInitialParticles(const Scene& s, const CounterRng& rng, ParticleStore& p);

//! The inlet's particles of step `step` appended to p: y uniform on [d/2, W - d/2], z uniform on
//! [0, V_i dt], velocity (0, 0, V_i) plus v'_i in a uniformly random direction, no rotation.
//! Returns how many (in.particles_per_step).
std::int64_t injectInlet(const InletParams& in, double diameter, double width, double dt, const CounterRng& rng,
                         std::int64_t step, ParticleStore& p);

}  // namespace riser::particles
