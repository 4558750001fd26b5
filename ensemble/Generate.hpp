#pragma once
//! Generated files: the make backend's Makefile.generated, a Slurm job-array script, and the
//! JSON Schema of scenes (derived from riser::defaultSceneJson(), so it cannot drift).
#include <string>

#include <nlohmann/json.hpp>

#include "ensemble/Results.hpp"

namespace riser::ensemble {

struct GenerateContext {
  std::string spec_path;  //!< absolute
  std::string results;    //!< absolute results root (DIR)
  std::string exe;        //!< absolute riser executable
};

//! One target per realization file (DIR/<name>/runs/<id>.h5) whose recipe is
//! `riser study exec SPEC --id ID`; `all` depends on every one. A result file that exists but
//! is not done (no record of success) gets a FORCE prerequisite so make does not trust it.
std::string makefileText(const Plan& plan, const StudyDir& dir, const GenerateContext& ctx,
                         const std::vector<RealizationState>& states);
//! A Slurm job array over the realizations that are not done; each task execs one.
//! threads: CPUs per array task, passed to each realization as --threads.
std::string slurmText(const Plan& plan, const StudyDir& dir, const GenerateContext& ctx,
                      const std::vector<RealizationState>& states, int max_parallel, int threads = 1);
//! JSON Schema (draft 2020-12) of a scene document.
nlohmann::json sceneSchema();

}  // namespace riser::ensemble
