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
              const nlohmann::json& extra = nlohmann::json::object(), int threads = 1);
//! Verifies the result after the child exited (wait status from waitpid) and writes the final
//! record: done only when exit 0, runs/<id>.h5 exists with status "complete" and the expected
//! scene_hash and seed; otherwise failed with the error (from the log or the check).
RealizationState finish(const Plan& plan, Launch& l, int wait_status, const StudyDir& dir);
//! Touches the record so other processes see it is alive.
void heartbeat(const StudyDir& dir, Launch& l);
//! launch + wait (with heartbeats) + finish.
//! `extra` is merged into the record (the MPI worker adds its rank).
//! `threads`: passed to the realization as `riser run --threads` (not part of its id or scene).
RealizationState runBlocking(const Plan& plan, std::size_t index, const StudyDir& dir, const std::string& exe,
                             const nlohmann::json& extra = nlohmann::json::object(), int threads = 1);

//! Progress of a run on stderr (docs/ENSEMBLE.md, "Commands"). On a terminal: one line refreshed in
//! place (at most twice a second) with done / failed / running / elapsed / time left; a failure is
//! printed above it. Off a terminal (a pipe, a log file): one newline-terminated line per event,
//!   [NAME] started ID: D/T done, F failed, R running, elapsed M:SS, left ~M:SS
//!   [NAME] done ID (W s): ...          [NAME] failed ID: ...; error: TEXT
//! with the counts as they are just after the event, and a `[NAME] status: ...` line when
//! `interval` seconds pass without one. Never a carriage return off a terminal.
class Progress {
 public:
  Progress(std::string name, std::size_t total, std::size_t done_before, std::size_t failed_before, int parallel,
           bool quiet, double interval = 60.0);
  //! Call after the realization started; `running` counts it.
  void started(const std::string& id, std::size_t running);
  //! Call after the realization ended; `running` no longer counts it.
  void finished(const RealizationState& st, const std::string& id, std::size_t running);
  void tick(std::size_t running);  //!< refreshes the terminal line, or the periodic line off a terminal
  void close(std::size_t running = 0);
  //! The counts: "D/T done, F failed, R running, elapsed M:SS, left ~M:SS".
  std::string counts(std::size_t running) const;

 private:
  std::string name_;
  std::size_t total_, done_, failed_, done_now_ = 0;
  int parallel_;
  bool quiet_, tty_, dirty_ = false;
  double interval_, t0_, last_ = 0, wall_sum_ = 0;
  void event(const std::string& what, std::size_t running, const std::string& tail = "");
  void refresh(std::size_t running, bool force);
};

struct PoolOptions {
  int jobs = 1;
  bool retry_failed = false;
  bool quiet = false;
  std::string next;  //!< what to run next (the analysis), printed after the summary unless quiet
  int threads = 1;   //!< threads inside each realization (`riser run --threads`); results do not depend on it
};
//! Runs every missing (and, with retry_failed, failed) realization with up to `jobs` children.
//! Returns 0 when every realization of the study is done, 1 otherwise.
int runLocal(const Plan& plan, const StudyDir& dir, const PoolOptions& opt, const std::string& exe);

//! Which realizations to run now, from their states (missing, and failed on request).
std::vector<std::size_t> todoList(const std::vector<RealizationState>& states, bool retry_failed);
//! Prints the study's closing summary with every failure and its error, then `next` (when not quiet,
//! not empty and some realization is done); returns the exit code.
int summarize(const Plan& plan, const StudyDir& dir, const std::vector<RealizationState>& states, bool quiet,
              const std::string& next = "");

}  // namespace riser::ensemble
