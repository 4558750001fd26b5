#pragma once
//! What a scene lets the step loop skip ("skip what a scene doesn't need"): a pure function of the
//! scene, decided once (decideActiveTerms, ActiveTerms.cpp). The move's kernel is chosen by these
//! terms, the step skips the phases that are off, and the output lists what was skipped.
#include <string>
#include <vector>

#include "core/scene/Scene.hpp"

namespace riser {

struct ActiveTerms {
  bool fluid = true;       // any fluid force (gas not off, drag on)
  bool field = true;       // spatially varying gas field (else uniform: no lookup, no gradients)
  bool spin = true;        // angular velocity can become non-zero
  bool magnus = true, torque = true, saffman = true;
  bool walls = true;       // else periodic box
  bool collisions = true;
  bool gasSolve = true;    // SIMPLE every step (two-way)
  bool gasOnce = false;    // one-way: SIMPLE once at the start
  bool inlet = true;
  bool fieldOutput = true;
  bool cic = false;        // cloud-in-cell weighting (gas.weighting = "cic") in the move kernel
  std::vector<std::string> skipped() const;  // human-readable list of skipped terms
};
ActiveTerms decideActiveTerms(const Scene& s);

}  // namespace riser
