#pragma once
//! Drives a Simulation from step 0 (or a checkpoint) to run.t_end: series and field output,
//! checkpoints, signals, progress, and the atomic completion protocol of docs/OUTPUT.md.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/io/Output.hpp"
#include "core/run/Simulation.hpp"
#include "core/util/Version.hpp"

namespace riser {

struct RunOptions {
  std::string out;                    //!< FILE.h5 (written as FILE.h5.part, renamed when complete)
  std::string checkpoint;             //!< checkpoint file; "" = FILE.h5.ckpt
  bool checkpointAtEnd = false;       //!< also write a checkpoint when the run completes
  bool progress = true;               //!< progress line on a terminal
  bool handleSignals = true;          //!< SIGINT/SIGTERM -> checkpoint and stop
  int threads = 1;                    //!< threads of the step (results do not depend on it)
  std::function<void(Simulation&)> afterStep;    //!< test hook (fault injection), called after each step
  std::function<void(Simulation&)> beforeStart;  //!< test hook, called once before step 0 (or the resumed step)
};

struct RunResult {
  enum class Status { Complete, Failed, Interrupted } status = Status::Complete;
  std::string message;
  std::int64_t steps = 0;
  double wallSeconds = 0;
  std::int64_t particleSteps = 0;
  int signal = 0;
};

//! Run a scene from step 0. Throws SceneError for bad input before anything is written; numerical
//! failures are returned as Status::Failed with the output moved to FILE.h5.failed.
RunResult runScene(const Scene& scene, std::uint64_t seed, const RunOptions& opt);
//! Continue from a checkpoint; `overrides` (key.path=value) are applied to the stored scene.
RunResult resumeRun(const std::string& checkpoint, const std::vector<std::string>& overrides, const RunOptions& opt);

//! A simulation restored from a checkpoint (overrides applied to the stored scene), with the
//! checkpoint's series, for callers that drive steps themselves (the benchmark).
std::unique_ptr<Simulation> simulationFromCheckpoint(const std::string& checkpoint,
                                                     const std::vector<std::string>& overrides);

}  // namespace riser
