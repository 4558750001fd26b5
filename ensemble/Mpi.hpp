#pragma once
//! The MPI backend: rank 0 manages (plan, index, progress), every other rank asks for a
//! realization, runs it as a child process and asks again, so uneven costs balance themselves.
#include <functional>
#include <string>
#include <vector>

#include "ensemble/Runner.hpp"

namespace riser::ensemble {

//! True when this build has MPI (RISER_HAVE_MPI).
bool mpiAvailable();
//! Runs the study across MPI ranks; every rank calls it. Initialises and finalises MPI. Returns
//! the exit code for this rank: the manager's says whether the study is done; workers return 0.
//! A bad spec is found identically by every rank (the plan is deterministic): 2 everywhere, and
//! only rank 0 prints it.
int runMpi(const std::string& spec_path, const std::string& results, const PoolOptions& opt);

//! What the manager rank hands a driver that runs the study in batches (an adaptive design): each
//! call runs the batch's missing realizations on the worker ranks and returns when they are done.
//! `points` are the velocities of an adaptive plan (expandAt); the workers rebuild the plan from
//! them at each new batch. With one rank, the batch runs locally with one job.
class BatchRunner {
 public:
  virtual ~BatchRunner() = default;
  virtual void run(const Plan& plan, const StudyDir& dir, const PoolOptions& opt,
                   const std::vector<DesignPoint>& points) = 0;
  virtual int workers() const = 0;
};
//! Every rank calls it; initialises and finalises MPI. Rank 0 calls `manager` and returns its code;
//! the other ranks run realizations until the manager is done (and return 0). SceneError: 2 on
//! every rank, printed by rank 0 only. `threads`: each worker's realizations run with --threads.
int runMpiSession(const StudySpec& spec, const std::string& results, const std::function<int(BatchRunner&)>& manager,
                  int threads = 1);

}  // namespace riser::ensemble
