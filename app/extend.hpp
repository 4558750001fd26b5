#pragma once
//! `riser run SCENE --seed S --out F --extend RULE`: one realization run to its protocol's end and,
//! while the developed check fails, continued from its end checkpoint up to the rule's cap
//! (docs/ENSEMBLE.md, "Continuation"). The study runner starts it; it needs the analysis's
//! developed check, so it lives here, above both.
#include <cstdint>
#include <string>

#include "core/run/Runner.hpp"
#include "core/scene/Scene.hpp"

namespace riser::app {

//! Runs or resumes the realization; OUT appears only when it is final (developed, or at the cap).
//! Working files beside OUT (stem = OUT without .h5): stem.seg.h5 (the result so far), its end
//! checkpoint stem.seg.h5.ckpt and the next one, stem.seg.h5.ckpt.next, promoted after its result
//! is renamed. Whatever a kill leaves, the next call continues from the last complete segment.
//! Returns riser run's exit status (0 final, 1 failed, 128+signal interrupted).
int runExtended(const Scene& scene, std::uint64_t seed, const std::string& rulePath, RunOptions opt);

}  // namespace riser::app
