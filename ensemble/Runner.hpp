#pragma once
//! Running realizations: one child process of `riser run` each (fork/exec), its provenance
//! record, and the local process pool. The MPI backend (Mpi.cpp) reuses runBlocking.
#include <sys/types.h>

#include <string>
#include <vector>

#include "ensemble/Results.hpp"
#include "ensemble/Spec.hpp"

namespace riser::ensemble {

//! The `riser` executable that runs realizations: $RISER_EXECUTABLE if set, else /proc/self/exe.
std::string riserExecutable();

//! A started realization.
struct Launch {
  pid_t pid = -1;
  std::size_t index = 0;  //!< into plan.realizations
  double t0 = 0;          //!< monotonic start
  double last_beat = 0;
  nlohmann::json record;  //!< the provenance record as written at start
};

//! Removes stale outputs, writes the scene file and a "running" record, forks and execs
//! `riser run SCENE --seed S --out runs/<id>.h5 --quiet` with stdout/stderr to runs/<id>.log.
//! The child gets SIGKILL if this process dies (PR_SET_PDEATHSIG), so a killed runner leaves no
//! orphan that would later finish a file nobody records.
Launch launch(const Plan& plan, std::size_t index, const StudyDir& dir, const std::string& exe,
              const nlohmann::json& extra = nlohmann::json::object());
//! Verifies the result after the child exited (wait status from waitpid) and writes the final
//! record: done only when exit 0, runs/<id>.h5 exists with status "complete" and the expected
//! scene_hash and seed; otherwise failed with the error (from the log or the check).
RealizationState finish(const Plan& plan, Launch& l, int wait_status, const StudyDir& dir);
//! Touches the record so other processes see it is alive.
void heartbeat(const StudyDir& dir, Launch& l);
//! launch + wait (with heartbeats) + finish.
//! `extra` is merged into the record (the MPI worker adds its rank).
RealizationState runBlocking(const Plan& plan, std::size_t index, const StudyDir& dir, const std::string& exe,
                             const nlohmann::json& extra = nlohmann::json::object());

//! Live progress line on stderr (\r-refreshed on a terminal, one line per event otherwise).
class Progress {
 public:
  Progress(std::string name, std::size_t total, std::size_t done_before, std::size_t failed_before, int parallel,
           bool quiet);
  void started(std::size_t running);
  void finished(const RealizationState& st, const std::string& id, std::size_t running);
  void tick(std::size_t running);  //!< refreshes the terminal line at most twice a second
  void close();
  std::string line(std::size_t running) const;

 private:
  std::string name_;
  std::size_t total_, done_, failed_, done_now_ = 0;
  int parallel_;
  bool quiet_, tty_;
  double t0_, last_ = 0, wall_sum_ = 0;
  void print(std::size_t running, bool force);
};

struct PoolOptions {
  int jobs = 1;
  bool retry_failed = false;
  bool quiet = false;
};
//! Runs every missing (and, with retry_failed, failed) realization with up to `jobs` children.
//! Returns 0 when every realization of the study is done, 1 otherwise.
int runLocal(const Plan& plan, const StudyDir& dir, const PoolOptions& opt, const std::string& exe);

//! Which realizations to run now, from their states (missing, and failed on request).
std::vector<std::size_t> todoList(const std::vector<RealizationState>& states, bool retry_failed);
//! Prints the study's closing summary with every failure and its error; returns the exit code.
int summarize(const Plan& plan, const StudyDir& dir, const std::vector<RealizationState>& states, bool quiet);

}  // namespace riser::ensemble
