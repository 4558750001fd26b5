#pragma once
//! `riser study ...`: the command-line entry of the ensemble layer (docs/ENSEMBLE.md).
#include <functional>
#include <string>

#include "ensemble/Runner.hpp"
#include "ensemble/Spec.hpp"

namespace riser::ensemble {

//! The commands of an adaptive spec (`design.adaptive`), supplied by the program: the design's
//! driver needs the analysis, which this layer does not know (docs/ADAPTIVE.md).
struct AdaptiveCommands {
  std::function<int(const StudySpec&, const std::string& results, const PoolOptions&, bool mpi)> run;
  std::function<int(const StudySpec&, const std::string& results, bool as_json)> status;
  std::function<int(const StudySpec&, const std::string& results, bool as_json)> plan;
};

//! argv[0] is "study"; the rest is a sub-command and its options:
//!   plan SPEC [--results DIR] [--json]
//!   run SPEC [--jobs N] [--mpi] [--retry-failed] [--results DIR] [--quiet]
//!   status SPEC [--results DIR] [--json] [--jobs N]
//!   makefile SPEC [--results DIR]            (writes DIR/<name>/Makefile.generated, prints its path)
//!   exec SPEC --id ID [--retry-failed] [--results DIR]   (one realization; make and Slurm call this)
//!   slurm SPEC [--results DIR] [--max-parallel N]        (writes DIR/<name>/slurm.sh, prints its path)
//!   schema scene                             (prints the JSON Schema of scenes)
//! Exit status: 0 ok (for run/exec: every realization asked for is done), 1 some realization
//! failed or a runtime fault, 2 bad input (spec, scene, command line); bad input runs nothing.
//! Adaptive specs: plan, run and status go to `adaptive`; makefile and slurm write a driver job.
int studyMain(int argc, char** argv, const AdaptiveCommands& adaptive = {});

}  // namespace riser::ensemble
