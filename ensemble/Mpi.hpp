#pragma once
//! The MPI backend: rank 0 manages (plan, index, progress), every other rank asks for a
//! realization, runs it as a child process and asks again, so uneven costs balance themselves.
#include <string>

#include "ensemble/Runner.hpp"

namespace riser::ensemble {

//! True when this build has MPI (RISER_HAVE_MPI).
bool mpiAvailable();
//! Runs the study across MPI ranks; every rank calls it. Initialises and finalises MPI. Returns
//! the exit code for this rank: the manager's says whether the study is done; workers return 0.
//! A bad spec is found identically by every rank (the plan is deterministic): 2 everywhere, and
//! only rank 0 prints it.
int runMpi(const std::string& spec_path, const std::string& results, const PoolOptions& opt);

}  // namespace riser::ensemble
