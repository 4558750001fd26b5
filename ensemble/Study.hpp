#pragma once
//! `riser study ...`: the commands of the ensemble layer (docs/ENSEMBLE.md); app/study.cpp parses
//! their command line.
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

//! The options of `riser study <command>` (the command line itself is app/study.cpp).
struct StudyOptions {
  std::string spec;
  std::string results = "results";
  std::string id;    // exec
  std::string what;  // schema
  int jobs = 1;
  int threads = 1;  // inside each realization (run, exec, slurm)
  int max_parallel = 0;
  int slurm_jobs = 0;  // slurm, adaptive designs: realizations at once in the one job (0: the batch)
  bool mpi = false;
  bool retry_failed = false;
  bool quiet = false;
  bool as_json = false;
};

//! Checks a spec's `analysis` block in full before anything is planned or run (throws SceneError
//! naming the JSON path); supplied by the program, since the analysis owns that block's format and
//! every continuation applies it (docs/ENSEMBLE.md, "Continuation").
using AnalysisCheck = std::function<void(const StudySpec&)>;

//! One study command: plan, run, status, makefile, exec, slurm or schema.
//! Exit status: 0 ok (for run/exec: every realization asked for is done), 1 some realization
//! failed or a runtime fault, 2 bad input (spec, scene, command line); bad input runs nothing.
//! Adaptive specs: plan, run and status go to `adaptive`; makefile and slurm write a driver job.
int studyCommand(const std::string& cmd, const StudyOptions& o, const AdaptiveCommands& adaptive = {},
                 const AnalysisCheck& checkAnalysis = {});

}  // namespace riser::ensemble
